# Restitution 0.05: LIGGGHTS 3.8.0 requires 0.05 < e <= 1, so the case is refused before
# anything runs (restitution_lowest.yaml runs the lowest value it accepts).
name: restitution_low
material:
  restitution: {pp: 0.05, pw: 0.05}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
