# A tiny shear cell for tests and CI: the smoke case's grains (10 mm spheres of the
# thesis's material) in a periodic cell 10 d × 5 d with an 8 d bed, about 460 grains,
# sheared 3 d at 5 kPa. Short stages keep the run to seconds of wall time;
# the packaged thesis_spheres_shear.yaml is the full-size cell (docs/shear_cell.md).
name: smoke_shear
scene: shear_cell
shear:
  cell_length_d: 10
  cell_width_d: 5
  bed_height_d: 8
  normal_stress_pa: 5000
  shear_speed_m_s: 0.01
  shear_displacement_d: 3
  consolidate_time_s: 0.2
run:
  fill_time_s: 0.3
  settle_time_s: 0.3
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
