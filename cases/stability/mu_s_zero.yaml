# No static friction: the grains should run off the plate almost entirely.
name: mu_s_zero
material:
  static_friction: {pp: 0.0, pw: 0.0}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
