"""What the grid study's verdicts rest on, measured rather than assumed
(docs/two_observables.md, 'What the verdicts rest on'): each observable's seed scatter
pair by pair against the pooled one the verdicts use, the correlation of two
observables read off the same runs, and the surrogate's slopes against the grid's own
secants."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from demcal.studies.sensitivity.study import Observable


@dataclass(frozen=True)
class Scatter:
    """One observable's seed sd at each grid pair (≥ 2 runs) against its pooled sd."""

    pooled_sd: float
    pair_sds: tuple[float, ...]

    @property
    def ratios(self) -> np.ndarray:
        return np.asarray(self.pair_sds) / self.pooled_sd if self.pooled_sd > 0 else np.array([])


def scatter(observable: Observable) -> Scatter:
    """The per-pair sample sd of ``observable`` beside its pooled seed sd."""
    by_pair: dict[tuple[float, float], list[float]] = {}
    for (mu_s, mu_r, _), value in observable.by_run.items():
        by_pair.setdefault((mu_s, mu_r), []).append(value)
    sds = tuple(float(np.std(v, ddof=1)) for v in by_pair.values() if len(v) >= 2)
    return Scatter(observable.seed_sd, sds)


def same_run_correlation(a: Observable, b: Observable) -> tuple[float, int]:
    """Pearson's r of two observables' deviations from their pair means, over the runs
    that carry both (NaN with fewer than 4; two scenes share no run: NaN and 0)."""
    if a.scene != b.scene:
        return math.nan, 0
    shared = sorted(set(a.by_run) & set(b.by_run))
    if len(shared) < 4:
        return math.nan, len(shared)

    def deviations(o: Observable) -> np.ndarray:
        return np.array([o.by_run[k] - o.means[(k[0], k[1])][0] for k in shared])

    da, db = deviations(a), deviations(b)
    if not (np.std(da) > 0 and np.std(db) > 0):
        return math.nan, len(shared)
    return float(np.corrcoef(da, db)[0, 1]), len(shared)


def secants(
    observable: Observable, at: tuple[float, float]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """(∂/∂μs, ∂/∂μr) at a grid pair: the surrogate's and the grid's central secants
    (one-sided at an edge of the grid; NaN where the grid has no neighbour)."""
    grid_s = sorted({p[0] for p in observable.means})
    grid_r = sorted({p[1] for p in observable.means})

    def secant(
        axis: list[float], value: float, pair_of: Callable[[float], tuple[float, float]]
    ) -> float:
        i = axis.index(value)
        lo, hi = axis[max(i - 1, 0)], axis[min(i + 1, len(axis) - 1)]
        if lo == hi or pair_of(lo) not in observable.means or pair_of(hi) not in observable.means:
            return math.nan
        return (observable.means[pair_of(hi)][0] - observable.means[pair_of(lo)][0]) / (hi - lo)

    grid = (
        secant(grid_s, at[0], lambda s: (s, at[1])),
        secant(grid_r, at[1], lambda r: (at[0], r)),
    )
    slope = observable.gradient(*at)
    return (float(slope[0]), float(slope[1])), grid
