"""What every kind of calibration runs inside (one target, several targets, two numbers):
the executor (checked, and a Dask scheduler reached, before anything is written), the
calibration folder created and locked, its journal opened (or started afresh), the
progress said and an `Evaluator` built over them, and the run cache read once."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from demcal.calibrate.execution.evaluator import Evaluator, RunPoint
from demcal.calibrate.execution.progress import LadderProgress, say_resumed
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.request import CalibrationRequest, Progress
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.journal import Journal, JournalHeader
from demcal.run.executor import make_executor
from demcal.run.result import RunResult
from demcal.run.rundir import finished_runs


@dataclass(frozen=True)
class CalibrationSession:
    """A calibration's folder, journal, evaluator, progress and run cache, while its
    executor runs and its lock is held."""

    request: CalibrationRequest
    friction: FrictionCase
    folder: CalibrationDir
    evaluator: Evaluator
    progress: LadderProgress
    cache: list[RunResult]  # the run cache as it was before this calibration's runs
    started: float  # time.monotonic() when the calibration began
    say: Callable[[str], None]

    @property
    def journal(self) -> Journal:
        return self.evaluator.journal


@contextmanager
def calibration_session(
    request: CalibrationRequest,
    out: Path,
    header: JournalHeader,
    *,
    max_runs: int,
    budget: int,
    opening: Callable[[int], str],
    on_progress: Progress | None = None,
    run_point: RunPoint | None = None,
) -> Iterator[CalibrationSession]:
    """The session of a calibration whose preflight passed (`drivers.calibration.preflight`):
    ``max_runs`` the evaluator may make now, ``budget`` the runs the user is told of
    (the valley's checks too), ``opening(slots)`` the first line said."""
    started = time.monotonic()
    friction = FrictionCase(request.case)
    say = on_progress or (lambda _line: None)
    with make_executor(
        request.executor, request.runs_dir, request.jobs, request.scheduler, run_point
    ) as executor:
        folder = CalibrationDir(out)
        folder.create()
        with folder.lock():
            journal = folder.open_journal(header, request.fresh)
            say(opening(executor.slots))
            say_resumed(journal, say)
            progress = LadderProgress(say, lambda: budget, executor.slots, started)
            evaluator = Evaluator(
                friction,
                executor,
                journal,
                max_runs=max_runs,
                on_run=progress.finished_run,
                on_start=progress.started_run,
                on_wait=progress.waiting,
            )
            cache = finished_runs(request.runs_dir)
            yield CalibrationSession(
                request, friction, folder, evaluator, progress, cache, started, say
            )
