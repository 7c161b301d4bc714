"""Faults demcal must survive: killed LIGGGHTS, interrupted demcal, tampering, full disk."""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from demcal.calibrate.record.journal import Journal, JournalHeader, StartEntry
from demcal.case import load_case
from demcal.core.atomic import write_json_atomic
from demcal.core.errors import DemcalError, SetupError, UsageError
from demcal.run.rundir import FINAL_DUMP, LOG_NAME, RESULT_NAME, RunDir
from demcal.run.runner import run_case

from .conftest import CASES, ROOT

DEMCAL = [sys.executable, "-m", "demcal"]


def liggghts_under(folder: Path) -> list[int]:
    """PIDs of live (non-zombie) processes whose working directory lies under ``folder``."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cwd = os.readlink(proc / "cwd")
            state = (proc / "stat").read_text().split(")")[-1].split()[0]
        except OSError:
            continue
        if state != "Z" and cwd.startswith(str(folder.resolve())):
            found.append(int(proc.name))
    return found


def wait_for(predicate, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.liggghts
def test_liggghts_killed_mid_run_fails_and_reruns_cleanly(tmp_path: Path):
    case = load_case(CASES / "smoke.yaml")
    killed = threading.Event()

    def kill_when_settling(progress) -> None:
        if progress.stage == "settle" and not killed.is_set():
            for pid in liggghts_under(tmp_path):
                os.kill(pid, signal.SIGKILL)
            killed.set()

    result = run_case(case, tmp_path, on_progress=kill_when_settling)
    assert killed.is_set()
    assert result.status == "failed"
    assert "killed by SIGKILL" in result.message
    assert result.beta is None
    run_dir = Path(result.run_dir)
    assert RunDir(run_dir).cached(result.run_key) == (None, None)
    stale = run_dir / "restart_forced_liggghts_12345.data"  # what a killed LIGGGHTS leaves
    stale.write_text("restart")
    again = run_case(case, tmp_path)
    assert not stale.exists()  # the rerun clears the killed run's leftovers
    assert again.status == "ok" and again.cached is False


@pytest.mark.liggghts
def test_sigterm_during_a_run_leaves_no_liggghts_and_no_result(tmp_path: Path):
    out = tmp_path / "runs"
    process = subprocess.Popen(
        [*DEMCAL, "run", str(CASES / "smoke.yaml"), "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert wait_for(lambda: bool(liggghts_under(out)))
    time.sleep(0.5)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130
    *progress, last = stderr.strip().splitlines()
    assert "interrupted" in last  # one line says so, after the run's progress lines
    assert all(line.startswith("[") for line in progress), progress
    time.sleep(0.2)
    assert liggghts_under(out) == []
    assert list(out.glob(f"*/{RESULT_NAME}")) == []


@pytest.mark.liggghts
def test_sigint_during_a_calibration_keeps_the_journal_and_resumes(tmp_path: Path):
    out, runs = tmp_path / "cal", tmp_path / "runs"
    command = [
        *DEMCAL, "calibrate", str(CASES / "smoke.yaml"), "--target", "40", "--replicates", "2",
        "--jobs", "2", "--out", str(out), "--runs", str(runs),
    ]  # fmt: skip
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    journal = Journal(out / "journal.jsonl")
    assert wait_for(lambda: journal.path.exists() and len(journal.read()[1]) >= 2, timeout=120)
    assert wait_for(lambda: len(liggghts_under(runs)) >= 1, timeout=60)
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=30)
    assert process.returncode == 130
    time.sleep(0.2)
    assert liggghts_under(runs) == []
    records = journal.runs()
    assert journal.skipped == 0
    for record in records:
        stored = json.loads((Path(record.run_dir) / RESULT_NAME).read_text())
        assert stored["status"] == record.status == "ok"
    # resume with a budget of exactly what finished: nothing may run again
    resumed = subprocess.run(
        [*command, "--max-runs", str(len(records)), "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    summary = json.loads(resumed.stdout)  # the --json summary
    assert summary["status"] == "budget_exhausted"
    assert summary["runs_this_session"] == 0
    assert summary["runs"] == len(records)


@pytest.mark.parametrize(
    ("tamper", "reason"),
    [
        (lambda d: (d / RESULT_NAME).write_text((d / RESULT_NAME).read_text()[:200]), "truncated"),
        (
            lambda d: (d / RESULT_NAME).write_text(
                (d / RESULT_NAME).read_text().replace('"beta": ', '"beta": 1', 1)
            ),
            "was edited",
        ),
        (
            lambda d: (d / "in.flowbox").write_text((d / "in.flowbox").read_text() + "\n"),
            "deck or meshes",
        ),
        (
            lambda d: (d / FINAL_DUMP).write_text((d / FINAL_DUMP).read_text()[:500]),
            "final.dump is missing or was changed",
        ),
        (lambda d: (d / FINAL_DUMP).unlink(), "missing"),
        # a FIFO or /dev/zero in the dump's place: hashed through the input door, so the
        # check cannot hang or fill the memory
        (lambda d: ((d / FINAL_DUMP).unlink(), os.mkfifo(d / FINAL_DUMP)), "missing"),
        (lambda d: ((d / FINAL_DUMP).unlink(), (d / FINAL_DUMP).symlink_to("/dev/zero")),
         "missing"),
        (lambda d: ((d / "in.flowbox").unlink(), os.mkfifo(d / "in.flowbox")), "deck or meshes"),
    ],
    ids=["result-truncated", "result-edited", "deck-edited", "dump-truncated", "dump-deleted",
         "dump-fifo", "dump-dev-zero", "deck-fifo"],
)  # fmt: skip
def test_tampered_run_directory_is_detected(smoke_run, tmp_path: Path, tamper, reason):
    copy = tmp_path / Path(smoke_run.run_dir).name
    shutil.copytree(smoke_run.run_dir, copy)
    assert RunDir(copy).cached(smoke_run.run_key)[0] is not None
    tamper(copy)
    result, why = RunDir(copy).cached(smoke_run.run_key)
    assert result is None
    assert reason in why


def test_tampered_result_is_rerun_in_a_path_with_spaces(smoke_run, tmp_path: Path):
    out = tmp_path / "my runs with spaces"
    out.mkdir()
    copy = out / Path(smoke_run.run_dir).name
    shutil.copytree(smoke_run.run_dir, copy)
    stored = json.loads((copy / RESULT_NAME).read_text())
    stored["beta"] = 55.0  # a hand edit
    (copy / RESULT_NAME).write_text(json.dumps(stored))
    result = run_case(load_case(CASES / "smoke.yaml"), out)
    assert result.cached is False
    assert "was edited" in result.rerun_because
    assert result.status == "ok"
    assert result.beta == pytest.approx(smoke_run.beta)  # LIGGGHTS serial is repeatable


def test_full_disk_keeps_the_previous_result(tmp_path: Path, fake_liggghts, monkeypatch):
    """A rerun (here of a failed run) prepares the directory again for real, runs, and
    cannot write its result: the previous result.json stays whole until a new one is
    complete, and no temporary is left beside it."""
    fake_liggghts("import sys\nprint('ERROR: fake crash')\nsys.exit(1)\n")
    case = load_case(CASES / "smoke.yaml")
    first = run_case(case, tmp_path)
    path = Path(first.run_dir) / RESULT_NAME
    before = path.read_text()
    (path.parent / LOG_NAME).write_text("the first attempt's log")

    def no_room(*_args, **_kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def full(target, data):  # the real atomic writer, whose rename finds the disk full
        with monkeypatch.context() as patch:
            patch.setattr(os, "replace", no_room)
            write_json_atomic(target, data)

    monkeypatch.setattr("demcal.run.rundir.write_json_atomic", full)
    with pytest.raises(SetupError, match="No space left on device"):
        run_case(case, tmp_path)
    assert path.read_text() == before
    assert not (path.parent / LOG_NAME).exists()  # the rerun cleared the first attempt
    assert not [p.name for p in path.parent.iterdir() if p.name.startswith(".result")]


def test_atomic_write_failure_leaves_the_old_file(tmp_path: Path, monkeypatch):
    path = tmp_path / "result.json"
    write_json_atomic(path, {"beta": 30.0})

    def no_room(*_args, **_kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", no_room)
    with pytest.raises(SetupError, match=r"result.json: cannot write it \(No space left"):
        write_json_atomic(path, {"beta": 99.0})
    assert json.loads(path.read_text()) == {"beta": 30.0}
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary left


def test_journal_write_failure_is_clear(tmp_path: Path, monkeypatch):
    journal = Journal(tmp_path / "journal.jsonl")
    header = JournalHeader(case_sha256="0" * 64, target=30.0)
    journal.append(header)

    def no_room(*_args, **_kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "write", no_room)
    with pytest.raises(DemcalError, match="cannot append to the journal"):
        journal.append(StartEntry(mu_s=0.4, mu_r=0.0, source="case"))
    monkeypatch.undo()
    assert journal.read() == (header, [])


def test_unwritable_output_directory(tmp_path: Path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    # refused before the case is planned: nothing is made under the file
    with pytest.raises(UsageError, match="a_file is not a writable folder"):
        run_case(load_case(CASES / "smoke.yaml"), blocker / "runs")
