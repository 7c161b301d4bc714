"""What a calibration measures: friction pairs (`demcal.calibrate.inputs.point.Point`), β
over seeds at a pair (`Stats`), the rungs of the ladder in the order they were
measured and how it ended. Plain data shared by the ladder (`demcal.calibrate.ladder.climb`),
its evaluator and its reports."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from demcal.calibrate.inputs.point import Point
from demcal.measure.uncertainty import BetaError, beta_error


@dataclass(frozen=True)
class Stats:
    """β of a point over its successful seeds (degrees)."""

    point: Point
    betas: tuple[float, ...]
    seeds: tuple[int, ...]
    failed: int = 0  # failed runs at this point, retried ones included
    wall_s: float = 0.0
    fit_stderrs: tuple[float | None, ...] = ()

    @property
    def error(self) -> BetaError:
        """Seed scatter, flank-fit error and the two combined (demcal.measure.uncertainty)."""
        return beta_error(self.betas, self.fit_stderrs)

    @property
    def n(self) -> int:
        return len(self.betas)

    @property
    def beta(self) -> float:
        return self.error.mean

    @property
    def sd(self) -> float:
        return self.error.sd

    @property
    def stderr(self) -> float:
        return self.error.scatter


Evaluate = Callable[[Point, int], Stats]
# β at a pair from a local model over every run so far (the surrogate's posterior):
# (mean, its sd, the runs it rests on) in degrees; None where it cannot say.
LocalModel = Callable[[Point], tuple[float, float, int] | None]
# Where on the segment a → b a surrogate of every run so far predicts the target, as
# the fraction t of the way (0 < t < 1); None where it cannot say
# (`demcal.calibrate.surrogate.valley`).
Proposer = Callable[[Point, Point], float | None]


class BudgetExhausted(Exception):
    """Raised by an evaluator when the run budget is spent."""


@dataclass
class Rung:
    """One measured point of the calibration, in the order it was measured."""

    index: int
    stats: Stats
    role: Literal["start", "ladder", "raise", "refine", "confirm"]
    accepted: bool = False
    surrogate: bool = False  # placed where the surrogate predicted the target


def largest_by_point(rungs: list[Rung]) -> dict[Point, Rung]:
    """Each measured pair's largest measurement, the later one of equal size (a
    confirmation holds the seeds of the rung it confirms, so they count once)."""
    out: dict[Point, Rung] = {}
    for rung in rungs:
        held = out.get(rung.stats.point)
        if held is None or rung.stats.n >= held.stats.n:
            out[rung.stats.point] = rung
    return out


def betas_by_point(rungs: list[Rung]) -> dict[Point, tuple[float, ...]]:
    """Each measured pair's β over its seeds, from its largest measurement."""
    return {point: rung.stats.betas for point, rung in largest_by_point(rungs).items()}


@dataclass(frozen=True)
class StatedBeta:
    """What a converged answer states of β (°): its value, the half-width of its 95 %
    interval, what that rests on (``basis``: "5 seeds", or "a local model over 14
    runs"), the pooled seed sd σ behind it, and the seeds one pair would need for its
    interval to reach the case's tolerance_deg (2σ/√n ≤ tolerance_deg)."""

    beta: float
    half_width_deg: float
    basis: str
    seed_sd_deg: float
    seeds_to_floor: int


@dataclass
class Outcome:
    """How a calibration ended."""

    status: Literal["converged", "unreachable", "budget_exhausted", "failed", "jammed"]
    best: Rung | None
    rungs: list[Rung]
    message: str
    tolerance_deg: float = math.nan
    bound: str = ""  # for an unreachable target: the bounds that bind
    stated: StatedBeta | None = None  # a converged answer's β with its 95 % interval
    warnings: list[str] = field(default_factory=list)
