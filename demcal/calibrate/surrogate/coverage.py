"""Whether what a calibration states is true: on a surface whose β is known (a model,
or a pair measured with many seeds), how often the true β lies inside each stated
interval, and how far predictions miss in units of their own predicted sd.

Pure arithmetic over records, used by `benchmarks/bench_ladder_noise.py` (a model
surface, truth exact) and tested on a surface with known truth. A stated 95 % interval
that holds covers the truth in about 95 % of answers; a predicted sd that holds leaves
about 95 % of its z-scores within ±2.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# A predicted sd holds when this share of |truth − prediction| / sd is within Z_LIMIT.
Z_LIMIT = 2.0


@dataclass(frozen=True)
class StatedAnswer:
    """One calibration's answer: what it stated, and the truth at its pair (°)."""

    target: float
    beta: float  # the stated β
    half_width: float  # the stated 95 % half-width E
    tolerance: float  # what the answer was accepted within
    truth: float  # the true β at the answer's pair


@dataclass(frozen=True)
class Coverage:
    """How often a set of answers told the truth, and how far they truly missed."""

    answers: int
    within_stated: float  # the share with |truth − β| ≤ E
    within_tolerance: float  # the share with |truth − target| ≤ tolerance
    miss_mean: float  # mean |truth − target|
    miss_p90: float

    def line(self) -> str:
        return (
            f"{self.answers} answers: truth within the stated E {self.within_stated:.1%}, "
            f"within the tolerance {self.within_tolerance:.1%}; true miss mean "
            f"{self.miss_mean:.2f}°, p90 {self.miss_p90:.2f}°"
        )


def coverage(answers: Sequence[StatedAnswer]) -> Coverage:
    """The coverage of ``answers`` (NaN shares when there are none)."""
    if not answers:
        return Coverage(0, math.nan, math.nan, math.nan, math.nan)
    truth = np.array([a.truth for a in answers])
    stated = np.abs(truth - [a.beta for a in answers]) <= [a.half_width for a in answers]
    miss = np.abs(truth - [a.target for a in answers])
    return Coverage(
        answers=len(answers),
        within_stated=float(np.mean(stated)),
        within_tolerance=float(np.mean(miss <= [a.tolerance for a in answers])),
        miss_mean=float(np.mean(miss)),
        miss_p90=float(np.percentile(miss, 90)),
    )


@dataclass(frozen=True)
class Prediction:
    """A surrogate's prediction at a pair and the truth there (°)."""

    predicted: float
    sd: float
    truth: float

    @property
    def z(self) -> float:
        return (self.truth - self.predicted) / self.sd if self.sd > 0 else math.inf


@dataclass(frozen=True)
class ZScores:
    """The spread of predictions' misses over their predicted sd."""

    predictions: int
    within_limit: float  # the share with |z| ≤ Z_LIMIT
    z_rms: float  # 1 for a predicted sd that is right on average

    def line(self) -> str:
        return (
            f"{self.predictions} predictions: |miss| ≤ {Z_LIMIT:g} predicted sd in "
            f"{self.within_limit:.1%}, rms miss / sd {self.z_rms:.2f}"
        )


def z_scores(predictions: Sequence[Prediction]) -> ZScores:
    """How well ``predictions``' sd tells their misses (NaN when there are none)."""
    if not predictions:
        return ZScores(0, math.nan, math.nan)
    z = np.array([p.z for p in predictions])
    return ZScores(
        len(z), float(np.mean(np.abs(z) <= Z_LIMIT)), float(np.sqrt(np.mean(np.minimum(z**2, 1e6))))
    )
