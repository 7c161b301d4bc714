# A tiny flow box for tests and CI: 400 glass spheres of 10 mm in a
# 24 d × 4 d × 16 d box with an 18 d plate (3 d gates); the material of
# glass_spheres.yaml. The plate is long enough for a heap about four grains
# high, so each flank still has a slope to fit; shorter stages keep the run
# to a few seconds of wall time.
name: smoke
particles:
  count: 400
geometry:
  box_length_d: 24
  box_height_d: 16
  box_thickness_d: 4
  plate_width_d: 18
  bed_height_d: 8
  fill_height_d: 14
  catch_depth_d: 5
run:
  # the tiny CI case packs its bed (a fifth fewer steps); full-size cases rain it,
  # which the packed bed's flatter heap showed to matter (docs/fidelity_thesis_spheres.md)
  bed: pack
  fill_time_s: 0.4
  settle_time_s: 0.3
  max_time_s: 6.0
  rest:
    hold_time_s: 0.3
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
