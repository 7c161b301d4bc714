"""The valley of a calibration: every friction pair (μs_pp, μr_pp) that a surrogate of
β predicts to give the target.

One measured angle fixes a line in the (μs, μr) plane, not a point. The surrogate
(`demcal.calibrate.surrogate.model`) is fitted to samples — every run of the same material,
which `demcal.calibrate.record.samples` reads from the run cache. The model is pure:
samples in, predictions out; it imports nothing of the run stage. Along each μs of a
grid over the calibration's μs bounds it finds the μr where the predicted β crosses the
target, and the μr band where the target lies within two predicted standard deviations;
it places the ladder's start and aims its moves (`guess_start`, `crossing_prediction`).
"""

from __future__ import annotations

import numpy as np

from demcal.calibrate.inputs.point import Point, group_by_point
from demcal.calibrate.surrogate.model import Sample, Surrogate
from demcal.core.record_fields import Degrees, Friction, StrictRecord
from demcal.measure.uncertainty import seed_scatter

__all__ = ["Sample", "Surrogate", "ValleyPoint", "crossing_prediction", "guess_start", "valley"]

VALLEY_MU_S_POINTS = 9  # the μs grid of the valley
MU_R_GRID = 241  # the μr grid each valley point is searched on
MIN_SAMPLES = 3  # fewer distinct pairs than this fit no surrogate


class ValleyPoint(StrictRecord):
    """A pair the surrogate predicts to give the target, with β's predicted standard
    deviation there and the μr band where the target is within 2 of them (the journal
    keeps the valley as first traced in these)."""

    mu_s: Friction
    mu_r: Friction
    beta_sd: Degrees
    mu_r_low: Friction
    mu_r_high: Friction


def valley(surrogate: Surrogate, target: float) -> list[ValleyPoint]:
    """Along each μs of the grid, the lowest μr where the predicted β reaches the target
    (none where it never does within the μr bounds)."""
    r0, r1 = surrogate.mu_r_bounds
    mu_r = np.linspace(r0, r1, MU_R_GRID)
    points = []
    for mu_s in np.linspace(*surrogate.mu_s_bounds, VALLEY_MU_S_POINTS):
        mean, sd = surrogate.predict(np.full_like(mu_r, mu_s), mu_r)
        above = np.nonzero(mean >= target)[0]
        if not len(above) or (above[0] == 0 and mean[0] > target + 2.0 * sd[0]):
            continue  # the target is out of reach (or below every μr) at this μs
        i = max(int(above[0]), 1)
        # linear interpolation of the crossing between grid points i − 1 and i
        t = (target - mean[i - 1]) / (mean[i] - mean[i - 1]) if mean[i] != mean[i - 1] else 0.0
        crossing = float(mu_r[i - 1] + min(max(t, 0.0), 1.0) * (mu_r[i] - mu_r[i - 1]))
        near = np.nonzero(np.abs(mean - target) <= 2.0 * sd)[0]
        band = (
            (float(mu_r[near.min()]), float(mu_r[near.max()]))
            if len(near)
            else (crossing, crossing)
        )
        points.append(
            ValleyPoint(
                mu_s=float(mu_s),
                mu_r=crossing,
                beta_sd=float(sd[i]),
                mu_r_low=band[0],
                mu_r_high=band[1],
            )
        )
    return points


# The surrogate proposes the ladder's first point only where it is this sure (°).
GUESS_MAX_SD_DEG = 3.0


def guess_start(
    samples: list[Sample],
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
    target: float,
    start: Point,
) -> ValleyPoint | None:
    """Where the ladder should start for ``target`` when the cache already knows the
    material: the valley point nearest the case's own μs, if the samples bracket the
    target (no extrapolation) and the surrogate is sure there; else None."""
    if len(sample_points(samples)) < MIN_SAMPLES:
        return None
    if not min(s.beta for s in samples) < target < max(s.beta for s in samples):
        return None
    surrogate = Surrogate(samples, mu_s_bounds, mu_r_bounds, seed_scatter(_by_pair(samples)))
    sure = [p for p in valley(surrogate, target) if p.beta_sd <= GUESS_MAX_SD_DEG]
    return min(sure, key=lambda p: abs(p.mu_s - start.mu_s), default=None)


SEGMENT_POINTS = 101  # the points a proposal searches between two pairs


def crossing_prediction(
    samples: list[Sample],
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
    target: float,
    a: Point,
    b: Point,
) -> tuple[float, float] | None:
    """(t, the predicted sd of β there): where on the segment a → b the surrogate of
    ``samples`` predicts β = target, the fraction t of the way (0 < t < 1) of the first
    crossing, if the surrogate is sure
    there (predicted sd ≤ GUESS_MAX_SD_DEG); None with fewer than MIN_SAMPLES pairs,
    without a crossing, where it is unsure, or when the target lies more than two seed
    sd beyond every run's β (no proposal rests on an extrapolated plane)."""
    pairs = sample_points(samples)
    if len(pairs) < MIN_SAMPLES or (len({p.mu_s for p in pairs}) < 2 and a.mu_s != b.mu_s):
        return None  # a surface along μs needs more than one μs
    if len({p.mu_r for p in pairs}) < 2 and a.mu_r != b.mu_r:
        return None
    betas = [s.beta for s in samples]
    scatter = seed_scatter(_by_pair(samples))
    if not min(betas) - 2 * scatter < target < max(betas) + 2 * scatter:
        return None  # a crossing the runs lie too far from to say (checked before the fit)
    surrogate = Surrogate(samples, mu_s_bounds, mu_r_bounds, scatter)
    t = np.linspace(0.0, 1.0, SEGMENT_POINTS)
    mean, sd = surrogate.predict(a.mu_s + t * (b.mu_s - a.mu_s), a.mu_r + t * (b.mu_r - a.mu_r))
    side = np.sign(mean - target)
    changed = np.nonzero(side != side[0])[0]
    if not len(changed):
        return None  # no crossing
    i = int(changed[0])
    f0, f1 = mean[i - 1] - target, mean[i] - target
    found = float(t[i - 1] + (t[i] - t[i - 1]) * f0 / (f0 - f1))
    if sd[i] > GUESS_MAX_SD_DEG or not 0.0 < found < 1.0:
        return None
    return found, float(sd[i])


def spans_the_plane(samples: list[Sample]) -> bool:
    """Enough distinct pairs, and more than one value of each friction, for a surface."""
    pairs = sample_points(samples)
    return (
        len(pairs) >= MIN_SAMPLES
        and len({p.mu_s for p in pairs}) > 1
        and len({p.mu_r for p in pairs}) > 1
    )


def fit_surrogate(
    samples: list[Sample], mu_s_bounds: tuple[float, float], mu_r_bounds: tuple[float, float]
) -> Surrogate | None:
    """The surrogate of ``samples``, their seed scatter pooled over every pair; None
    unless they span the plane."""
    if not spans_the_plane(samples):
        return None
    return Surrogate(samples, mu_s_bounds, mu_r_bounds, seed_scatter(_by_pair(samples)))


def sample_points(samples: list[Sample]) -> set[Point]:
    """The distinct friction pairs the samples were run at."""
    return {Point.of(s.mu_s, s.mu_r) for s in samples}


def _betas_by_point(samples: list[Sample]) -> dict[Point, list[float]]:
    return group_by_point(samples, lambda s: Point.of(s.mu_s, s.mu_r), lambda s: s.beta)


def _by_pair(samples: list[Sample]) -> list[tuple[float, ...]]:
    """Each pair's β over its runs, for the seed scatter."""
    return [tuple(betas) for betas in _betas_by_point(samples).values()]
