# Cohesive glass spheres (Santos 2013): JKR surface energy γ_pp 0.15 J/m² and
# γ_pw 0.01 J/m², sizes normally distributed with σ = 0.05 R. LIGGGHTS' SJKR takes
# an energy density instead: see physics.cohesion_energy_density for the mapping.
name: glass_spheres_jkr
particles:
  count: 2000
  size_sd_fraction: 0.05
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
  cohesion:
    model: sjkr
    surface_energy_j_m2: {pp: 0.15, pw: 0.01}
