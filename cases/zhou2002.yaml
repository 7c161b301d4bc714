# Zhou, Xu, Yu & Zulli (2002)'s base DEM case
# (tests/data/reference/zhou2002_dem_parameters.csv): 2000 spheres of 10 mm, box
# 4 d thick, ρ 2500 kg/m³, ν 0.3, e 0.4, μs_pp 0.4 with μs_pw = 1.5 μs_pp, rolling
# friction as his lengths, μr_pp 0.05 mm with μr_pw = 2 μr_pp (LIGGGHTS 0.02 and
# 0.02 after ÷ R*).
#
# Compared with: Zhou's ≈ 28.1° for this base case and his trends over each
# parameter's range (`make validate`), in the fit reading (the secondary
# descriptions this project has do not say how Zhou read his angles).
#
# Young's modulus: Zhou's own 2.16e6 Pa, for grains and walls. LIGGGHTS 3.8 takes a
# modulus below 5e6 Pa in SI units only after `soft_particles yes`
# (src/global_properties.cpp), which demcal writes into the deck for this case and for
# no case stiffer than 5e6 Pa. (Until 2026-12-20 this case ran 5e6 Pa, in the belief
# that LIGGGHTS could not go lower.) Zhou himself found β insensitive to E over
# 1e5–1e8 Pa (27 ± 1°).
name: zhou2002
particles:
  diameter_m: 0.010
  count: 2000
  density_kg_m3: 2500
material:
  elastic: {poisson_ratio: 0.3, youngs_modulus_pa: 2.16e6}
  restitution: {pp: 0.4, pw: 0.4}
  static_friction: {pp: 0.4, pw: 0.6}
  rolling_friction: {convention: length_m, model: epsd2, pp: 0.05e-3, pw: 0.1e-3}
wall: {poisson_ratio: 0.3, youngs_modulus_pa: 2.16e6}
geometry: {box_thickness_d: 4}
measure: {method: fit}
# This soft material creeps: at the default 20 s two seeds of three were still
# moving (the heap rule: no 1 d column changing by 2 grains for 0.5 s).
# At his E the Rayleigh time is 9.3e-4 s; half of it would move a grain falling from
# the fill height by more than half the neighbour skin in one step (`demcal check`
# fails it), so this case steps at 0.2 T_R = 1.9e-4 s (his own: 1e-6 to 1e-5 s).
run: {max_time_s: 40, time_step_fraction: 0.2}
