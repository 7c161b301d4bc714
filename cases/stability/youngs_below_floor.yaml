# Zhou's E = 2.16e6 Pa, below the 5e6 Pa LIGGGHTS 3.8 accepts in SI units: refused.
name: youngs_below_floor
material:
  elastic: {poisson_ratio: 0.3, youngs_modulus_pa: 2.16e6}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
