import math

import pytest

from demcal.physics.contact_mechanics import (
    effective_radius,
    hertz_contact_time,
    liggghts_rolling_friction,
    rayleigh_time_step,
    rolling_friction_in_convention,
    shear_modulus_from_youngs,
    youngs_modulus_from_shear,
)


def test_rayleigh_time_of_reference_sphere_matches_thesis():
    # docs/flowbox.md "Time step": T_R = 9.31e-5 s, Δt = 20 % = 1.86e-5 s (10 mm glass).
    t_r = rayleigh_time_step(0.005, 2500.0, 8.31e7, 0.3)
    assert t_r == pytest.approx(9.31e-5, rel=2e-3)
    assert 0.2 * t_r == pytest.approx(1.86e-5, rel=2e-3)


def test_rayleigh_time_scales_with_radius_and_stiffness():
    base = rayleigh_time_step(0.005, 2500.0, 8.31e7, 0.3)
    assert rayleigh_time_step(0.0025, 2500.0, 8.31e7, 0.3) == pytest.approx(base / 2)
    assert rayleigh_time_step(0.005, 2500.0, 4 * 8.31e7, 0.3) == pytest.approx(base / 2)


def test_youngs_modulus_of_reference_glass():
    # docs/flowbox.md: E = 2 G (1 + ν) = 2.16e8 Pa for G = 8.31e7 Pa, ν = 0.3.
    assert youngs_modulus_from_shear(8.31e7, 0.3) == pytest.approx(2.16e8, rel=1e-3)
    assert shear_modulus_from_youngs(youngs_modulus_from_shear(8.31e7, 0.3), 0.3) == (
        pytest.approx(8.31e7)
    )


def test_rolling_friction_length_to_liggghts_coefficient():
    # docs/flowbox.md: 0.05 mm pp → 0.02 (R* = R/2), 0.1 mm pw → 0.02 (R* = R).
    r = 0.005
    assert liggghts_rolling_friction(0.05e-3, "length_m", r, r) == pytest.approx(0.02)
    assert liggghts_rolling_friction(0.1e-3, "length_m", r, math.inf) == pytest.approx(0.02)


def test_rolling_friction_edem_and_liggghts_conventions():
    r = 0.005
    # EDEM's RVD torque μ R* F_n is LIGGGHTS' cap: the thesis's 0.05 / 0.1 pass unchanged.
    assert liggghts_rolling_friction(0.05, "edem_rvd", r, r) == 0.05
    assert liggghts_rolling_friction(0.1, "edem_rvd", r, math.inf) == 0.1
    # EDEM standard 0.05 with the particle's own radius is the length 0.25 mm: 0.1.
    assert liggghts_rolling_friction(0.05, "edem_standard", r, r) == pytest.approx(0.1)
    assert liggghts_rolling_friction(0.05, "edem_standard", r, math.inf) == pytest.approx(0.05)
    assert liggghts_rolling_friction(0.07, "liggghts", r, r) == 0.07
    for bad in ("mm", "edem"):
        with pytest.raises(ValueError):
            liggghts_rolling_friction(0.1, bad, r, r)


@pytest.mark.parametrize("convention", ["length_m", "liggghts", "edem_rvd", "edem_standard"])
@pytest.mark.parametrize("partner", [0.005, 0.003, math.inf])
def test_rolling_friction_conversion_round_trips(convention, partner):
    coefficient = liggghts_rolling_friction(0.07, convention, 0.004, partner)
    assert rolling_friction_in_convention(coefficient, convention, 0.004, partner) == (
        pytest.approx(0.07)
    )


def test_effective_radius():
    assert effective_radius(0.005, 0.005) == pytest.approx(0.0025)
    assert effective_radius(0.005, math.inf) == 0.005


def test_hertz_contact_time_falls_with_speed_and_stiffness():
    slow = hertz_contact_time(0.005, 2500.0, 2.16e8, 0.3, 0.1)
    fast = hertz_contact_time(0.005, 2500.0, 2.16e8, 0.3, 3.2)
    stiff = hertz_contact_time(0.005, 2500.0, 6.3e10, 0.3, 0.1)
    assert fast == pytest.approx(slow * 32 ** (-0.2))
    assert stiff < slow / 9
