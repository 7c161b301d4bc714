"""Measure a friction point over several seeds: journal, retries, budget, parallel jobs.

`Evaluator` runs the case at a ladder `Point`
(`demcal.calibrate.inputs.friction_case.FrictionCase`) for each seed through an
`Executor` (local threads, or Dask workers, running `demcal.run.runner.run_case`, which
reuses finished runs), records every finished run in the journal, retries a failed or
unstable run once with a new seed, and never uses one as a measurement.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass

from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.ladder.rungs import BudgetExhausted, Point, Stats
from demcal.calibrate.record.journal import ActionEntry, Journal, RunRecord
from demcal.case import Case
from demcal.case.model import MAX_MPI_RANKS
from demcal.case.sections import MAX_SEED
from demcal.core.errors import UsageError
from demcal.run.executor import Executor
from demcal.run.launch import RunProgress
from demcal.run.result import RunResult

# A retry of seed s uses s + RETRY_SEED_OFFSET, far from the replicate seeds.
RETRY_SEED_OFFSET = 1000
RunPoint = Callable[[Case], RunResult]
OnRun = Callable[[Point, RunRecord, int], None]
OnStart = Callable[[Point, int, int], None]
# the runs in flight, each seed with how far it has come (None: no word from it yet)
OnWait = Callable[[list[tuple[int, RunProgress | None]]], None]
# While runs are in flight, the evaluator says so at least this often (wall seconds).
HEARTBEAT_S = 4.0


def highest_seed(case: Case) -> int:
    """The largest seed a calibration of ``case`` can run: its most seeds at one point
    from ``run.seed`` on, and a retry's offset on the last of them."""
    c = case.calibration
    return case.run.seed + max(c.replicates, c.confirm_seeds, c.scout_seeds) - 1 + RETRY_SEED_OFFSET


def check_seeds(case: Case, what: str = "run.seed") -> None:
    """UsageError, before anything runs, when a calibration's seeds would pass MAX_SEED."""
    top = highest_seed(case)
    if top > MAX_SEED:
        room = MAX_SEED - (top - case.run.seed)
        raise UsageError(
            f"{what} {case.run.seed}: a calibration runs seeds up to {top} (its confirmation "
            f"seeds and a retry's +{RETRY_SEED_OFFSET}), above the largest seed {MAX_SEED}; "
            f"give run.seed at most {room}"
        )


def check_ranks(jobs: int, mpi_ranks: int) -> None:
    """UsageError, before anything runs, when a lone run spread over every slot
    (``jobs`` × ``mpi_ranks`` ranks) would pass the ranks a case may hold."""
    if jobs * mpi_ranks > MAX_MPI_RANKS:
        raise UsageError(
            f"--jobs {jobs} × mpi_ranks {mpi_ranks} = {jobs * mpi_ranks} MPI ranks for a lone "
            f"run, above the {MAX_MPI_RANKS} a run may use; lower --jobs or mpi_ranks"
        )


# The run's other numbers a journal keeps beside β (RunRecord's optional fields).
JOURNALED_OBSERVABLES = ("bed_bulk_density_kg_m3", "bed_porosity", "retained_fraction")


@dataclass(frozen=True)
class Attempt:
    """A replicate's outcome: its last run, the wall time its runs cost now, and how
    many of its runs failed (a retried failure included)."""

    record: RunRecord
    wall_s: float
    failed_runs: int


class Evaluator:
    """``evaluate(point, n_seeds) -> Stats`` over the journal and an executor's slots."""

    def __init__(
        self,
        friction: FrictionCase,
        executor: Executor,
        journal: Journal,
        max_runs: int,
        on_run: OnRun | None = None,
        on_start: OnStart | None = None,
        on_wait: OnWait | None = None,
    ) -> None:
        self.friction = friction
        self.executor = executor
        self.journal = journal
        self.max_runs = max_runs
        self.on_run = on_run
        self.on_start = on_start
        self.on_wait = on_wait
        self.in_flight: dict[int, RunProgress | None] = {}  # seed: its latest progress
        self.known: dict[tuple[str, int], RunRecord] = {
            (r.point, int(r.seed)): r for r in journal.runs()
        }
        self.executed = sum(1 for r in self.known.values() if not r.cached)
        self.executed_now = 0

    @property
    def first_seed(self) -> int:
        return self.friction.base.run.seed

    def __call__(self, point: Point, n_seeds: int) -> Stats:
        seeds = [self.first_seed + i for i in range(n_seeds)]
        outcomes: dict[int, Attempt] = {}
        pending = list(seeds)
        retried: set[int] = set()
        running: dict[Future[RunResult], int] = {}
        ranks = self._ranks(point, seeds)
        try:
            while pending or running:
                while pending and len(running) < self.executor.slots:
                    seed = pending.pop(0)
                    record = self.known.get((point.key(), seed))
                    if record is not None:
                        self._settle(point, seed, record, outcomes, pending, retried)
                        continue
                    if self.executed >= self.max_runs:
                        pending.clear()
                        if not running:
                            raise BudgetExhausted
                        break
                    self.executed += 1
                    self.executed_now += 1
                    case = self.friction.case_at(point, seed, ranks)
                    self.in_flight[seed] = None
                    running[self.executor.submit(case, self._watcher(seed))] = seed
                    if self.on_start is not None:
                        self.on_start(point, seed, self.executed)
                if not running:
                    continue
                done, _ = wait(running, timeout=HEARTBEAT_S, return_when=FIRST_COMPLETED)
                if not done and self.on_wait is not None:
                    self.on_wait([(s, self.in_flight.get(s)) for s in sorted(running.values())])
                for future in done:
                    seed = running.pop(future)
                    self.in_flight.pop(seed, None)
                    record = self._record(point, seed, future.result())
                    self._settle(point, seed, record, outcomes, pending, retried, fresh=True)
        finally:
            for future in running:  # an error or interrupt: drop what has not started
                future.cancel()
        betas, used, fits, failed, wall = [], [], [], 0, 0.0
        for seed in seeds:
            attempt = outcomes.get(seed)
            if attempt is None:
                raise BudgetExhausted
            wall += attempt.wall_s
            failed += attempt.failed_runs
            record = attempt.record
            if record.ok and record.beta is not None:
                betas.append(float(record.beta))
                used.append(int(record.seed))
                fits.append(record.beta_fit_stderr)
        return Stats(
            point=point,
            betas=tuple(betas),
            seeds=tuple(used),
            failed=failed,
            wall_s=wall,
            fit_stderrs=tuple(fits),
        )

    def _watcher(self, seed: int) -> Callable[[RunProgress], None]:
        """What a run in flight tells (its stage, simulated time, grains on the plate)."""

        def watch(state: RunProgress) -> None:
            if seed in self.in_flight:
                self.in_flight[seed] = state

        return watch

    def _ranks(self, point: Point, seeds: list[int]) -> int:
        """MPI ranks per run: a measurement that needs one new run (a scout, a top-up)
        runs it on every slot's cores, which would idle otherwise; a retry after a
        failure then runs alone as well."""
        ranks = self.friction.base.mpi_ranks
        new = [s for s in seeds if self._needs_run(point, s)]
        if len(new) == 1 and self.friction.can_spread():
            return self.executor.lone_run_ranks(ranks)
        return ranks

    def _needs_run(self, point: Point, seed: int) -> bool:
        """Whether a replicate has no finished run yet (a failure's retry counts)."""
        record = self.known.get((point.key(), seed))
        if record is None:
            return True
        retry = (point.key(), seed + RETRY_SEED_OFFSET)
        return not record.ok and retry not in self.known

    def _record(self, point: Point, seed: int, result: RunResult) -> RunRecord:
        beta, bed = result.beta, result.bed
        record = RunRecord(
            point=point.key(),
            mu_s=point.mu_s,
            mu_r=point.mu_r,
            seed=seed,
            status=result.status,
            beta=beta if beta is not None and math.isfinite(beta) else None,
            beta_fit_stderr=result.beta_fit_stderr,
            message=result.message,
            wall_time_s=result.wall_time_s,
            run_dir=result.run_dir,
            mpi_ranks=result.mpi_ranks,
            cached=result.cached,
            **(
                {name: getattr(bed, name) for name in JOURNALED_OBSERVABLES}
                if bed is not None and result.ok
                else {}
            ),
        )
        self.journal.append(record)
        self.known[(point.key(), seed)] = record
        if record.cached:
            self.executed -= 1
            self.executed_now -= 1
        if self.on_run is not None:
            self.on_run(point, record, self.executed)
        return record

    def _settle(
        self,
        point: Point,
        seed: int,
        record: RunRecord,
        outcomes: dict[int, Attempt],
        pending: list[int],
        retried: set[int],
        fresh: bool = False,
    ) -> None:
        """File a finished run under its replicate; queue one retry for a failure. Each
        replicate counts its failed attempts (``failed_runs``), a retried one included.
        A retry decided on a run that just finished (``fresh``, not a replay) is
        journaled as an action, with the failure that called for it."""
        base = seed - RETRY_SEED_OFFSET if seed in retried else seed
        first = outcomes.get(base)
        failed = int(not record.ok)
        if record.ok or seed in retried:
            if first is None or not first.record.ok:
                outcomes[base] = Attempt(
                    record=record,
                    wall_s=(first.wall_s if first else 0.0) + record.simulated_wall_s,
                    failed_runs=(first.failed_runs if first else 0) + failed,
                )
            return
        outcomes[base] = Attempt(record=record, wall_s=record.simulated_wall_s, failed_runs=failed)
        retry = seed + RETRY_SEED_OFFSET
        retried.add(retry)
        pending.append(retry)
        if fresh:
            self.journal.append(
                ActionEntry(
                    point=point.key(),
                    seed=seed,
                    action=f"retry with seed {retry}",
                    because=record.status,
                    message=record.message,
                )
            )
