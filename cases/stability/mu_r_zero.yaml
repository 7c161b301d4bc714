# No rolling friction: the deck has no rolling_friction model at all.
name: mu_r_zero
material:
  rolling_friction: {convention: length_m, pp: 0.0, pw: 0.0}
