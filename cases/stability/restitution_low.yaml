# Nearly plastic collisions.
name: restitution_low
material:
  restitution: {pp: 0.05, pw: 0.05}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
