# A time step of one Rayleigh time: expected to end unstable.
name: time_step_1_rayleigh
run: {time_step_fraction: 1.0, unsafe_time_step: true}
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
