"""Contact-mechanics formulas used to plan a run. SI units throughout."""

from __future__ import annotations

import math

STANDARD_GRAVITY_M_S2 = 9.81


def youngs_modulus_from_shear(shear_modulus_pa: float, poisson_ratio: float) -> float:
    """Young's modulus E = 2 G (1 + ν) of an isotropic solid, in Pa."""
    return 2.0 * shear_modulus_pa * (1.0 + poisson_ratio)


def shear_modulus_from_youngs(youngs_modulus_pa: float, poisson_ratio: float) -> float:
    """Shear modulus G = E / (2 (1 + ν)), in Pa."""
    return youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))


def rayleigh_time_step(
    radius_m: float, density_kg_m3: float, shear_modulus_pa: float, poisson_ratio: float
) -> float:
    """Rayleigh time T_R = π R √(ρ/G) / (0.1631 ν + 0.8766), in s.

    The time a Rayleigh surface wave needs to cross a sphere (Li, Xu & Thornton 2005;
    the same expression as LIGGGHTS' ``fix check/timestep/gran``). DEM practice takes
    10–40 % of it as the time step; the reference thesis (Santos 2013) used 20 %.
    """
    return (
        math.pi
        * radius_m
        * math.sqrt(density_kg_m3 / shear_modulus_pa)
        / (0.1631 * poisson_ratio + 0.8766)
    )


def effective_radius(radius_a_m: float, radius_b_m: float) -> float:
    """R* = Ra Rb / (Ra + Rb); a wall is the limit Rb → ∞, so pass ``math.inf`` for it."""
    if math.isinf(radius_b_m):
        return radius_a_m
    return radius_a_m * radius_b_m / (radius_a_m + radius_b_m)


def effective_youngs_modulus(
    youngs_a_pa: float, poisson_a: float, youngs_b_pa: float, poisson_b: float
) -> float:
    """E* with 1/E* = (1 − νa²)/Ea + (1 − νb²)/Eb (Hertz contact)."""
    return 1.0 / ((1.0 - poisson_a**2) / youngs_a_pa + (1.0 - poisson_b**2) / youngs_b_pa)


def hertz_contact_time(
    radius_m: float,
    density_kg_m3: float,
    youngs_modulus_pa: float,
    poisson_ratio: float,
    impact_velocity_m_s: float,
) -> float:
    """Duration of an elastic Hertz collision of two equal spheres, in s.

    t_H = 2.87 (m*² / (R* E*² v))^(1/5) (Johnson 1985, eq. 11.24; the form LIGGGHTS'
    ``fix check/timestep/gran`` uses), with m* = m/2, R* = R/2 and E* of two equal
    bodies.
    """
    mass = density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3
    m_eff = mass / 2.0
    r_eff = radius_m / 2.0
    e_eff = effective_youngs_modulus(
        youngs_modulus_pa, poisson_ratio, youngs_modulus_pa, poisson_ratio
    )
    return 2.87 * (m_eff**2 / (r_eff * e_eff**2 * impact_velocity_m_s)) ** 0.2


def free_fall_speed(height_m: float) -> float:
    """Speed after falling ``height_m`` from rest, v = √(2 g h), in m/s."""
    return math.sqrt(2.0 * STANDARD_GRAVITY_M_S2 * max(height_m, 0.0))


def inertial_number(
    shear_rate_per_s: float, diameter_m: float, stress_pa: float, density_kg_m3: float
) -> float:
    """I = γ̇ d / √(σ / ρs): the ratio of the time a grain takes to fall into a hole
    under the confining stress to the time the shear takes to move it on (GDR MiDi 2004,
    Eur. Phys. J. E 14, 341; docs/shear_cell.md, 'Quasi-static')."""
    return shear_rate_per_s * diameter_m / math.sqrt(stress_pa / density_kg_m3)


def sphere_volume(radius_m: float) -> float:
    """Volume of a sphere, 4/3 π R³, in m³."""
    return 4.0 / 3.0 * math.pi * radius_m**3


def sphere_mass(radius_m: float, density_kg_m3: float) -> float:
    """Mass of a sphere, in kg."""
    return density_kg_m3 * sphere_volume(radius_m)


# --- rolling friction --------------------------------------------------------------
#
# Every LIGGGHTS rolling model (cdt, epsd, epsd2, epsd3; src/rolling_model_*.h) caps
# the rolling torque at μr · R* · F_n with a dimensionless ``coefficientRollingFriction``
# μr and the pair's effective radius R* = R_i R_j / (R_i + R_j) (R* = R_i on a wall).
# The sources write it three other ways (docs/flowbox.md, "Rolling
# friction: which number reaches LIGGGHTS"):
#   - Zhou et al. (2002): a rolling-resistance length λ, torque λ · F_n;
#   - EDEM's Hertz-Mindlin with RVD rolling friction (Santos 2013, §3.5.2, eqs.
#     3.34–3.37, the thesis's model): τ_i = −μ F_n R* ω̂_rel, the same magnitude as
#     LIGGGHTS' cap, so the coefficient passes unchanged;
#   - EDEM's standard rolling friction: τ_i = −μ F_n R_i ω̂_i, the grain's own radius.

ROLLING_FRICTION_CONVENTIONS = ("length_m", "liggghts", "edem_rvd", "edem_standard")


def rolling_friction_factor(
    convention: str, particle_radius_m: float, partner_radius_m: float
) -> float:
    """f with LIGGGHTS' ``coefficientRollingFriction`` = f × (the value in ``convention``).

    - ``length_m`` (Zhou 2002): torque λ F_n = μr R* F_n, so f = 1 / R*;
    - ``liggghts`` and ``edem_rvd`` (thesis eq. 3.36, torque μ R* F_n): f = 1;
    - ``edem_standard`` (torque μ R_i F_n): f = R_i / R* (2 between equal grains, 1 on
      a wall).

    ``partner_radius_m`` is the other sphere's radius, or ``math.inf`` for a wall, so
    Zhou's 0.05 mm (pp, R = 5 mm) gives 0.02 and his 0.1 mm (pw) gives 0.02.
    """
    r_eff = effective_radius(particle_radius_m, partner_radius_m)
    if convention == "length_m":
        return 1.0 / r_eff
    if convention in ("liggghts", "edem_rvd"):
        return 1.0
    if convention == "edem_standard":
        return particle_radius_m / r_eff
    raise ValueError(f"unknown rolling-friction convention {convention!r}")


def liggghts_rolling_friction(
    value: float, convention: str, particle_radius_m: float, partner_radius_m: float
) -> float:
    """A rolling-friction value in ``convention`` as LIGGGHTS' ``coefficientRollingFriction``
    (`rolling_friction_factor`)."""
    return value * rolling_friction_factor(convention, particle_radius_m, partner_radius_m)


def rolling_friction_in_convention(
    liggghts_value: float, convention: str, particle_radius_m: float, partner_radius_m: float
) -> float:
    """The inverse of `liggghts_rolling_friction`: a LIGGGHTS coefficient in ``convention``."""
    return liggghts_value / rolling_friction_factor(convention, particle_radius_m, partner_radius_m)


def jkr_pull_off_force(surface_energy_j_m2: float, effective_radius_m: float) -> float:
    """JKR pull-off force F = 3/2 π γ R* (Johnson, Kendall & Roberts 1971), as EDEM's JKR
    model takes its "surface energy" γ (so γ here is EDEM's, the thesis's γ)."""
    return 1.5 * math.pi * surface_energy_j_m2 * effective_radius_m


def cohesion_energy_density(
    surface_energy_j_m2: float, effective_radius_m: float, effective_youngs_pa: float
) -> float:
    """LIGGGHTS' ``cohesionEnergyDensity`` k (J/m³) equivalent to a JKR surface energy γ.

    SJKR adds F = k A with A ≈ π R* δ, the contact circle of the overlap δ. The
    mapping chosen here makes SJKR's force equal the JKR pull-off force F_po = 3/2 π γ R*
    at the overlap δ₀ where the Hertz repulsion 4/3 E* √R* δ^(3/2) equals F_po:

        δ₀ = (9 π γ √R* / (8 E*))^(2/3),    k = F_po / (π R* δ₀) = 3 γ / (2 δ₀).

    So k depends on the stiffness as well as on γ (a softer material overlaps more and
    needs a lower k for the same pull-off). Reference glass (γ = 0.15 J/m², R* = 2.5 mm,
    E* = 1.19e8 Pa) gives k ≈ 6e5 J/m³.
    """
    if surface_energy_j_m2 == 0.0:
        return 0.0
    root_r = math.sqrt(effective_radius_m)
    overlap = (9.0 * math.pi * surface_energy_j_m2 * root_r / (8.0 * effective_youngs_pa)) ** (
        2 / 3
    )
    return 1.5 * surface_energy_j_m2 / overlap


def flank_fit_points(
    bed_height_m: float,
    plate_width_m: float,
    angle_deg: float,
    band_fraction: float,
    bin_width_m: float,
) -> float:
    """How many profile bins one flank at ``angle_deg`` offers the slope fit (expected).

    Grains do not climb, so a heap on the plate is at most as high as the bed H above
    it: up to atan(2 H / W) it is a triangle across the plate (width W), and steeper
    it keeps a flat top at about H, its flanks rising H over a run of H / tan β. The
    fit reads ``band_fraction`` of that height, one point per bin. Measured here: 52°
    heaps on the reference 12 d bed kept a flat top at 125–130 mm (nominal 120 mm) and
    gave 11–18 points per flank.
    """
    slope = math.tan(math.radians(angle_deg))
    height = min(bed_height_m, slope * plate_width_m / 2.0)
    return band_fraction * height / slope / bin_width_m
