"""The calibration directory: outputs, journal, resume after kill -9, refusals."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml

from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.journal import Journal, JournalHeader, RunRecord
from demcal.case import load_case
from demcal.core.errors import DemcalError

from .conftest import CASES, ROOT
from .fake_calibration import fake_result, fake_run

CASE_PATH = CASES / "glass_spheres.yaml"
CASE = load_case(CASE_PATH)


def run_records(out: Path, kind: str = "run") -> list[Any]:
    return [r for r in Journal(out / "journal.jsonl").read()[1] if r.kind == kind]


def test_outputs_of_a_calibration(tmp_path: Path):
    out = tmp_path / "cal"
    summary = calibrate(CalibrationRequest(CASE, 30.0, out_dir=out), run_point=fake_run)
    assert summary.status == "converged"
    for name in ("journal.jsonl", "ladder.csv", "calibrated.yaml", "report.md", "ladder.png"):
        assert (out / name).stat().st_size > 0, name
    stored = json.loads((out / "calibration.json").read_text())
    assert stored["schema_version"] == 1 and len(stored["content_sha256"]) == 64
    assert CalibrationDir(out).read_summary() == summary  # the written summary reads back
    rows = list(csv.DictReader((out / "ladder.csv").open()))
    assert rows[0]["role"] == "start" and rows[-1]["role"] == "confirm"
    assert {"rung", "mu_s_pp", "mu_r_pp", "mu_s_pw", "mu_r_pw", "beta_mean"} <= set(rows[0])
    # the calibrated case is a case file with the result, ready for `demcal run`
    calibrated = load_case(out / "calibrated.yaml")
    assert calibrated.material.static_friction.pp == summary.mu_s_pp
    assert calibrated.material.rolling_friction.pp == summary.mu_r_pp
    # the thesis's wall rule: μs_pw held, μr_pw following μr_pp (2 × for this case)
    assert calibrated.material.static_friction.pw == 0.6
    assert calibrated.material.rolling_friction.pw == pytest.approx(2 * summary.mu_r_pp)
    assert "converged" in (out / "calibrated.yaml").read_text().splitlines()[0]
    assert summary.runs == len(run_records(out))
    # the material card: the case's convention and LIGGGHTS coefficients, β ± E, its runs
    card = json.loads((out / "material.json").read_text())
    assert card["material"]["static_friction"]["pp"] == summary.mu_s_pp
    assert card["liggghts"]["coefficientFriction"] == [summary.mu_s_pp, 0.6]
    assert card["liggghts"]["coefficientRollingFriction"][0] == pytest.approx(
        summary.mu_r_pp / 0.0025
    )  # Zhou's length ÷ R* between 10 mm spheres
    assert card["rolling_model"] == "epsd2" and card["reading"] == "fit 0.15-0.85"
    assert card["beta_deg"] == pytest.approx(summary.beta) and len(card["seeds"]) >= 3
    lines = (out / "material.liggghts").read_text()
    assert "coefficientFriction peratomtypepair 2" in lines and "pair_style      gran" in lines


@pytest.mark.parametrize(
    ("rule", "point", "walls"),
    [
        ("thesis", (0.9, 0.2e-3), (0.6, 0.4e-3)),
        ("ratios", (0.6, 0.2e-3), (0.9, 0.4e-3)),
        ("ratios", (0.9, 0.2e-3), (1.0, 0.4e-3)),  # 1.5 × 0.9 capped at μs_max 1.0
        ("fixed", (0.9, 0.2e-3), (0.6, 0.1e-3)),
        # EDEM RVD coefficients (pw = 2 pp): 2 × 0.3 capped at LIGGGHTS' 0.4
        ("thesis", (0.9, 0.3), (0.6, 0.4)),
    ],
)
def test_wall_rules_never_push_a_wall_value_past_its_bound(rule, point, walls):
    from demcal.calibrate.inputs.friction_case import FrictionCase
    from demcal.calibrate.ladder.rungs import Point

    base = load_case("thesis_spheres") if point[1] > 0.01 else CASE
    friction = FrictionCase(base.with_values({"calibration.wall_rule": rule}))
    case = friction.base
    assert friction.wall_values(Point(*point)) == pytest.approx(walls)
    every = [case.calibration.mu_s_max, *friction.wall_values(Point(*point))[:1]]
    assert max(every) <= 1.0


def test_rerun_repeats_no_run(tmp_path: Path):
    out = tmp_path / "cal"
    first = calibrate(
        CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=fake_run
    )
    calls = []

    def counting(case):
        calls.append(case)
        return fake_run(case)

    again = calibrate(
        CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=counting
    )
    assert calls == []
    assert again.mu_s_pp == first.mu_s_pp and again.beta == first.beta
    assert (out / "ladder.csv").exists() and not (out / "ladder.png").exists()  # no pictures


def test_resume_after_kill_9(tmp_path: Path):
    reference = calibrate(
        CalibrationRequest(CASE, 33.0, out_dir=tmp_path / "whole", pictures=False),
        run_point=fake_run,
    )
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "tests.fake_calibration",
        str(CASE_PATH),
        str(out),
        "33",
        "0.15",
    ]
    process = subprocess.Popen(command, cwd=ROOT, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if (out / "journal.jsonl").exists() and len(run_records(out)) >= 5:
            break
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done_before = len(run_records(out))
    assert 5 <= done_before < reference.runs
    # the rest here, without the delay that was there only to kill the first process
    # mid-way: what resumes is the killed process's journal on disk
    resumed = calibrate(
        CalibrationRequest(CASE, 33.0, out_dir=out, pictures=False), run_point=fake_run
    )
    assert resumed.status == reference.status == "converged"
    assert resumed.mu_s_pp == reference.mu_s_pp
    assert resumed.mu_r_pp == reference.mu_r_pp
    assert resumed.runs == reference.runs
    assert resumed.runs_this_session == reference.runs - done_before
    counts = Counter((r.point, r.seed) for r in run_records(out))
    assert max(counts.values()) == 1  # no finished run was repeated


def _run_line(point: str, seed: int = 1) -> RunRecord:
    return RunRecord(point=point, mu_s=0.4, mu_r=0.0, seed=seed, status="ok", beta=30.0,
                     beta_fit_stderr=None, message=None, wall_time_s=1.0, run_dir=None,
                     mpi_ranks=1, cached=False)  # fmt: skip


def test_torn_journal_line_is_skipped_and_sealed(tmp_path: Path):
    journal = Journal(tmp_path / "j.jsonl")
    journal.append(JournalHeader(case_sha256="0" * 64, target=1.0))
    journal.append(_run_line("0.4/0"))
    with open(journal.path, "a") as handle:
        handle.write('{"kind": "run", "poi')  # what kill -9 mid-write leaves
    header, records = journal.read()
    assert header is not None and header.target == 1 and len(records) == 1
    journal.append(_run_line("0.5/0"))
    _, records = journal.read()
    assert [r.point for r in records] == ["0.4/0", "0.5/0"]


def test_journal_of_another_target_is_refused(tmp_path: Path):
    out = tmp_path / "cal"
    calibrate(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=fake_run)
    with pytest.raises(DemcalError, match="another calibration"):
        calibrate(CalibrationRequest(CASE, 31.0, out_dir=out, pictures=False), run_point=fake_run)
    fresh = calibrate(
        CalibrationRequest(CASE, 31.0, out_dir=out, fresh=True, pictures=False), run_point=fake_run
    )
    assert fresh.target == 31.0


def test_failed_runs_are_retried_once_and_never_measured(tmp_path: Path):
    def flaky(case):
        if case.run.seed == 2:
            return fake_result(case, "unstable", wall_time_s=1.0)
        return fake_run(case)

    out = tmp_path / "cal"
    calibrate(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=flaky)
    records = run_records(out)
    seeds = {r.seed for r in records}
    assert 2 in seeds and 1002 in seeds  # the retry used a new seed
    # each correction is journaled where it was made: one retry per failed seed-2 run
    actions = run_records(out, "action")
    failures = [r for r in records if r.seed == 2 and r.status == "unstable"]
    assert len(actions) == len(failures) >= 1
    assert all(a.action == "retry with seed 1002" for a in actions)
    assert {a.point for a in actions} == {r.point for r in failures}
    assert all(r.beta is None for r in records if r.status != "ok")
    rows = list(csv.DictReader((out / "ladder.csv").open()))
    assert int(rows[0]["n_seeds"]) == 3
    assert int(rows[0]["failed_runs"]) == 1  # the retried failure is still counted


def test_a_replicate_whose_retry_fails_too_is_lost_and_counted_twice(tmp_path: Path):
    def broken(case):
        if case.run.seed in (2, 1002):
            return fake_result(case, "failed", wall_time_s=1.0)
        return fake_run(case)

    out = tmp_path / "cal"
    calibrate(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=broken)
    start = next(csv.DictReader((out / "ladder.csv").open()))
    assert (int(start["n_seeds"]), int(start["failed_runs"])) == (2, 2)
    result = CalibrationDir(out).read_summary()
    assert any("runs at the calibrated friction pair failed" in w for w in result.warnings)
    assert "runs at the calibrated friction pair failed" in (out / "report.md").read_text()


def test_jobs_beyond_cores_are_refused(tmp_path: Path):
    with pytest.raises(DemcalError, match="cores"):
        calibrate(
            CalibrationRequest(CASE, 30.0, out_dir=tmp_path, jobs=(os.cpu_count() or 1) + 1),
            run_point=fake_run,
        )


def test_calibrated_yaml_is_plain_yaml(tmp_path: Path):
    out = tmp_path / "cal"
    calibrate(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=fake_run)
    data = yaml.safe_load((out / "calibrated.yaml").read_text())
    assert data["name"] == "glass_spheres"


def test_a_second_calibration_of_the_same_folder_is_refused(tmp_path: Path):
    import threading

    out = tmp_path / "cal"
    started, release = threading.Event(), threading.Event()

    def slow(case):
        started.set()
        release.wait(10)
        return fake_run(case)

    first = threading.Thread(
        target=calibrate,
        args=(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False),),
        kwargs={"run_point": slow},
    )
    first.start()
    assert started.wait(10)
    try:
        with pytest.raises(DemcalError, match="another demcal is running this calibration"):
            calibrate(
                CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=fake_run
            )
    finally:
        release.set()
        first.join()


def test_flanks_too_short_to_fit_are_warned_of(tmp_path: Path):
    from demcal.calibrate.drivers.calibration import scene_warnings
    from demcal.physics.contact_mechanics import flank_fit_points

    # across the plate up to atan(2 H / W) = 38.7°: 0.7 of a 15 d run in 0.5 d bins
    assert flank_fit_points(0.12, 0.30, 30.0, 0.7, 0.005) == pytest.approx(21.0)
    # steeper, a flat top at the bed height: a 12 d rise over 12 d / tan 45°
    assert flank_fit_points(0.12, 0.30, 45.0, 0.7, 0.005) == pytest.approx(16.8)
    case = CASE  # a 12 d bed over a 30 d plate
    assert scene_warnings(case, 35.0) == []
    assert scene_warnings(case, 48.4) == []  # 15 points; the 52° heaps gave 11-18
    (warning,) = scene_warnings(case, 70.0)  # 16.8 / tan 70° = 6.1 points
    assert "only about 6 profile points" in warning
    assert "bed_height_d to at least 16 d" in warning  # 8 × 0.5 d × tan 70° / 0.7 = 15.7
    lines = []
    summary = calibrate(
        CalibrationRequest(CASE, 70.0, out_dir=tmp_path / "cal", pictures=False),
        lines.append,
        fake_run,
    )
    assert summary.warnings == [warning]
    assert f"warning: {warning}" in lines
    assert warning in (tmp_path / "cal" / "report.md").read_text()
    tall = load_case(CASE_PATH, ["geometry.bed_height_d=16", "particles.count=2700"])
    assert scene_warnings(tall, 70.0) == []
    narrow = load_case(CASE_PATH, ["geometry.plate_width_d=8", "measure.bin_width_d=1"])
    (warning,) = scene_warnings(narrow, 40.0)  # 0.7 × 4 d / 1 d = 2.8 points at most
    assert "Lower measure.bin_width_d or widen geometry.plate_width_d" in warning


def test_a_lone_run_takes_the_idle_slots_as_mpi_ranks(tmp_path: Path):
    calls = []

    def recording(case):
        m = case.material
        calls.append(((m.static_friction.pp, m.rolling_friction.pp), case.mpi_ranks))
        return fake_run(case)

    summary = calibrate(CalibrationRequest(CASE, 40.0, out_dir=tmp_path / "cal", jobs=2,
                                           pictures=False), None,
                        recording)  # fmt: skip
    assert summary.status == "converged"
    runs_at = Counter(point for point, _ in calls)
    lone = {point for point, n in runs_at.items() if n == 1}
    assert lone, "the ladder scouted no rung with a single seed"
    # a scout (one new run) spreads over both slots; the start's three seeds run one
    # rank per slot
    assert all(ranks == 2 for point, ranks in calls if point in lone)
    assert [ranks for point, ranks in calls if point == (0.4, 5e-05)] == [1, 1, 1]
    records = run_records(tmp_path / "cal")
    assert {r.mpi_ranks for r in records} == {1, 2}
    clumps = []
    calibrate(
        CalibrationRequest(
            load_case(CASES / "forma3.yaml"),
            40.0,
            out_dir=tmp_path / "clumps",
            jobs=2,
            pictures=False,
        ),
        None,
        lambda case: clumps.append(case.mpi_ranks) or fake_run(case),
    )
    assert set(clumps) == {1, 2}  # clumps spread over idle slots as spheres do
    kept = []
    calibrate(
        CalibrationRequest(CASE.with_values({"calibration.spread_lone_runs": False}), 40.0,
                           out_dir=tmp_path / "kept", jobs=2, pictures=False),
        None,
        lambda case: kept.append(case.mpi_ranks) or fake_run(case),
    )  # fmt: skip
    assert len(kept) == len(calls) and set(kept) == {1}  # the same ladder, on one rank


def test_journal_run_lines_are_typed_records(tmp_path: Path):
    from demcal.core.errors import ReadError

    out = tmp_path / "cal"
    calibrate(CalibrationRequest(CASE, 30.0, out_dir=out, pictures=False), run_point=fake_run)
    records = Journal(out / "journal.jsonl").runs()
    assert records and all(r.ok and isinstance(r.seed, int) for r in records)
    assert records == run_records(out)  # the line round trips
    broken = Journal(tmp_path / "broken.jsonl")
    broken.path.write_text('{"kind": "run", "point": "0.4/5e-05"}\n')  # no seed, no status
    with pytest.raises(
        ReadError, match=r"line 1: not a demcal journal entry \(run.mu_s: Field required"
    ):
        broken.runs()


def test_local_model_values_are_journaled_and_a_rerun_decides_the_same(tmp_path: Path):
    """Each pair the local model was asked about is kept in the journal (`LocalEntry`),
    so a rerun, whose surrogate would also see later runs, takes the same answers and
    repeats no run."""
    from demcal.calibrate.drivers.many import calibrate_targets

    request = CalibrationRequest(CASE, 30.0, out_dir=tmp_path / "cal", pictures=False)
    first = calibrate_targets(request, [30.0, 31.0], run_point=fake_run)
    asked = run_records(tmp_path / "cal" / "target_31deg", "local")
    assert asked and all(e.point for e in asked)
    calls = []

    def counting(case):
        calls.append(case)
        return fake_run(case)

    again = calibrate_targets(request, [30.0, 31.0], run_point=counting)
    assert calls == []
    keys = ("status", "beta", "beta_interval_deg", "beta_basis", "mu_s_pp", "mu_r_pp")
    assert [{k: getattr(r, k) for k in keys} for r in again.answers] == [
        {k: getattr(r, k) for k in keys} for r in first.answers
    ]
