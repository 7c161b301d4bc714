# A demcal case for your own material: edit the values, then
#   demcal check THIS_FILE       the soundness checks (time step, overlap, cost)
#   demcal run THIS_FILE         one run: four flank angles, β, a picture
#   demcal calibrate THIS_FILE --target YOUR_ANGLE
# Units are in the key names (_m metres, _pa pascal, _kg_m3 kg/m³, _s seconds, _d a
# length in particle diameters). Every key left out takes the reference scene's value
# (`demcal deck THIS_FILE` prints the whole deck); `docs/flowbox.md` is the scene.
name: my_material  # letters, digits, _ . - (it names the run folder and outputs)

particles:
  diameter_m: 0.010  # the grain's diameter (a clump: its volume-equivalent sphere)
  count: 2000  # grains in the bed; the bed is 40 d × 4 d × 12 d by default
  density_kg_m3: 2500  # the solid's density, not the bulk density
  shape: sphere  # sphere, forma1–forma4 (the thesis's clumps) or custom (a clump list)
  size_sd_fraction: 0.0  # normal size spread: 0.05 is ±5 % (one sd)

material:
  # give either youngs_modulus_pa or shear_modulus_pa with the Poisson ratio
  elastic: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}  # E = 2 G (1 + ν) = 2.16e8 Pa
  restitution: {pp: 0.5, pw: 0.25}  # particle–particle, particle–wall
  static_friction: {pp: 0.4, pw: 0.6}
  # Rolling friction in the convention your source uses, converted by demcal
  # (docs/flowbox.md, "Rolling friction"): liggghts, edem_rvd (EDEM's RVD, passed
  # unchanged), edem_standard, or length_m (Zhou's lengths, in metres).
  rolling_friction: {convention: edem_rvd, model: epsd2, pp: 0.05, pw: 0.1}

wall: {poisson_ratio: 0.3, shear_modulus_pa: 8.31e7}  # the box and plate's material

# How a flank angle is read: chord (crest height over the run to the plate's edge,
# the thesis's screenshots) or fit (a line fitted along the flank). Compare a
# measured angle only in the reading that produced it.
measure: {method: chord}

run:
  seed: 1  # the packing; a study or calibration adds seeds from here
  time_step_fraction: 0.5  # of the smallest sphere's Rayleigh time (demcal check)
