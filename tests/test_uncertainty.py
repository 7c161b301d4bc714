"""Readings and their uncertainty: fit errors on heaps of known noise, the chord, the
seed-and-fit combination, and re-reading a finished run."""

import math

import numpy as np
import pytest

from demcal.case import load_case
from demcal.core.errors import MeasureError
from demcal.measure import measurement
from demcal.measure.readings import compare_readings
from demcal.measure.repose import MEASURE_VERSION, Reading, measure_heap
from demcal.measure.uncertainty import beta_error
from demcal.run.reuse import as_read_by
from demcal.run.runner import run_case
from demcal.scene.plan import plan_scene

from .conftest import CASES
from .heaps import FRAME, R, heap_surface, noisy_surface_grains


@pytest.mark.parametrize("roughness", [0.1, 0.3])
def test_the_fit_error_is_the_scatter_of_the_fitted_angle(roughness: float):
    """On many heaps of one slope and known surface noise, the spread of the fitted
    flank angle is what each fit's own standard error says it is."""
    surface = heap_surface(0.0, 0.08, 28.0, 28.0)
    rng = np.random.default_rng(7)
    angles, errors, beta_errors = [], [], []
    for _ in range(60):
        heap = measure_heap(*noisy_surface_grains(surface, rng, roughness * R).T, FRAME)
        angles.append(heap.profiles["front"].left.angle_deg)
        errors.append(heap.profiles["front"].left.stderr_deg)
        beta_errors.append(heap.beta_fit_stderr)
    assert np.mean(angles) == pytest.approx(28.0, abs=0.3)
    assert np.std(angles, ddof=1) == pytest.approx(np.mean(errors), rel=0.25)
    # β is the mean of four such fits: half the error of one
    assert np.mean(beta_errors) == pytest.approx(np.mean(errors) / 2, rel=0.25)


def test_rougher_heaps_have_larger_fit_errors():
    surface = heap_surface(0.0, 0.08, 30.0, 26.0)
    rng = np.random.default_rng(3)
    smooth = measure_heap(*noisy_surface_grains(surface, rng, 0.05 * R).T, FRAME)
    rough = measure_heap(*noisy_surface_grains(surface, rng, 0.5 * R).T, FRAME)
    assert rough.beta_fit_stderr > 3 * smooth.beta_fit_stderr


def test_every_reading_of_one_heap():
    # toe at the plate edge, so the chord (height over half the plate) is the slope too
    height = 0.15 * math.tan(math.radians(30.0))
    grains = noisy_surface_grains(heap_surface(0.0, height, 30.0, 30.0),
                                  np.random.default_rng(1), 0.05 * R)  # fmt: skip
    readings = [Reading(), Reading(band=(0.3, 0.85)), Reading(method="chord")]
    out = compare_readings(*grains.T, FRAME, readings)
    assert list(out) == ["fit 0.15-0.85", "fit 0.3-0.85", "chord"]
    for values in out.values():
        assert values.beta == pytest.approx(30.0, abs=1.5)
    assert out["chord"].beta_fit_stderr is None  # the chord is not a fit
    fit_error = out["fit 0.15-0.85"].beta_fit_stderr
    assert fit_error is not None and 0 < fit_error < 0.5


def test_a_reading_that_cannot_measure_says_why():
    flat = noisy_surface_grains(lambda x: np.full_like(x, 0.012), np.random.default_rng(2), 0.0)
    out = compare_readings(*flat.T, FRAME, [Reading(), Reading(method="chord")])
    assert "no heap" in (out["fit 0.15-0.85"].error or "") and out["chord"].beta is None


def test_seed_scatter_and_fit_error_combine_in_quadrature():
    error = beta_error([30.0, 32.0], [1.0, 1.0])
    assert error.mean == 31.0
    assert error.scatter == pytest.approx(1.0)  # sd √2, over √2 seeds
    assert error.fit == pytest.approx(1 / math.sqrt(2))
    assert error.combined == pytest.approx(math.sqrt(1.0 + 0.5))
    chord = beta_error([30.0, 32.0, 31.0], [None, None, None])
    assert math.isnan(chord.fit) and chord.combined == pytest.approx(chord.scatter)
    one = beta_error([30.0], [0.4])
    assert math.isnan(one.scatter) and math.isnan(one.combined) and one.fit == 0.4


def test_a_finished_run_is_read_again_under_another_reading(smoke_run):
    """The reading is not part of the deck: a case that differs only in `measure`
    shares the run directory, and gets its own angles from the stored final state."""
    runs = smoke_run.path.parent
    chord = run_case(load_case(CASES / "smoke.yaml", ["measure.method=chord"]), runs)
    assert chord.cached and chord.remeasured
    assert chord.run_dir == smoke_run.run_dir
    assert chord.reading is not None and chord.reading.method == "chord"
    assert chord.beta == pytest.approx(smoke_run.readings["chord"].beta)
    assert chord.beta_fit_stderr is None
    same = run_case(load_case(CASES / "smoke.yaml"), runs)
    assert same.beta == smoke_run.beta and not same.remeasured
    assert smoke_run.beta_fit_stderr > 0
    assert set(smoke_run.readings) == {
        "fit 0.15-0.85",
        "fit 0.3-0.85",
        "fit 0.5-0.9",
        "chord",
        "half_plate",
    }
    assert chord.bed == smoke_run.bed  # read again from the settled and final dumps


def test_a_run_measured_by_older_rules_is_measured_again(smoke_run, monkeypatch):
    """Cached heaps are re-read when the measurement rules changed since their run, and
    a heap the new rules refuse stops being a measurement."""
    case = load_case(CASES / "smoke.yaml")
    assert smoke_run.measure_version == MEASURE_VERSION
    old = smoke_run.model_copy(update={"measure_version": MEASURE_VERSION - 1, "beta": 89.0})
    again = as_read_by(old, case, plan_scene(case))
    assert again.remeasured and again.measure_version == MEASURE_VERSION
    assert again.beta == pytest.approx(smoke_run.beta)

    def refuse(*args, **kwargs):
        raise MeasureError("no heap at the front wall: the bed did not flow off into a heap")

    monkeypatch.setattr(measurement, "measure_heap", refuse)
    refused = as_read_by(old, case, plan_scene(case))
    assert refused.status == "failed" and refused.beta is None
    assert "did not flow off" in refused.message


def test_too_few_pairs_near_the_target_fall_back_to_every_pair():
    # (that the pairs near a steep target set its σ is tested on the ladder, in
    # test_calibrate.py::test_a_steep_target_is_judged_with_the_scatter_near_it)
    from demcal.measure.uncertainty import near_target

    shallow = [(29.5, 30.0, 30.5)] * 5  # sd 0.5°, 10 dof, far below the target
    steep = [(45.0, 47.0, 49.0)]  # sd 2°, only 2 dof near 48°
    assert near_target(shallow + steep, 48.0) == shallow + steep
