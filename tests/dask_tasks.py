"""Tasks a Dask worker imports by name in the executor tests (a worker process cannot
see a function defined inside a test)."""

from __future__ import annotations

import os
import time
from pathlib import Path

from demcal.case import Case
from demcal.run.executor import run_on_worker
from demcal.run.result import RunResult


def silent_first_time(case: Case, runs_dir: str) -> RunResult:
    """The first attempt never answers (a worker hung before it starts the run: it
    sleeps past any limit); a later one runs the case for real. The first attempt marks
    itself in ``runs_dir``/hung.<pid>, so the test knows which worker hung."""
    marks = list(Path(runs_dir).glob("hung.*"))
    if not marks:
        Path(runs_dir).mkdir(parents=True, exist_ok=True)
        (Path(runs_dir) / f"hung.{os.getpid()}").touch()
        time.sleep(3600)
    return run_on_worker(case, runs_dir)
