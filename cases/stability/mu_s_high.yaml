# The highest static friction of the thesis's ladder.
name: mu_s_high
material:
  static_friction: {pp: 1.35, pw: 2.025}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
# above a friction of 1 the default 0.5 Rayleigh times lost atoms on the full scene
# (demcal check warns above 0.4 there; demcal/checks.py, rayleigh_warn)
run: {time_step_fraction: 0.4}
