# demcal's earlier Forma 4: four equal spheres of 2.556 mm radius on a regular
# tetrahedron (see `demcal shapes`). It has the thesis's volume and surface but not
# its smallest sphere (the thesis's Forma 4 has one of 2.0 mm: `forma4`), so its time
# step is 1.28 times the thesis's; kept under its own name to measure what the
# smallest sphere changes. 4000 clumps under the thesis's sphere conditions (Table
# 4.13: glass, e 0.5 / 0.25, μs 0.4 / 0.6, EDEM RVD rolling friction 0.05 / 0.1,
# which pass to LIGGGHTS unchanged), read as a chord.
name: forma4_equal
particles:
  shape: forma4_equal
  count: 4000
material:
  restitution: {pp: 0.5, pw: 0.25}
  static_friction: {pp: 0.4, pw: 0.6}
  rolling_friction: {convention: edem_rvd, model: epsd2, pp: 0.05, pw: 0.1}
measure: {method: chord}
