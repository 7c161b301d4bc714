"""Two observables' iso-lines and the region of pairs consistent with both targets, on
surfaces of known gradient."""

import math

import numpy as np
import pytest

from demcal.calibrate.surrogate.identifiability import (
    consistent_region,
    crossing_angle_deg,
    pins_the_pair,
)


def test_crossing_angle_of_known_gradients():
    assert crossing_angle_deg(np.array([1.0, 0.0]), np.array([0.0, 3.0])) == pytest.approx(90.0)
    assert crossing_angle_deg(np.array([1.0, 1.0]), np.array([-2.0, -2.0])) == pytest.approx(
        0.0, abs=1e-5
    )
    assert crossing_angle_deg(np.array([1.0, 0.0]), np.array([1.0, 1.0])) == pytest.approx(45.0)
    assert math.isnan(crossing_angle_deg(np.zeros(2), np.array([1.0, 0.0])))


def test_the_95_percent_region_covers_the_true_pair_95_percent_of_the_time():
    # β = 30 + 20 μs + 40 μr and ρ = 1500 − 300 μs − 200 μr: the truth at (0.5, 0.1);
    # each target read with its standard error, the pair solved from the two readings
    g_beta, g_rho = np.array([20.0, 40.0]), np.array([-300.0, -200.0])
    truth = np.array([0.5, 0.1])
    se_beta, se_rho = 0.4, 6.0
    rng = np.random.default_rng(1)
    jacobian = np.vstack([g_beta, g_rho])
    inside, draws = 0, 4000
    for _ in range(draws):
        error = rng.normal(0.0, [se_beta, se_rho])
        found = truth + np.linalg.solve(jacobian, error)
        region = consistent_region(*found, g_beta, g_rho, se_beta, se_rho)
        inside += region.contains(*truth)
    assert inside / draws == pytest.approx(0.95, abs=0.012)


def test_parallel_iso_lines_give_no_region_and_a_wide_region_does_not_pin_the_pair():
    assert consistent_region(0.5, 0.1, np.array([1.0, 2.0]), np.array([2.0, 4.0]), 0.1, 0.1) is None
    assert not pins_the_pair(None, (0.05, 1.0), (0.0, 0.4))
    # nearly parallel: the region stretches along the valley far beyond the bounds
    wide = consistent_region(0.5, 0.1, np.array([20.0, 40.0]), np.array([21.0, 40.0]), 0.4, 0.4)
    assert wide is not None and wide.half_width_mu_s > 0.5
    assert not pins_the_pair(wide, (0.05, 1.0), (0.0, 0.4))
    square = consistent_region(0.5, 0.1, np.array([20.0, 0.0]), np.array([0.0, 200.0]), 0.2, 0.2)
    assert square.half_width_mu_s == pytest.approx(2.448 * 0.2 / 20.0, rel=1e-3)
    assert pins_the_pair(square, (0.05, 1.0), (0.0, 0.4))


def test_the_crossing_angle_is_judged_in_axes_normalised_by_the_bounds():
    # μr a length: β rises 1e5 per metre of it, the density falls; in raw units both
    # gradients point along μr and the lines look parallel, on the bounds' scale they cross
    from demcal.calibrate.surrogate.identifiability import bound_scales

    beta, rho = np.array([12.0, 1.0e5]), np.array([-200.0, -3.0e5])
    scales = bound_scales((0.05, 1.0), (0.0, 4.0e-4))
    assert crossing_angle_deg(beta, rho) < 1.0
    normalised = crossing_angle_deg(beta, rho, scales)
    by_hand = math.degrees(
        math.acos(
            abs(np.dot(beta * scales, rho * scales))
            / (np.linalg.norm(beta * scales) * np.linalg.norm(rho * scales))
        )
    )
    assert normalised == pytest.approx(by_hand) and normalised > 30.0
    assert consistent_region(0.5, 2e-4, beta, rho, 0.3, 3.0) is None  # parallel raw
    assert consistent_region(0.5, 2e-4, beta, rho, 0.3, 3.0, scales=scales) is not None
