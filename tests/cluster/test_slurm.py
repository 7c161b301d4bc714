"""A tiny calibration through a real single-node SLURM (`make test-cluster`): dask-jobqueue's
SLURMCluster submits the Dask workers as batch jobs, the runs happen inside them, and
the answer is the local executor's for the same seeds (docs/cluster.md)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.journal import Journal
from demcal.calibrate.record.summary import CalibrationSummary
from tests.conftest import CASES

pytestmark = [pytest.mark.cluster, pytest.mark.liggghts]

# A small ladder on the smoke case: rungs at two seeds, 16 runs at most (converged or
# not, both executors must end the same way).
SETTINGS = [
    "calibration.replicates=2",
    "calibration.confirm_seeds=2",
    "calibration.max_runs=16",
    "calibration.spread_lone_runs=false",
    "calibration.surrogate=false",
    "calibration.valley_checks=0",
]
TARGET_DEG = 33.0


def slurm_up() -> None:
    """The cluster `tests/cluster/slurm.sh` started: its node takes jobs (a failure here
    is this test's, not a skip: `make test-cluster` starts it)."""
    assert os.environ.get("SLURM_CONF"), "SLURM_CONF is not set: run `make test-cluster`"
    assert shutil.which("sbatch"), "no sbatch on PATH: `make setup` installs slurm-wlm"
    state = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True)
    assert state.returncode == 0 and state.stdout.split()[0] in ("idle", "mix", "alloc")


def batch_jobs(wait_s: float = 60.0) -> list[str]:
    """The SLURM jobs in the queue once two are there (scale() submits in the background),
    or what is there after ``wait_s``."""
    deadline = time.monotonic() + wait_s
    while True:
        queue = subprocess.run(["squeue", "-h", "-o", "%i"], capture_output=True, text=True)
        jobs = queue.stdout.split()
        if len(jobs) >= 2 or time.monotonic() > deadline:
            return jobs
        time.sleep(0.5)


def calibration(tmp: Path, name: str, *executor: str) -> CalibrationSummary:
    """`demcal calibrate` of the smoke case, as docs/cluster.md shows it, into its own
    folder and run cache (so that every run is made by this executor)."""
    sets = [arg for setting in SETTINGS for arg in ("--set", setting)]
    command = [
        sys.executable, "-m", "demcal", "calibrate", str(CASES / "smoke.yaml"),
        "--target", f"{TARGET_DEG:g}", *sets, "--jobs", "2",
        "--runs", str(tmp / name / "runs"), "--out", str(tmp / name / "cal"), *executor,
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True)
    # 0: converged; 1: ended without an answer (its budget), said in its summary too
    assert done.returncode in (0, 1), done.stderr[-2000:]
    return CalibrationDir(tmp / name / "cal").read_summary()


def test_a_calibration_through_slurm_gives_the_local_answer(tmp_path: Path):
    from dask_jobqueue import SLURMCluster

    slurm_up()
    # the workers: two SLURM batch jobs of one single-threaded worker each
    with SLURMCluster(
        cores=1,
        processes=1,
        memory="2GB",
        walltime="00:30:00",
        python=sys.executable,
        log_directory=str(tmp_path / "worker-logs"),
    ) as cluster:
        cluster.scale(jobs=2)
        assert len(batch_jobs()) == 2  # submitted as batch jobs
        on_slurm = calibration(
            tmp_path, "slurm", "--executor", "dask", "--scheduler", cluster.scheduler_address
        )
        logs = list((tmp_path / "worker-logs").glob("*.err"))
    local = calibration(tmp_path, "local")
    for key in ("status", "beta", "beta_stderr", "mu_s_pp", "mu_r_pp", "n_seeds", "rungs"):
        assert getattr(on_slurm, key) == getattr(local, key), key
    # every run of the SLURM calibration ran there (a cache of its own, not the local one),
    # in the two SLURM jobs' workers (one log each)
    runs = Journal(tmp_path / "slurm" / "cal" / "journal.jsonl").runs()
    assert runs and not any(r.cached for r in runs)
    assert on_slurm.runs == local.runs == len(runs)
    assert len(logs) == 2
