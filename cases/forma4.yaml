# Forma 4 of Santos (2013): 4-sphere clumps inscribed in a 10 mm diameter, the
# smallest sphere of 2.0 mm radius as the thesis's Rayleigh time implies (see
# `demcal shapes`), 4000 of them as in the thesis, under the thesis's sphere
# conditions as it flowed them (Table 4.13: glass, e 0.5 / 0.25, μs 0.4 / 0.6, EDEM
# RVD rolling friction 0.05 / 0.1, which pass to LIGGGHTS unchanged).
#
# Compared with: the thesis's Forma 4 angle (51.3°), read as a
# chord like the thesis (its eq. 4.3). Runs on MPI ranks as spheres do
# (`demcal run forma4 --np 2`).
name: forma4
particles:
  shape: forma4
  count: 4000
material:
  restitution: {pp: 0.5, pw: 0.25}
  static_friction: {pp: 0.4, pw: 0.6}
  rolling_friction: {convention: edem_rvd, model: epsd2, pp: 0.05, pw: 0.1}
measure: {method: chord}
