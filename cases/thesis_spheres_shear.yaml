# The thesis's spheres (thesis_spheres.yaml's material, unchanged) in the shear cell
# instead of the flow box: a periodic cell 20 d along the shear and 10 d across it
# (a ring shear cell unrolled), a 10 d bed (about 2300 grains) on a rough base of the
# same grains, consolidated at 5 kPa under a vaned lid and sheared 3 d at 0.01 m/s
# (inertial number about 7e-4, quasi-static). μ_eff is read over the last half of the travel
# (docs/shear_cell.md). The thesis ran no shear test: this is the second test demcal
# offers for the pair, not a comparison with a published number.
name: thesis_spheres_shear
scene: shear_cell
particles:
  diameter_m: 0.010
  density_kg_m3: 2500
material:
  elastic: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}  # E = 2 G (1 + ν) = 2.16e8 Pa
  restitution: {pp: 0.5, pw: 0.25}
  static_friction: {pp: 0.4, pw: 0.6}
  rolling_friction: {convention: edem_rvd, model: epsd2, pp: 0.05, pw: 0.1}
wall: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}
shear:
  cell_length_d: 20
  cell_width_d: 10
  bed_height_d: 10
  normal_stress_pa: 5000
  shear_speed_m_s: 0.01
  shear_displacement_d: 3
