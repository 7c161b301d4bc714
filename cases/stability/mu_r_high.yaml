# High rolling friction (0.8 mm): slow avalanches, the thesis needed 55-60 s.
name: mu_r_high
material:
  rolling_friction: {convention: length_m, pp: 0.8e-3, pw: 1.6e-3}
run: {max_time_s: 40}
