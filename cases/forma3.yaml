# Forma 3 of Santos (2013): 3-sphere clumps inscribed in a 10 mm diameter (see
# `demcal shapes`), 4200 of them as in the thesis, glass of Table 4.13.
# Runs on MPI ranks as spheres do (`demcal run forma3 --np 2`).
name: forma3
particles:
  shape: forma3
  count: 4200
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
