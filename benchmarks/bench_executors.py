"""Benchmark the executors: replicates of cases/smoke.yaml, local pool against Dask.

Run by hand or with `make bench-executors`. For each number of workers (default 1
and 2) the same seeds run through the local executor and through a Dask LocalCluster
of that many single-threaded worker processes, each into a fresh temporary run folder
(nothing cached), one configuration after the other in this one session. It prints:

- throughput (runs per minute) of each executor and worker count;
- the per-run overhead that Dask adds: the client's submit-to-result time of each run
  minus the run's own wall time on the worker (goal: under 1 s per run).

Options: --runs N (replicates per configuration), --workers 1,2
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from distributed import LocalCluster

from demcal.case import load_case
from demcal.run.executor import DaskExecutor, Executor, LocalExecutor
from demcal.run.runner import run_case

ROOT = Path(__file__).resolve().parent.parent
SMOKE = ROOT / "cases" / "smoke.yaml"


def timed_batch(executor: Executor, seeds: list[int]) -> tuple[float, list[float]]:
    """Wall time of the whole batch, and each run's submit-to-result minus its own wall."""
    started = time.monotonic()
    submitted = {}
    futures = []
    for seed in seeds:
        case = load_case(SMOKE, [f"run.seed={seed}"])
        future = executor.submit(case)
        submitted[id(future)] = time.monotonic()
        futures.append(future)
    overheads = []
    for future in futures:
        result = future.result()
        if result.status != "ok" or result.cached:
            raise SystemExit(f"benchmark run not fresh and ok: {result.status}")
        # exact for a batch of one: the result has just reached the client
        overheads.append(time.monotonic() - submitted[id(future)] - result.wall_time_s)
    return time.monotonic() - started, overheads


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--workers", default="1,2")
    args = parser.parse_args()
    rows = []
    for workers in (int(w) for w in args.workers.split(",")):
        seeds = list(range(101, 101 + args.runs))
        with tempfile.TemporaryDirectory(prefix="demcal-bench-local-") as out:
            local = LocalExecutor(lambda case, out=out: run_case(case, out), workers)
            with local:
                local_wall, _ = timed_batch(local, seeds)
        print(f"local, {workers} worker(s): {args.runs} runs in {local_wall:.1f} s", flush=True)
        with (
            tempfile.TemporaryDirectory(prefix="demcal-bench-dask-") as out,
            LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            DaskExecutor(cluster.scheduler_address, out) as dask,
        ):
            if workers == 1:
                # one at a time, so each run's round trip is its own
                dask_wall, overheads = 0.0, []
                for seed in seeds:
                    wall, overhead = timed_batch(dask, [seed])
                    dask_wall += wall
                    overheads += overhead
            else:
                dask_wall, _ = timed_batch(dask, seeds)
                overheads = []
        print(f"dask,  {workers} worker(s): {args.runs} runs in {dask_wall:.1f} s", flush=True)
        rows.append((workers, local_wall, dask_wall, overheads))
    print()
    print(f"{args.runs} replicates of cases/smoke.yaml per configuration, fresh run folders")
    print("workers   local runs/min   dask runs/min   dask/local wall")
    for workers, local_wall, dask_wall, _ in rows:
        print(
            f"{workers:7d}   {60 * args.runs / local_wall:14.2f}   "
            f"{60 * args.runs / dask_wall:13.2f}   {dask_wall / local_wall:15.3f}"
        )
    overheads = [o for row in rows for o in row[3]]
    if overheads:
        mean = statistics.mean(overheads)
        met = "met" if mean < 1.0 else "MISSED"
        print(
            f"Dask per-run overhead (round trip − run wall, 1 worker, {len(overheads)} runs): "
            f"mean {mean:.3f} s, max {max(overheads):.3f} s (goal < 1 s: {met})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
