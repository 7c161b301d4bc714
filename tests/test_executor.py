"""Executors: the local pool and Dask workers (a LocalCluster of two) give the same runs."""

import csv
import dataclasses
import json
import threading
import time
from pathlib import Path

import pytest
from distributed import LocalCluster
from typer.testing import CliRunner

from demcal.calibrate.drivers.calibration import calibrate
from demcal.calibrate.record.journal import Journal
from demcal.case import load_case
from demcal.cli import app
from demcal.core.errors import DemcalError, SetupError
from demcal.run import executor as executor_module
from demcal.run.executor import DaskExecutor, LocalExecutor, make_executor
from demcal.run.runner import run_case

from .conftest import CASES
from .fake_calibration import fake_result


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes, one thread each, on this machine."""
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as local:
        yield local


def test_local_executor_runs_in_parallel_and_keeps_order():
    """Two jobs are two runs in flight at once: each run waits at a barrier that only
    the other can release, and their spans overlap."""
    both_running = threading.Barrier(2, timeout=10)
    spans = {}

    def meet(case):
        started = time.monotonic()
        both_running.wait()  # BrokenBarrierError unless the other run is in flight too
        time.sleep(0.2)
        spans[case.run.seed] = (started, time.monotonic())
        return fake_result(case)

    base = load_case(CASES / "smoke.yaml")
    with LocalExecutor(meet, jobs=2) as pool:
        assert pool.slots == 2
        futures = [pool.submit(base.with_values({"run.seed": s})) for s in (3, 4)]
        assert [f.result().seed for f in futures] == [3, 4]
    (a_start, a_end), (b_start, b_end) = spans[3], spans[4]
    assert max(a_start, b_start) < min(a_end, b_end)


def test_executor_choices_are_checked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    with pytest.raises(DemcalError, match="needs --scheduler"):
        make_executor("dask", tmp_path)
    with pytest.raises(DemcalError, match="choose local or dask"):
        make_executor("slurm", tmp_path)  # type: ignore[arg-type]
    with pytest.raises(DemcalError, match="--scheduler is for --executor dask"):
        make_executor("local", tmp_path, scheduler="tcp://127.0.0.1:1")
    monkeypatch.setattr(executor_module, "DASK_CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(SetupError, match="no Dask scheduler answered"):
        DaskExecutor("tcp://127.0.0.1:9", tmp_path)


def test_cli_names_a_bad_executor(tmp_path: Path):
    result = CliRunner().invoke(
        app,
        [
            "study", "sweep", str(CASES / "smoke.yaml"), "--vary", "run.seed=1",
            "--executor", "cloud", "--out", str(tmp_path / "s"),
        ],
    )  # fmt: skip
    assert result.exit_code == 2
    assert "--executor 'cloud': choose local or dask" in result.stderr


def test_dask_runs_equal_local_runs_for_the_same_seeds(smoke_run, cluster, tmp_path: Path):
    """A sweep through Dask workers into a fresh run folder simulates again (nothing is
    cached there) and gives the local executor's angle for the same seed: seed 2, not
    the case's own, so a worker that dropped the seed would run another heap."""
    local_runs = Path(smoke_run.run_dir).parent
    seed2 = run_case(load_case(CASES / "smoke.yaml", ["run.seed=2"]), local_runs)
    assert seed2.beta != smoke_run.beta  # the two seeds make different heaps
    dask_runs = tmp_path / "shared_runs"
    result = CliRunner().invoke(
        app,
        [
            "study", "sweep", str(CASES / "smoke.yaml"),
            "--vary", "run.seed=2", "--seeds", "1",
            "--executor", "dask", "--scheduler", cluster.scheduler_address,
            "--runs", str(dask_runs), "--out", str(tmp_path / "s"), "--json",
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    (row,) = json.loads(result.stdout)
    assert json.loads(row["statuses"]) == {"ok": 1}
    assert row["beta_mean"] == pytest.approx(seed2.beta, abs=1e-9)
    (remote,) = [json.loads(p.read_text()) for p in dask_runs.glob("*/result.json")]
    assert remote["seed"] == 2
    assert remote["beta"] == pytest.approx(seed2.beta, abs=1e-9)
    assert remote["n_on_plate"] == seed2.n_on_plate
    assert Path(remote["run_dir"]).name == seed2.path.name  # the same deck


def test_a_calibration_through_dask_replays_the_local_one(smoke_calibration, cluster, tmp_path):
    """The same calibration on Dask workers over the same run folder: every run is found
    in the cache by the worker, and the answer is the local executor's (the fixture
    keeps every run on one rank, as Dask does)."""
    local = smoke_calibration["summary"]
    local_request = smoke_calibration["request"]
    # the ladder is under test here, not the valley (traced only: no runs of its own)
    case = local_request.case.with_values({"calibration.valley_checks": 0})
    request = dataclasses.replace(
        local_request, case=case, out_dir=tmp_path / "cal", executor="dask",
        scheduler=cluster.scheduler_address,
    )  # fmt: skip
    summary = calibrate(request)
    for key in ("status", "beta", "beta_stderr", "mu_s_pp", "mu_r_pp", "n_seeds", "rungs"):
        assert getattr(summary, key) == getattr(local, key), key
    runs = Journal(tmp_path / "cal" / "journal.jsonl").runs()
    ladder = {f"{float(r['mu_s_pp']):.6g}/{float(r['mu_r_pp']):.6g}" for r in csv.DictReader(
        (tmp_path / "cal" / "ladder.csv").open())}  # fmt: skip
    assert {r.point for r in runs} <= ladder  # no valley runs
    assert runs and all(r.cached for r in runs)
    assert {r.mpi_ranks for r in runs} == {1}
    assert summary.runs == 0


def test_jobs_default_to_the_cores_over_the_ranks(monkeypatch):
    from demcal.run import profile

    monkeypatch.setattr(profile, "available_cores", lambda: 8)
    assert profile.default_jobs(None, 1) == 8
    assert profile.default_jobs(None, 3) == 2  # two 3-rank runs fit in 8 cores
    assert profile.default_jobs(None, 16) == 1  # one run, whatever its ranks
    assert profile.default_jobs(1, 1) == 1  # --jobs 1 still works
    assert profile.default_jobs(None, 1, "dask") == 1  # a cluster: every worker's thread


def _parent(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[1])


def test_a_worker_killed_in_the_middle_of_a_run_is_retried_and_nothing_is_lost(
    smoke_run, tmp_path: Path
):
    """A Dask worker process killed while its LIGGGHTS runs: the scheduler gives the task
    to another worker, which takes the run folder over (the dead holder's lock went
    with it, its claim is broken: demcal.core.claims) and finishes the run, whose β
    is the local executor's for the seed."""
    import os
    import signal
    import time

    from demcal.run.result import RunResult

    from .test_faults import liggghts_under, wait_for

    local = run_case(
        load_case(CASES / "smoke.yaml", ["run.seed=3"]), Path(smoke_run.run_dir).parent
    )
    runs = tmp_path / "runs"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, make_executor(
        "dask", runs, 2, cluster.scheduler_address
    ) as executor:  # fmt: skip
        future = executor.submit(load_case(CASES / "smoke.yaml", ["run.seed=3"]))
        assert wait_for(lambda: len(liggghts_under(runs)) >= 1, timeout=60)
        running = liggghts_under(runs)[0]
        workers = set(executor.client.run(os.getpid).values())
        owner = running
        while owner not in workers and owner > 1:  # the worker that started it
            owner = _parent(owner)
        assert owner in workers
        os.kill(owner, signal.SIGKILL)
        result: RunResult = future.result(timeout=240)
        time.sleep(0.5)
    assert result.ok and result.beta == pytest.approx(local.beta, abs=1e-9)
    assert Path(result.run_dir).name == local.path.name  # the same deck and seed
    assert not (Path(result.run_dir) / ".claim").exists()


def test_the_scheduler_gone_is_one_line_and_the_same_command_resumes(tmp_path: Path):
    """A calibration on Dask workers whose scheduler goes away: demcal ends in one line
    naming the scheduler (exit 2), the journal keeps what finished, and the same command
    on the local executor resumes from it without running those runs again."""
    import subprocess
    import sys

    from demcal.calibrate.record.journal import Journal

    from .test_faults import wait_for

    out, runs = tmp_path / "cal", tmp_path / "runs"
    command = [
        sys.executable, "-m", "demcal", "calibrate", str(CASES / "smoke.yaml"), "--target",
        "40", "--replicates", "2", "--out", str(out), "--runs", str(runs),
    ]  # fmt: skip
    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                           dashboard_address=None)  # fmt: skip
    try:
        dask = ["--executor", "dask", "--scheduler", cluster.scheduler_address]
        process = subprocess.Popen(
            [*command, *dask], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        journal = Journal(out / "journal.jsonl")
        assert wait_for(lambda: journal.path.exists() and len(journal.runs()) >= 1, timeout=120)
    finally:
        cluster.close()
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 2, stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("demcal: error: the Dask scheduler") and "is gone" in last
    assert "Traceback" not in stderr  # the client's reconnect attempts are not shown
    finished = journal.runs()
    resumed = subprocess.run([*command, "--max-runs", str(len(finished)), "--json"],
                             capture_output=True, text=True, timeout=120)  # fmt: skip
    summary = json.loads(resumed.stdout)
    assert summary["runs_this_session"] == 0 and summary["runs"] == len(finished)


def test_a_worker_that_never_answers_is_given_up_and_the_run_sent_to_another(
    smoke_run, tmp_path: Path
):
    """A worker that takes a run and never answers (hung before it starts it): past the
    run's wall-clock limit and the grace, its task is cancelled and the run sent to the
    other worker, whose β is the local executor's for the seed."""
    import os
    import time

    from demcal.run.executor import DaskExecutor

    from .dask_tasks import silent_first_time

    case = load_case(CASES / "smoke.yaml", ["run.seed=4", "run.wall_clock_limit_s=20"])
    local = run_case(case, Path(smoke_run.run_dir).parent)
    runs = tmp_path / "runs"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:  # fmt: skip
        executor = DaskExecutor(
            cluster.scheduler_address, runs, 2, answer_grace_s=1.0, task=silent_first_time
        )
        try:
            started = time.monotonic()
            result = executor.submit(case).result(timeout=240)
            waited = time.monotonic() - started
        finally:
            executor.close()
    (hung,) = runs.glob("hung.*")
    assert waited > 21.0  # given up only after the run's limit and the grace
    assert result.ok and result.beta == pytest.approx(local.beta, abs=1e-9)
    assert result.run_dir != "" and not result.cached
    assert hung.name != f"hung.{os.getpid()}"  # the hang was a worker's, not this process's
