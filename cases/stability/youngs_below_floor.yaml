# E = 5e4 Pa, below demcal's floor of 1e5 Pa (LIGGGHTS takes it with soft_particles
# yes, but a 10 mm grain then sinks into its neighbours by several per cent): refused.
name: youngs_below_floor
material:
  elastic: {poisson_ratio: 0.3, youngs_modulus_pa: 5.0e4}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
