# Reference case: glass spheres in the Zhou flow box (Santos 2013, Table 4.13).
# 2000 spheres of 10 mm in a 40 d × 4 d × 40 d box with a 30 d plate; every
# key left out takes the reference value (see `demcal deck` for the full deck).
# The thesis measured β = 28.9° with this material (Zhou et al. 2002: ≈ 28.1°).
name: glass_spheres
particles:
  diameter_m: 0.010
  count: 2000
  density_kg_m3: 2500
material:
  elastic: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}
  restitution: {pp: 0.5, pw: 0.25}
  static_friction: {pp: 0.4, pw: 0.6}
  # Zhou's and the thesis's convention: a rolling-resistance length in metres
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
wall: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}
