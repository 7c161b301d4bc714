"""How sure a multi-seed β is: seed scatter and fit error, each shown, then combined.

Santos (2013, §4.1) combined the ±1 pixel of reading a screenshot with the scatter of
random packings as E = √(a² + b²). demcal does the same with what it can measure: for
a mean over n seeds, the scatter part is the standard error sd/√n over the seeds and
the fit part is the flank fits' own error of that mean, rms(σ_fit)/√n (σ_fit of each
run from its four slope fits, repose.ReposeResult.beta_fit_stderr). The scatter of
the seeds already holds some fit noise, so E errs on the safe side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# The columns every multi-seed β is shown with, in `BetaError.columns` order.
BETA_COLUMNS = ("beta_mean", "beta_stderr", "beta_sd", "beta_fit_error", "beta_error", "n_seeds")


@dataclass(frozen=True)
class BetaError:
    """A multi-seed β (°): its mean, the two parts of its error and their combination."""

    mean: float
    n: int
    scatter: float  # sd/√n over the seeds; NaN below two seeds
    fit: float  # rms(σ_fit)/√n; NaN when no run has a fit error (the chord)
    sd: float

    @property
    def combined(self) -> float:
        """E = √(scatter² + fit²); NaN unless the scatter is known."""
        if not math.isfinite(self.scatter):
            return math.nan
        return math.hypot(self.scatter, self.fit if math.isfinite(self.fit) else 0.0)

    def columns(self, mean_key: str = "beta_mean") -> dict[str, float | int]:
        """The table columns every multi-seed β is shown with (sweeps, ladders, the
        calibration's result): mean, seed standard error, sd, fit error, E, seeds."""
        values = (self.mean, self.scatter, self.sd, self.fit, self.combined, self.n)
        return dict(zip((mean_key, *BETA_COLUMNS[1:]), values, strict=True))


def beta_error(betas: Sequence[float], fit_stderrs: Sequence[float | None] = ()) -> BetaError:
    """The error of the mean of ``betas``; ``fit_stderrs`` holds each run's σ_fit (or
    None), and may be empty."""
    values = np.asarray(betas, dtype=float)
    n = len(values)
    sd = float(np.std(values, ddof=1)) if n > 1 else math.nan
    fits = np.array([f for f in fit_stderrs if f is not None and math.isfinite(f)], dtype=float)
    fit = float(np.sqrt(np.mean(fits**2)) / math.sqrt(n)) if n and len(fits) else math.nan
    return BetaError(
        mean=float(values.mean()) if n else math.nan,
        n=n,
        scatter=sd / math.sqrt(n) if n > 1 else math.nan,
        fit=fit,
        sd=sd,
    )


DEFAULT_SCATTER_DEG = 1.0  # the seed scatter when no point has two seeds yet


def seed_scatter(betas_by_point: Sequence[Sequence[float]]) -> float:
    """The pooled sd of one run's β, √(Σ (n_i − 1) s_i² / Σ (n_i − 1)), over the points
    measured with two seeds or more; DEFAULT_SCATTER_DEG when there are none."""
    groups = [np.asarray(b, dtype=float) for b in betas_by_point if len(b) > 1]
    dof = scatter_dof(betas_by_point)
    if not dof:
        return DEFAULT_SCATTER_DEG
    return math.sqrt(sum(float(((g - g.mean()) ** 2).sum()) for g in groups) / dof)


# The seed scatter of a heap grows with its steepness (the reference case by chord,
# 2026-12-18: sd 0.8–0.9° at 35–37°, 1.0–1.1° at 43–45°, 1.6–2.4° at 47–49°), so a
# tolerance is judged with the scatter of the pairs within this of its target.
NEAR_TARGET_DEG = 5.0
MIN_NEAR_DOF = 4  # fewer degrees of freedom near the target: every pair


def near_target(betas_by_point: Sequence[Sequence[float]], target: float) -> list[Sequence[float]]:
    """The pairs whose mean β lies within NEAR_TARGET_DEG of ``target``, if their seeds
    hold MIN_NEAR_DOF degrees of freedom or more (`scatter_dof`); else every pair."""
    near = [
        b for b in betas_by_point if len(b) and abs(float(np.mean(b)) - target) <= NEAR_TARGET_DEG
    ]
    return near if scatter_dof(near) >= MIN_NEAR_DOF else list(betas_by_point)


def scatter_dof(betas_by_point: Sequence[Sequence[float]]) -> int:
    """The degrees of freedom of `seed_scatter`, Σ (n_i − 1)."""
    return sum(len(b) - 1 for b in betas_by_point if len(b) > 1)


# The stated error of an answer is a 95 % interval: its half-width is Student's t at the
# pooled scatter's degrees of freedom times the standard error of the mean.
INTERVAL_LEVEL = 0.95


def interval_half_width(sd: float, n: int, dof: int, fit: float = math.nan) -> float:
    """The 95 % half-width of a mean over ``n`` seeds whose one-run scatter ``sd`` was
    pooled over ``dof`` degrees of freedom (`seed_scatter`, `scatter_dof`), with the flank
    fits' error ``fit`` of that mean added in quadrature (E = √(a² + b²), Santos 2013
    §4.1); the normal 1.96 when no scatter was pooled yet (sd is then a default)."""
    from scipy.stats import t as student_t

    if n < 1:
        return math.nan
    quantile = float(student_t.ppf(0.5 + INTERVAL_LEVEL / 2, dof)) if dof else 1.96
    standard = math.hypot(sd / math.sqrt(n), fit if math.isfinite(fit) else 0.0)
    return quantile * standard
