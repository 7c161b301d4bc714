"""The valley's surrogate against a known β(μs, μr), and a calibration's valley.csv."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from demcal.calibration import CalibrationRequest, calibrate
from demcal.case import load_case
from demcal.valley import Sample, Surrogate, seed_scatter, valley

from .fake_calibration import fake_run


def plane(mu_s: float, mu_r: float) -> float:
    return 20.0 + 12.0 * np.tanh(mu_s / 0.6) + 15000.0 * mu_r


def test_the_surrogate_finds_the_known_line_of_equal_beta():
    rng = np.random.default_rng(1)
    grid = [(s, r) for s in np.linspace(0.05, 1.0, 5) for r in np.linspace(0.0, 1e-3, 5)]
    samples = [Sample(s, r, plane(s, r) + rng.normal(0, 0.5)) for s, r in grid]
    surrogate = Surrogate(samples, (0.05, 1.0), (0.0, 1e-3), 0.5)
    points = valley(surrogate, 35.0)
    assert len(points) >= 6  # the whole μs range but its lowest end reaches 35°
    for p in points:
        exact = (35.0 - 20.0 - 12.0 * np.tanh(p.mu_s / 0.6)) / 15000.0
        assert p.mu_r == pytest.approx(exact, abs=0.06e-3)
        assert p.mu_r_low <= p.mu_r <= p.mu_r_high
    # a lower μs needs more rolling friction along the valley
    assert [p.mu_r for p in points] == sorted((p.mu_r for p in points), reverse=True)
    assert valley(surrogate, 70.0) == []  # out of reach everywhere


def test_seed_scatter_pools_the_replicated_points():
    assert seed_scatter([(30.0, 32.0), (20.0,), (10.0, 11.0, 12.0)]) == pytest.approx(
        np.sqrt((2.0 + 2.0) / 3.0)
    )
    assert seed_scatter([(30.0,)]) == 1.0  # nothing replicated: the default


def test_a_calibration_writes_its_valley_with_two_points_run(tmp_path: Path):
    # the calibration's own ladder (μs to its bound, then μr) is the surrogate's data;
    # fake_run stands in for LIGGGHTS: the valley's machinery is under test here
    out = tmp_path / "cal"
    case = load_case("glass_spheres")
    summary = calibrate(CalibrationRequest(case, 36.0, out_dir=out, runs_dir=tmp_path / "r"),
                        run_point=fake_run)  # fmt: skip
    assert summary["status"] == "converged", summary["message"]
    rows = list(csv.DictReader((out / "valley.csv").open()))
    assert rows[0]["role"] == "answer" and len(rows) >= 3
    checked = [r for r in rows if r["check"] in ("confirmed", "refuted")]
    assert len(checked) >= 3 and int(checked[-1]["seeds"]) == 3
    assert all(float(r["mu_s_pp"]) <= 1.0 and float(r["mu_s_pw"]) <= 1.0 for r in rows)
    assert (out / "valley.png").stat().st_size > 10_000
    assert json.loads((out / "material.json").read_text())["valley"][1]["role"] == "valley"


def test_checked_valley_points_spread_along_mu_s():
    from demcal.calibrate import Point
    from demcal.valley import ValleyPoint
    from demcal.valley_report import pick_checks

    points = [ValleyPoint(s, 1e-4, 1.0, 0.0, 2e-4) for s in np.linspace(0.05, 1.0, 9)]
    picked = pick_checks(points, Point(1.0, 1e-4))
    assert [p.mu_s for p in picked] == pytest.approx([0.05, 0.525])
    assert pick_checks(points[-1:], Point(1.0, 1e-4)) == []  # none far enough from it
