# A time step of five Rayleigh times: expected to end unstable.
name: time_step_5_rayleigh
run: {time_step_fraction: 5.0, unsafe_time_step: true}
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
