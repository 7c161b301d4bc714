# The real stiffness of glass (E ≈ 63 GPa): a time step ~17× smaller than the soft
# reference's, so a shorter, smaller scene (500 spheres in a 20 d box).
name: glass_stiff
particles: {count: 500}
material:
  elastic: {poisson_ratio: 0.22, youngs_modulus_pa: 6.3e10}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
wall: {poisson_ratio: 0.22, youngs_modulus_pa: 6.3e10}
geometry: {box_length_d: 20, box_height_d: 20, plate_width_d: 14, bed_height_d: 10, fill_height_d: 18}
run: {fill_time_s: 0.5, settle_time_s: 0.5, max_time_s: 8}
