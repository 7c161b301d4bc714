# Forma 2 of Santos (2013): 2-sphere clumps inscribed in a 10 mm diameter (see
# `demcal shapes`), 5200 of them as in the thesis, glass of Table 4.13.
# Runs on MPI ranks as spheres do (`demcal run forma2 --np 2`).
name: forma2
particles:
  shape: forma2
  count: 5200
material:
  rolling_friction: {convention: length_m, pp: 0.05e-3, pw: 0.1e-3}
