"""Progress a person can follow when stdout and stderr are a file (nohup, CI): a line
at least every few seconds, for a run and for a calibration."""

import itertools
import re
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import pytest

import demcal.calibrate.execution.evaluator
from demcal.calibrate.checks.valley_checks import valley_budget
from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.case import load_case
from demcal.run.rundir import RunDir

from .conftest import CASES, ROOT
from .fake_calibration import fake_run

MAX_GAP_S = 5.0
# The smoke run lasts 3 s on an idle machine, less than one heartbeat after its stage
# lines: 12 s simulated at a fixed end make it outlast a few (about 8 s of wall time).
LONG_ENOUGH = ["--set", "run.rest.rule=fixed_time", "--set", "run.max_time_s=12"]


@pytest.mark.liggghts
def test_a_piped_run_writes_a_progress_line_every_few_seconds(tmp_path: Path):
    log = tmp_path / "log.txt"
    with open(log, "w") as handle:
        started = time.monotonic()
        subprocess.run(
            [sys.executable, "-m", "demcal", "run", str(CASES / "smoke.yaml"), "--seed", "3",
             "--out", str(tmp_path / "runs"), "--no-render", "--no-plot", *LONG_ENOUGH],
            cwd=ROOT, stdout=handle, stderr=subprocess.STDOUT, check=True, timeout=300,
        )  # fmt: skip
        wall = time.monotonic() - started
    lines = [line for line in log.read_text().splitlines() if line.startswith("[")]
    stamps = [datetime.strptime(line[1:9], "%H:%M:%S") for line in lines]
    assert len(stamps) >= wall / MAX_GAP_S - 1  # steadily, not only at the end
    gaps = [(b - a).total_seconds() % 86400 for a, b in itertools.pairwise(stamps)]
    assert max(gaps) <= MAX_GAP_S, lines
    stages = {line.split(": ", 1)[1].split(" · ")[0] for line in lines}
    assert {"fill", "settle", "gates", "rest"} <= stages, stages  # every stage is seen
    assert any("grains on the plate" in line for line in lines)
    assert "status ok" in log.read_text()


def test_a_calibration_says_its_plan_first_and_then_every_few_seconds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    said: list[tuple[float, str]] = []
    calls = []
    # a heartbeat every 1 s instead of 4 s, and half the gap allowed (2.5 s)
    monkeypatch.setattr(
        demcal.calibrate.execution.evaluator,
        "HEARTBEAT_S",
        demcal.calibrate.execution.evaluator.HEARTBEAT_S / 4,
    )
    max_gap_s = MAX_GAP_S / 2

    def slow(case):  # the first run takes 3 s, past the gap: a heartbeat must speak
        calls.append(case)
        time.sleep(1.2 * max_gap_s if len(calls) == 1 else 0.0)
        return fake_run(case)

    started = time.monotonic()
    calibrate(
        CalibrationRequest(
            load_case(CASES / "glass_spheres.yaml", ["calibration.max_runs=4"]), 30.0,
            out_dir=tmp_path / "cal", pictures=False,
        ),
        on_progress=lambda line: said.append((time.monotonic() - started, line)),
        run_point=slow,
    )  # fmt: skip
    first = said[0][1]
    assert (
        first.startswith("calibrating glass_spheres to 30° (reading fit") and str(tmp_path) in first
    )
    # one budget from the start: the ladder's 4 and what the valley may take
    settings = load_case(CASES / "glass_spheres.yaml").calibration
    budget = 4 + valley_budget(settings)
    assert any(line.endswith(f"started · runs 1 of at most {budget}") for _, line in said)
    assert all("of at most" not in line or f"of at most {budget}" in line for _, line in said)
    times = [t for t, _ in said]
    assert max(b - a for a, b in itertools.pairwise(times)) <= max_gap_s
    # the heartbeat spoke of the run in flight (the stand-in tells no stage)
    assert any(f"rung 1: seed 1: starting LIGGGHTS · runs 1 of at most {budget}" in line
               for _, line in said)  # fmt: skip
    # after the first run, the time left at its pace
    assert any("at most" in line and "left (" in line and "s a run)" in line for _, line in said)


def test_the_valley_s_checks_are_named_as_such(tmp_path: Path):
    said: list[str] = []
    calibrate(
        CalibrationRequest(load_case(CASES / "smoke.yaml"), 30.0, out_dir=tmp_path / "cal",
                           runs_dir=tmp_path / "runs", pictures=False),
        on_progress=said.append,
        run_point=fake_run,
    )  # fmt: skip
    valley = said.index(next(line for line in said if line.startswith("the valley: ")))
    after = [line for line in said[valley + 1 :] if "seed" in line]
    assert after and all(line.startswith("valley check: ") for line in after), after
    assert not any(line.startswith("valley check") for line in said[:valley])


@pytest.mark.liggghts
def test_a_logged_calibration_tells_each_run_in_flight_with_a_timestamp(tmp_path: Path):
    log = tmp_path / "log.txt"
    with open(log, "w") as handle:
        subprocess.run(
            [sys.executable, "-m", "demcal", "calibrate", str(CASES / "smoke.yaml"),
             "--target", "40", "--replicates", "1", "--max-runs", "1", "--jobs", "1",
             "--set", "run.seed=777", *LONG_ENOUGH, "--out", str(tmp_path / "cal"),
             "--runs", str(tmp_path / "runs")],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=handle, timeout=300,
        )  # fmt: skip
    lines = log.read_text().splitlines()
    assert lines and all(line.startswith("[") and line[9:11] == "] " for line in lines), lines
    flying = [line for line in lines if "seed 777: " in line and " s simulated" in line]
    assert flying, lines  # a heartbeat named the run's stage and simulated time
    # one budget, said from the start (the ladder's one run and the valley's checks)
    budgets = {re.search(r"runs 1 of at most (\d+)", line)[1] for line in flying}
    assert len(budgets) == 1, flying
    done = [line for line in lines if "seed 777: " in line and "s a run)" in line]
    assert done, lines  # the finished run set the pace for the time left


def test_a_run_whose_lock_another_demcal_holds_says_whom_it_waits_for(tmp_path: Path):
    # another demcal (a process holding the run folder's flock) runs the same case
    case = CASES / "smoke.yaml"
    wait = ["--set", "run.wall_clock_limit_s=1.5"]
    folder = RunDir.of_case(load_case(case, ["run.wall_clock_limit_s=1.5"]), tmp_path / "runs")
    folder.create()
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD_LOCK, str(folder.path)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        done = subprocess.run(
            [sys.executable, "-m", "demcal", "run", str(case), "--out", str(tmp_path / "runs"),
             "--no-render", "--no-plot", *wait],
            cwd=ROOT, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
    finally:
        holder.kill()
        holder.wait()
    said = done.stderr.splitlines()
    waiting = f"waiting up to 1.5 s for demcal pid {holder.pid}, which holds {folder.path}"
    assert any(waiting in line for line in said), said
    assert done.returncode == 2
    assert said[-1].endswith(f"(held by demcal pid {holder.pid})"), said
    assert "starting LIGGGHTS" not in done.stderr


HOLD_LOCK = """
import sys, time
from pathlib import Path
from demcal.core.locks import folder_lock
with folder_lock(Path(sys.argv[1]), 0.0, "busy"):
    print("held", flush=True)
    time.sleep(60)
"""
