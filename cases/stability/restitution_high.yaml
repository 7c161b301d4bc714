# Nearly elastic collisions: the bed takes long to calm.
name: restitution_high
material:
  restitution: {pp: 0.95, pw: 0.95}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
