# Nearly plastic contacts: restitution 0.06, just above LIGGGHTS's floor of 0.05.
name: restitution_lowest
material:
  restitution: {pp: 0.06, pw: 0.06}
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
