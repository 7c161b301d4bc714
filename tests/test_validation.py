"""The validation report's own logic: trend signs, Zhou's trends, friction pairs."""

from pathlib import Path

import pandas as pd
import pytest

from demcal.case import Case, load_case
from demcal.result import RunResult
from demcal.rundir import RunDir, finished_runs
from demcal.validation import THICKNESS_KEY, friction_pairs, thickness_points, trend_of, zhou_trends
from demcal.validation_report import plot_iso_beta, same_beta_pairs

from .conftest import CASES, REFERENCE
from .fake_calibration import fake_result


def test_trend_signs_need_a_slope_beyond_the_noise():
    assert trend_of([0.2, 0.4, 0.6], [20.0, 24.0, 28.0], [0.5, 0.5, 0.5]).sign == "+"
    assert trend_of([4, 8, 24], [28.0, 25.0, 19.0], [1.0, 1.0, 1.0]).sign == "−"
    flat = trend_of([0.2, 0.5, 0.8], [28.0, 28.6, 27.9], [1.0, 1.0, 1.0])
    assert flat.sign == "flat" and abs(flat.slope) < 2 * flat.slope_stderr
    # the same rise is no trend when each mean is four times as unsure
    assert trend_of([0.2, 0.4, 0.6], [20.0, 21.0, 22.0], [0.25] * 3).sign == "+"
    assert trend_of([0.2, 0.4, 0.6], [20.0, 21.0, 22.0], [1.0] * 3).sign == "flat"


def test_zhou_trends_from_the_reference_table():
    trends = zhou_trends(REFERENCE / "zhou2002_dem_parameters.csv")
    assert trends["mu_s_pp"] == "+" and trends["mu_r_pp"] == "+"
    assert trends["w"] == "−"  # a thicker box, a lower heap
    assert trends["rho"] == "+"
    assert trends["e"] == "flat" and trends["E"] == "flat"  # "28 +- 1"
    assert trends["d"] == "−"


def test_thickness_points_keep_the_bed_height():
    points = thickness_points(load_case(CASES / "glass_spheres.yaml"), 2)
    counts = {p.value: p.cases[0].particles.count for p in points}
    assert counts == {4: 2000, 8: 4000, 16: 8000, 24: 12000}
    assert all(p.key == THICKNESS_KEY and len(p.cases) == 2 for p in points)


def _result(case: Case, mu_s: float, mu_r: float, seed: int, beta: float) -> RunResult:
    changed = case.with_values(
        {
            "material.static_friction.pp": mu_s,
            "material.rolling_friction.pp": mu_r,
            "run.seed": seed,
        }
    )
    return fake_result(changed, beta=beta)


def test_friction_pairs_are_gathered_from_the_run_cache(tmp_path: Path):
    reference = load_case(CASES / "glass_spheres.yaml")
    other = load_case(CASES / "glass_spheres.yaml", ["particles.density_kg_m3=5000"])
    results = [
        _result(reference, 0.4, 5e-05, 1, 20.0),
        _result(reference, 0.4, 5e-05, 2, 22.0),
        _result(reference, 1.35, 4e-04, 1, 43.0),
        _result(other, 0.4, 5e-05, 1, 30.0),  # another material
        _result(reference, 0.9, 5e-05, 1, 28.0).model_copy(update={"status": "failed"}),
    ]
    for i, result in enumerate(results):  # a run cache of these results, as rundir writes it
        RunDir(tmp_path / str(i)).create()
        RunDir(tmp_path / str(i)).write(result)
    cached = finished_runs(tmp_path)
    assert len(cached) == 4  # the failed run is no measurement
    pairs = friction_pairs(cached, reference).sort_values("mu_s_pp").reset_index(drop=True)
    assert list(pairs["mu_s_pp"]) == [0.4, 1.35]
    assert pairs.loc[0, "beta"] == pytest.approx(21.0) and pairs.loc[0, "n"] == 2
    assert pairs.loc[0, "stderr"] == pytest.approx(1.0)
    path = plot_iso_beta(pd.concat([pairs, pairs.assign(mu_s_pp=[0.6, 0.9])]), tmp_path / "i.png")
    assert path.stat().st_size > 10_000
    # an empty cache has no pairs: the plane is drawn empty, not refused
    empty = friction_pairs(finished_runs(tmp_path / "no_runs"), reference)
    assert plot_iso_beta(empty, tmp_path / "empty.png").exists()


def test_different_friction_pairs_with_the_same_angle_are_found():
    pairs = pd.DataFrame(
        [
            {"mu_s_pp": 1.35, "mu_r_pp": 5e-05, "beta": 29.5, "n": 3, "stderr": 0.9},
            {"mu_s_pp": 0.9, "mu_r_pp": 5e-05, "beta": 28.1, "n": 3, "stderr": 0.2},
            {"mu_s_pp": 0.4, "mu_r_pp": 2e-04, "beta": 28.6, "n": 3, "stderr": 0.5},
            {"mu_s_pp": 0.4, "mu_r_pp": 5e-05, "beta": 20.3, "n": 3, "stderr": 0.6},
            {"mu_s_pp": 0.45, "mu_r_pp": 6e-05, "beta": 20.9, "n": 1, "stderr": float("nan")},
        ]
    )
    found = {(a["mu_s_pp"], b["mu_s_pp"]) for a, b in same_beta_pairs(pairs)}
    # 28–29.5° three ways; 20.3 and 20.9 agree but their friction barely differs
    assert found == {(1.35, 0.9), (1.35, 0.4), (0.9, 0.4)}
