"""Whether stated errors hold: the coverage arithmetic on a surface whose truth is known,
the surrogate's sd on held-out points of a known function, and the answer's words."""

import math

import numpy as np
import pytest

from demcal.calibrate.ladder.answer import accept_local, seeds_to_floor, wide_tolerance
from demcal.calibrate.ladder.climb import Ladder
from demcal.calibrate.ladder.rungs import Point, StatedBeta
from demcal.calibrate.surrogate.coverage import Prediction, StatedAnswer, coverage, z_scores
from demcal.calibrate.surrogate.model import Sample, Surrogate, length_scale_bounds
from demcal.case import Calibration
from demcal.measure.uncertainty import interval_half_width
from tests.test_calibrate import START, FakeBench, monotone


def _truth(p: Point) -> float:
    """A known surface: β rises with both frictions and saturates in μs."""
    return 25.0 + 12.0 * math.tanh(p.mu_s / 0.4) + 40.0 * math.sqrt(p.mu_r)


def _answers(half_width_in_sd: float, n: int = 4000) -> list[StatedAnswer]:
    rng = np.random.default_rng(7)
    truth = rng.uniform(30.0, 45.0, n)
    measured = truth + rng.normal(0.0, 0.6, n)
    return [
        StatedAnswer(target=t, beta=m, half_width=half_width_in_sd * 0.6, tolerance=0.6, truth=t)
        for t, m in zip(truth, measured, strict=True)
    ]


def test_coverage_counts_how_often_the_truth_lies_in_the_stated_interval():
    # measurements drawn with sd 0.6 around a known truth: ± 1.96 sd covers 95 %,
    # ± 1 sd 68 %, and the truth is the target so every answer is within tolerance
    assert coverage(_answers(1.96)).within_stated == pytest.approx(0.95, abs=0.012)
    assert coverage(_answers(1.0)).within_stated == pytest.approx(0.683, abs=0.02)
    wide = coverage(_answers(1.0))
    assert wide.within_tolerance == 1.0 and wide.miss_mean == 0.0


def test_coverage_of_misses_from_the_target():
    answers = [
        StatedAnswer(target=35.0, beta=35.0, half_width=1.0, tolerance=0.5, truth=35.0 + d)
        for d in (0.1, -0.3, 0.7, 2.0)
    ]
    found = coverage(answers)
    assert found.within_stated == 0.75  # 2.0 lies outside ± 1
    assert found.within_tolerance == 0.5  # 0.1 and 0.3
    assert found.miss_mean == pytest.approx(0.775)
    assert math.isnan(coverage([]).within_stated)


def test_z_scores_tell_a_right_sd_from_an_overconfident_one():
    rng = np.random.default_rng(3)
    truth = rng.normal(0.0, 2.0, 5000)
    right = z_scores([Prediction(0.0, 2.0, t) for t in truth])
    bold = z_scores([Prediction(0.0, 0.5, t) for t in truth])
    assert right.within_limit == pytest.approx(0.954, abs=0.01)
    assert right.z_rms == pytest.approx(1.0, abs=0.03)
    assert bold.within_limit < 0.45 and bold.z_rms > 3.5


def _samples(pairs: list[Point], seeds: int, sd: float, rng) -> list[Sample]:
    return [
        Sample(p.mu_s, p.mu_r, _truth(p) + rng.normal(0.0, sd)) for p in pairs for _ in range(seeds)
    ]


def test_the_surrogates_sd_holds_on_held_out_points_of_a_known_function():
    """Fitted to 3 seeds a pair on a 4 × 4 grid over part of the plane, the surrogate's
    predicted sd covers the truth at held-out points between the runs (|z| ≤ 2 in at
    least 85 % of them) and is larger far from every run than near them."""
    rng = np.random.default_rng(11)
    grid = [Point.of(s, r) for s in (0.2, 0.35, 0.5, 0.65) for r in (0.02, 0.05, 0.08, 0.11)]
    surrogate = Surrogate(_samples(grid, 3, 0.9, rng), (0.05, 1.0), (0.0, 0.4), 0.9)
    held = [Point.of(s, r) for s in (0.27, 0.42, 0.57) for r in (0.035, 0.065, 0.095)]
    mean, sd = surrogate.predict(np.array([p.mu_s for p in held]), np.array([p.mu_r for p in held]))
    found = z_scores([Prediction(m, s, _truth(p)) for m, s, p in zip(mean, sd, held, strict=True)])
    assert found.within_limit >= 0.85
    _, far = surrogate.predict(np.array([0.05, 1.0]), np.array([0.4, 0.4]))
    assert far.min() > 3.0 * sd.max()


def test_length_scales_are_bounded_below_by_what_the_runs_resolve():
    x = np.array([[0.1, 0.5], [0.2, 0.5], [0.4, 0.5], [0.8, 0.5]])
    (low_s, high_s), (low_r, _) = length_scale_bounds(x)
    assert low_s == pytest.approx(0.1) and high_s == 10.0
    assert low_r == pytest.approx(0.05)  # one μr: the least length scale
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    # a 2 × 2 design resolves a plane, no wiggle shorter than the plane itself
    assert [low for low, _ in length_scale_bounds(corners)] == [1.0, 1.0]


def test_the_stated_interval_is_a_95_percent_one():
    # t(0.975, 4 dof) = 2.776; σ = 1, n = 4: 1.388; no pooled dof: the normal 1.96
    assert interval_half_width(1.0, 4, 4) == pytest.approx(1.388, abs=1e-3)
    assert interval_half_width(1.0, 4, 0) == pytest.approx(0.98)
    assert interval_half_width(1.0, 4, 1000, fit=0.5) == pytest.approx(
        1.962 * math.hypot(0.5, 0.5), abs=2e-3
    )


def _ladder_to_36(**options) -> Ladder:
    return Ladder(
        target=36.0,
        start=START,
        settings=Calibration(max_runs=40),
        mu_r_bounds=(0.0, 1.0e-3),
        mu_r_first_step=0.025e-3,
        evaluate=FakeBench(monotone, noise_sd=0.5, max_runs=40),
        **options,
    )


def test_a_converged_answer_says_its_interval_seeds_and_tolerance():
    outcome = _ladder_to_36().run()
    assert outcome.status == "converged" and outcome.stated is not None
    stated = outcome.stated
    assert stated.basis == "5 seeds"
    assert outcome.message.startswith(
        f"β = {stated.beta:.1f} ± {stated.half_width_deg:.1f}° (5 seeds, 95 %), "
        f"within the {outcome.tolerance_deg:.1f}° tolerance of 36°"
    )


def test_a_tolerance_wider_than_twice_the_floor_is_named_with_the_seeds_it_needs():
    stated = StatedBeta(48.0, 1.6, "5 seeds", 1.8, seeds_to_floor(1.8, 0.5))
    assert stated.seeds_to_floor == 52  # (2 · 1.8 / 0.5)² = 51.8
    (warning,) = wide_tolerance(stated, tolerance=1.61, floor_deg=0.5)
    assert "converged wide" in warning and "52 seeds" in warning
    assert wide_tolerance(stated, tolerance=0.9, floor_deg=0.5) == []


def test_a_local_answer_is_taken_only_when_as_sure_as_the_confirmation():
    # σ 1°, 8 pooled dof, 5 confirmation seeds: their interval is ± 2.306 · 1/√5 = 1.03°,
    # their tolerance 2σ/√5 = 0.894°
    tolerance = 2.0 / math.sqrt(5)
    sure = accept_local((36.2, 0.4, 20), 5, 1.0, 8, 0.5, 36.0, tolerance)
    assert sure is not None and sure.basis == "a local model over 20 runs"
    assert sure.half_width_deg == pytest.approx(2.306 * 0.4, abs=1e-3)
    assert accept_local((36.2, 0.6, 20), 5, 1.0, 8, 0.5, 36.0, tolerance) is None  # ± 1.18
    assert accept_local((37.0, 0.4, 20), 5, 1.0, 8, 0.5, 36.0, tolerance) is None  # beyond


def test_the_ladder_takes_a_local_answer_without_confirmation_seeds():
    outcome = _ladder_to_36(local_model=lambda p: (monotone(p), 0.05, 30)).run()
    assert outcome.status == "converged" and outcome.stated is not None
    assert outcome.stated.basis == "a local model over 30 runs"
    assert not any(r.role == "confirm" for r in outcome.rungs)
    assert "(a local model over 30 runs, 95 %)" in outcome.message


def _curved(p: Point) -> float:
    """The model benchmark's surface: β drops steeply at low μs (exp(−μs / 0.1))."""
    return 20.0 + 74.0 * math.sqrt(p.mu_r) - 18.0 * math.exp(-p.mu_s / 0.1)


def test_far_from_a_ladders_runs_the_surrogate_says_it_does_not_know():
    """A ladder's runs at μs 0.3–0.8 say nothing of the steep drop below μs 0.2: the
    surrogate's sd there must be of the size of its miss, not extrapolate the plane with
    confidence. The surrogate of before (no reach or trend term) missed here by 5–9
    predicted sd (sd 1.2–1.4° for misses of 6–13°); the goal of the valley checks is
    |z| ≤ 2 in 90 % of them, and these three corners are the hardest."""
    rng = np.random.default_rng(5)
    pairs = [
        (0.4, 0.05),
        (0.6, 0.05),
        (0.8, 0.05),
        (0.6, 0.1),
        (0.3, 0.08),
        (0.5, 0.12),
        (0.4, 0.1),
    ]
    ladder = [Point.of(s, r) for s, r in pairs]
    samples = [
        Sample(p.mu_s, p.mu_r, _curved(p) + rng.normal(0.0, 0.9)) for p in ladder for _ in range(3)
    ]
    surrogate = Surrogate(samples, (0.05, 1.0), (0.0, 0.4), 0.9)
    far = [Point.of(0.05, 0.1), Point.of(0.1, 0.12), Point.of(0.05, 0.2)]
    mean, sd = surrogate.predict(np.array([p.mu_s for p in far]), np.array([p.mu_r for p in far]))
    z = [(_curved(p) - m) / s for m, s, p in zip(mean, sd, far, strict=True)]
    assert max(abs(v) for v in z) <= 2.5, z
    assert sd.min() > 4.0
