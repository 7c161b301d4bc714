"""What a calibration says while it runs: each run as it starts and as it ends (β or
its status, its wall time or "cached"), and, every few seconds, each run in flight with
its stage, simulated time and grains on the plate (what `demcal run` shows), the runs
done of the most it may take, and the time that is left at most at the pace so far.
The ladder's runs are named by their rung; the valley's checks as such."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, Protocol

from demcal.calibrate.ladder.rungs import Point
from demcal.calibrate.record.journal import Journal, RunRecord
from demcal.run.launch import RunProgress


class _Rungs(Protocol):
    rungs: list[Any]


def failure(record: RunRecord) -> str:
    """A run without an angle: its status and the journal's reason, on one short line."""
    reason = (record.message or "").strip().splitlines()
    why = reason[0] if reason else ""
    return f"{record.status}: {why[:300]}" if why else record.status


def say_resumed(journal: Journal, say: Callable[[str], None]) -> None:
    """Say that a calibration resumes, and from what, when its journal holds runs."""
    runs = journal.runs()
    if runs:
        failed = sum(1 for r in runs if not r.ok)
        say(
            f"resuming from {journal.path}: {len(runs)} runs journaled ({failed} without an "
            "angle); they are replayed, not run again"
        )


class LadderProgress:
    """The evaluator's callbacks, as lines for ``say``, each naming the ladder's rung."""

    def __init__(
        self, say: Callable[[str], None], budget: Callable[[], int], slots: int, started: float
    ) -> None:
        self.say, self.budget, self.slots, self.started = say, budget, max(1, slots), started
        self.ladder: _Rungs | None = None
        self.checking_valley = False
        self.named: str | None = None
        self.walls: list[float] = []  # the wall time of each run made now, not cached
        self.executed = 0

    def follow(self, ladder: _Rungs) -> None:
        """The ladder whose rungs the lines count (runs start inside its run())."""
        self.ladder = ladder

    def valley_checks(self) -> None:
        """From here on the runs check the valley: they are named so, not as rungs."""
        self.checking_valley = True

    def stage(self) -> str:
        """What the runs now in flight are for: a rung, a valley check, or the stage a
        search without rungs named (`named`: "design", "proposal", …)."""
        if self.checking_valley:
            return "valley check"
        if self.named is not None:
            return self.named
        return f"rung {(len(self.ladder.rungs) if self.ladder is not None else 0) + 1}"

    def name_stage(self, name: str) -> None:
        self.named = name

    def left(self) -> str:
        """The runs done of the most the calibration may take, and at the pace of its
        runs so far, the time that is left at most."""
        budget = self.budget()
        done = f"runs {self.executed} of at most {budget}"
        if not self.walls:
            return done
        per_run = sum(self.walls) / len(self.walls)
        left_s = max(0, budget - self.executed) * per_run / self.slots
        return f"{done} · at most {_duration(left_s)} left ({per_run:.0f} s a run)"

    def started_run(self, point: Point, seed: int, executed: int) -> None:
        self.executed = executed
        self.say(
            f"{self.stage()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed {seed}: "
            f"started · {self.left()}"
        )

    def finished_run(self, point: Point, record: RunRecord, executed: int) -> None:
        self.executed = executed
        if not record.cached:
            self.walls.append(record.simulated_wall_s)
        shown = f"{record.beta:.2f}°" if record.beta is not None else failure(record)
        wall = "cached" if record.cached else f"{record.simulated_wall_s:.0f} s"
        self.say(
            f"{self.stage()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed "
            f"{record.seed}: {shown} ({wall}) · {self.left()}"
        )

    def waiting(self, in_flight: list[tuple[int, RunProgress | None]]) -> None:
        runs = "; ".join(f"seed {seed}: {describe_run(state)}" for seed, state in in_flight)
        elapsed = _duration(time.monotonic() - self.started)
        self.say(f"{self.stage()}: {runs} · {self.left()} · {elapsed} elapsed")


def describe_run(state: RunProgress | None) -> str:
    """A run in flight as `demcal run` shows it (or that it has not said anything yet)."""
    return "starting LIGGGHTS" if state is None else state.describe()


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min"
