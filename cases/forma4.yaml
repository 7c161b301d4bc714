# Forma 4 of Santos (2013): 4-sphere clumps inscribed in a 10 mm diameter (see
# `demcal shapes`), 4000 of them as in the thesis, glass of Table 4.13.
# Runs on MPI ranks as spheres do (`demcal run forma4 --np 2`).
name: forma4
particles:
  shape: forma4
  count: 4000
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
