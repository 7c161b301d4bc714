"""What a calibration says while it runs: each run as it starts and as it ends (β or
its status, its wall time or "cached"), and, every few seconds, what is in flight."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol

from demcal.calibrate.journal import RunRecord
from demcal.calibrate.rungs import Point


class _Rungs(Protocol):
    @property
    def rungs(self) -> list[object]: ...


class LadderProgress:
    """The evaluator's callbacks, as lines for ``say``, each naming the ladder's rung."""

    def __init__(self, say: Callable[[str], None], max_runs: int, started: float) -> None:
        self.say, self.max_runs, self.started = say, max_runs, started
        self.ladder: _Rungs | None = None

    def follow(self, ladder: _Rungs) -> None:
        """The ladder whose rungs the lines count (runs start inside its run())."""
        self.ladder = ladder

    def rung(self) -> int:
        return (len(self.ladder.rungs) if self.ladder is not None else 0) + 1

    def started_run(self, point: Point, seed: int, executed: int) -> None:
        self.say(
            f"rung {self.rung()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed {seed}: "
            f"started · runs {executed}/{self.max_runs}"
        )

    def finished_run(self, point: Point, record: RunRecord, executed: int) -> None:
        shown = f"{record.beta:.2f}°" if record.beta is not None else record.status
        wall = "cached" if record.cached else f"{record.simulated_wall_s:.0f} s"
        self.say(
            f"rung {self.rung()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed "
            f"{record.seed}: {shown} ({wall}) · runs {executed}/{self.max_runs}"
        )

    def waiting(self, in_flight: int) -> None:
        self.say(
            f"rung {self.rung()}: {in_flight} run(s) in flight · "
            f"{time.monotonic() - self.started:.0f} s elapsed"
        )
