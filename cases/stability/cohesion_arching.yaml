# γ = 0.20 J/m²: the thesis saw the grains arch and stick to the walls.
name: cohesion_arching
particles: {size_sd_fraction: 0.05}
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
  cohesion:
    surface_energy_j_m2: {pp: 0.20, pw: 0.20}
