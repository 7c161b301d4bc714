"""The valley's surrogate against a known β(μs, μr), and a calibration's valley.csv."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.calibrate.surrogate.valley import Sample, Surrogate, valley
from demcal.case import load_case
from demcal.measure.uncertainty import seed_scatter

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
    assert summary.status == "converged", summary.message
    rows = list(csv.DictReader((out / "valley.csv").open()))
    assert rows[0]["role"] == "answer" and len(rows) >= 3
    checked = [r for r in rows if r["check"] in ("confirmed", "refuted")]
    assert len(checked) >= 3 and int(checked[-1]["seeds"]) == 3
    assert all(float(r["mu_s_pp"]) <= 1.0 and float(r["mu_s_pw"]) <= 1.0 for r in rows)
    assert (out / "valley.png").stat().st_size > 10_000
    report = (out / "report.md").read_text()
    assert "One angle fixes a line" in report
    assert "| refuted |" in report or "| confirmed |" in report  # the checked points
    assert "No valley" not in report
    assert json.loads((out / "material.json").read_text())["valley"][1]["role"] == "valley"


def test_checked_valley_points_spread_along_mu_s():
    from demcal.calibrate.checks.valley_checks import pick_checks
    from demcal.calibrate.ladder.rungs import Point
    from demcal.calibrate.surrogate.valley import ValleyPoint

    points = [
        ValleyPoint(mu_s=float(s), mu_r=1e-4, beta_sd=1.0, mu_r_low=0.0, mu_r_high=2e-4)
        for s in np.linspace(0.05, 1.0, 9)
    ]
    picked = pick_checks(points, Point(1.0, 1e-4))
    assert [p.mu_s for p in picked] == pytest.approx([0.05, 0.525])
    assert pick_checks(points[-1:], Point(1.0, 1e-4)) == []  # none far enough from it


def test_several_targets_share_one_folder_and_the_later_ones_start_at_the_surrogate(
    tmp_path: Path,
):
    from demcal.calibrate.drivers.many import calibrate_targets
    from demcal.calibrate.record.journal import Journal, StartEntry
    from demcal.calibrate.record.targets_summary import TargetsSummary
    from demcal.core.errors import ReadError
    from demcal.core.record_file import read_record

    out = tmp_path / "cal"
    request = CalibrationRequest(load_case("glass_spheres"), 36.0, out_dir=out,
                                 runs_dir=tmp_path / "r", pictures=False)  # fmt: skip
    total = calibrate_targets(request, [36.0, 35.0], run_point=fake_run)
    assert [r.target for r in total.answers] == [36.0, 35.0]
    assert all(r.status == "converged" for r in total.answers)
    assert total.runs == sum(r.runs for r in total.answers)
    starts = [Journal(out / f"target_{t}deg" / "journal.jsonl").of_kind(StartEntry)[0]
              for t in ("36", "35")]  # fmt: skip
    assert starts[0].source == "case" and starts[1].source == "surrogate"
    first, second = total.answers
    assert second.runs < first.runs
    # targets.json is the same summary, sealed, and refused once edited
    stored = read_record(out / "targets.json", TargetsSummary, "targets", 1, "targets summary")
    assert stored == total
    edited = (out / "targets.json").read_text().replace('"runs": ', '"runs": 1', 1)
    (out / "targets.json").write_text(edited)
    with pytest.raises(ReadError, match="was edited"):
        read_record(out / "targets.json", TargetsSummary, "targets", 1, "targets summary")
    table = list(csv.DictReader((out / "targets.csv").open()))
    assert [float(r["target"]) for r in table] == [36.0, 35.0]
    assert "| [35](target_35deg/report.md) | converged |" in (out / "report.md").read_text()


def test_a_target_from_a_finished_run_is_read_in_the_calibrations_reading(tmp_path: Path):
    from demcal.calibrate.inputs.targets import resolve_targets, target_from_case
    from demcal.run.executor import LocalExecutor
    from demcal.run.rundir import RunDir

    from .test_validation import read_as

    spheres = load_case("thesis_spheres")  # read by chord
    folder = RunDir(tmp_path / "run")
    folder.create()
    folder.write(read_as(load_case("forma2"), fit=44.0, chord=48.0))
    targets, source = resolve_targets(None, str(tmp_path / "run"), spheres, tmp_path, 1)
    assert targets == [48.0] and "forma2" in source and "chord" in source
    # a case as the source: its mean over the calibration's seeds (fake runs: the mean's
    # arithmetic is under test, not LIGGGHTS)
    with LocalExecutor(lambda c: read_as(c, 40.0 + c.run.seed, 44.0 + c.run.seed)) as pool:
        lines: list[str] = []
        found = target_from_case(load_case("forma2"), spheres, pool, lines.append)
    assert found.beta_deg == 46.0 and "3 of 3 seeds 1–3" in found.source
    # the shape's runs can take many minutes: the user sees each one as it ends
    assert "forma2, seeds 1–3, read by chord" in lines[0]
    assert [line.split(": ")[-1].split(" (")[0] for line in lines[1:]] == ["45.00°", "46.00°",
                                                                          "47.00°"]  # fmt: skip


def test_a_proposal_finds_where_the_known_surface_crosses_the_target_on_a_segment():
    from demcal.calibrate.ladder.rungs import Point
    from demcal.calibrate.surrogate.valley import crossing_prediction as crossing

    rng = np.random.default_rng(2)
    grid = [(s, r) for s in np.linspace(0.05, 1.0, 4) for r in np.linspace(0.0, 1e-3, 4)]
    # two seeds a pair, as a calibration's rungs have: the seed scatter is measured
    samples = [Sample(s, r, plane(s, r) + rng.normal(0, 0.3)) for s, r in grid + grid]
    a, b = Point(0.5, 0.0), Point(0.5, 1e-3)  # along μr at μs 0.5
    t, sd = crossing(samples, (0.05, 1.0), (0.0, 1e-3), 35.0, a, b)
    assert 0.0 < sd <= 3.0  # where it is sure enough to propose
    exact = (35.0 - 20.0 - 12.0 * np.tanh(0.5 / 0.6)) / 15000.0 / 1e-3
    assert t == pytest.approx(exact, abs=0.05)
    assert crossing(samples, (0.05, 1.0), (0.0, 1e-3), 60.0, a, b) is None  # beyond b
    assert (
        crossing(samples[:2] + samples[16:18], (0.05, 1.0), (0.0, 1e-3), 35.0, a, b) is None
    )  # too few


def test_the_surrogate_saves_runs_of_a_calibration_and_its_proposals_are_kept(tmp_path: Path):
    from demcal.calibrate.record.journal import Journal, ProposalEntry

    runs = {}
    for surrogate in ("true", "false"):
        case = load_case("glass_spheres", [f"calibration.surrogate={surrogate}"])
        out = tmp_path / surrogate
        summary = calibrate(CalibrationRequest(case, 36.0, out_dir=out, runs_dir=tmp_path / "r"
                                               / surrogate, pictures=False),
                            run_point=fake_run)  # fmt: skip
        assert summary.status == "converged"
        assert summary.runs == summary.ladder_runs + summary.valley_runs
        runs[surrogate] = summary.ladder_runs
        proposals = Journal(out / "journal.jsonl").of_kind(ProposalEntry)
        assert bool(proposals) == (surrogate == "true")
        placed = [r["placed_by"] for r in csv.DictReader((out / "ladder.csv").open())]
        # a rung placed by the surrogate is one of its journaled proposals (it proposes
        # only where it is sure: here, beyond its runs, it declines and the blind move stays)
        assert placed.count("surrogate") <= sum(p.t is not None for p in proposals)
    assert runs["true"] < runs["false"]  # its local answer needs no confirmation seeds


def test_the_predicted_sd_grows_where_the_plane_is_extrapolated():
    # a ladder's runs: three rungs along μs at one μr, one rung up in μr; far along the
    # valley from them the plane is extrapolated, and the band must say so
    rng = np.random.default_rng(4)
    pairs = [(0.27, 1e-4), (0.36, 1e-4), (0.4, 1e-4), (0.24, 2e-4)]
    samples = [Sample(s, r, plane(s, r) + rng.normal(0, 0.8)) for s, r in pairs for _ in range(3)]
    surrogate = Surrogate(samples, (0.05, 1.0), (0.0, 1e-3), 0.8)
    _, near = surrogate.predict(np.array([0.36]), np.array([1e-4]))
    _, far = surrogate.predict(np.array([1.0]), np.array([0.9e-3]))
    assert near[0] < 0.8 < 2.0 < far[0]


def test_a_calibration_that_ends_at_its_start_probes_twice_for_a_valley(tmp_path: Path):
    # the target is the start's own β: the ladder moves nothing, so the valley needs
    # two probes across it (fake measurements: the probing is under test)
    out = tmp_path / "cal"
    case = load_case("glass_spheres", ["calibration.surrogate=false"])
    summary = calibrate(CalibrationRequest(case, 28.4, out_dir=out, runs_dir=tmp_path / "r",
                                           pictures=False), run_point=fake_run)  # fmt: skip
    assert summary.status == "converged" and summary.mu_s_pp == 0.4
    rows = list(csv.DictReader((out / "valley.csv").open()))
    assert len(rows) >= 3
    assert len([r for r in rows if r["check"] in ("confirmed", "refuted")]) >= 3
    assert summary.valley_runs == 2 + 2 * 3  # two one-seed probes, two checks


def test_the_valley_picture_shows_no_angle_over_90_and_nothing_far_from_the_runs():
    from demcal.calibrate.outputs.valley_plot import SHOWN_SD_DEG, shown_surface

    mean = np.array([30.0, 95.0, 50.0, -3.0])
    sd = np.array([0.5, 1.0, SHOWN_SD_DEG + 0.1, 1.0])
    surface = shown_surface(mean, sd)
    assert surface.mask.tolist() == [False, False, True, False]  # the far pair is left out
    assert surface.compressed().tolist() == [30.0, 90.0, 0.0]  # an angle of repose: 0–90°
