# The thesis's spheres as the thesis ran them (Santos 2013, Table 4.13; EDEM 2.4,
# Hertz-Mindlin with RVD rolling friction): 2000 glass spheres of 10 mm in the
# 40 d × 4 d × 40 d Zhou box with a 30 d plate. The reference case of demcal.
#
# Compared with: the thesis's β = 28.9° ± 1.49 (Table 4.17 run 1, Forma 1), 602 of
# 2000 spheres left on the plate, porosity 45.89 %. This case reads by chord (crest
# height over the run from the crest's edge to the plate's end), which can reach the
# thesis's clump angles too (46-51°); the thesis's own reading of these spheres is the
# half-plate chord (its eq. 4.3), `--set measure.method=half_plate`, which cannot
# exceed 38.7° on this bed (docs/validation.md, "Which reading"). Rolling friction is EDEM RVD's
# dimensionless coefficient (torque μ R* F_n, thesis eq. 3.36), which is the cap
# of LIGGGHTS' epsd2, so 0.05 and 0.1 reach the deck unchanged
# (docs/flowbox.md, "Rolling friction: which number reaches
# LIGGGHTS"). The torque's direction still differs between the models: EDEM RVD
# acts on each grain's rotation, LIGGGHTS on the relative rotation.
name: thesis_spheres
particles:
  diameter_m: 0.010
  count: 2000
  density_kg_m3: 2500
material:
  elastic: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}  # E = 2 G (1 + ν) = 2.16e8 Pa
  restitution: {pp: 0.5, pw: 0.25}
  static_friction: {pp: 0.4, pw: 0.6}
  rolling_friction: {convention: edem_rvd, model: epsd2, pp: 0.05, pw: 0.1}
wall: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}
measure: {method: chord}
