"""The surrogate of β (or another of a run's numbers) over the friction plane: samples
in, predictions with a standard deviation that holds out.

A plane (weighted least squares) carries the trend where runs are few or far (a ladder
gives only a handful of pairs, and β rises with both frictions); a Gaussian process
(scikit-learn's ``GaussianProcessRegressor``) on what the plane leaves adds the
curvature the runs show. Three things make its sd one that holds (measured on the model
benchmark, benchmarks/bench_ladder_noise.py, and tested on known functions,
tests/test_coverage.py):

- each pair's noise is the measured seed scatter over √n, the sd of one run pooled over
  the pairs whose β lies near that pair's (steeper heaps scatter more;
  `demcal.measure.uncertainty.near_target`);
- the process's length scales are bounded by what the runs resolve: no shorter than
  the closest spacing of their values along an axis;
- away from every run the surrogate says it does not know: a reach term, the sd of a
  process that has seen the runs' places but none of their values, grows from zero at
  the runs to REACH_SD_FACTOR times the samples' spread at a third of their extent;
  and a trend term adds, in quadrature, the change the plane predicts beyond the runs'
  span along each axis (there a trend may stop, as μs saturates, or go on). Neither
  changes a prediction's mean, only how sure it claims to be.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

from demcal.calibrate.inputs.point import Point, group_by_point
from demcal.measure.uncertainty import near_target, scatter_dof, seed_scatter


@dataclass(frozen=True)
class Sample:
    """One finished run of the material: its friction pair and β in the case's reading."""

    mu_s: float
    mu_r: float
    beta: float


# Length scales of the pair scaled to its bounds: never below MIN_LENGTH_SCALE, never
# above MAX_LENGTH_SCALE (the plane itself).
MIN_LENGTH_SCALE, MAX_LENGTH_SCALE = 0.05, 10.0
MIN_EXTENT = 0.1  # an axis the runs hardly span still gets this much room (scaled)
# Far from every run β may differ from the surrogate by about this many times the
# samples' own spread (their sd). On the model benchmark (2026-12-20, without the
# valley's probes) the valley checks fell within 2 predicted sd in 66.5 % without it.
REACH_SD_FACTOR = 1.7
# The reach's length scale, as a share of the runs' extent along an axis. With the
# valley's probes in the model benchmark (30 draws, 180 checks) the checks fell within 2
# predicted sd in 73.9 % with the reach alone (over half the extent), 88.9 % with the
# trend term added, 96.7 % with this a third and 98.9 % with a quarter.
REACH_LENGTH = 1 / 3


class Surrogate:
    """β(μs, μr) from samples, the pair scaled to the bounds (see the module).
    ``scatter_deg`` is the noise until a pair has two seeds; ``scatter_rises`` is false
    for an observable other than β, whose scatter is pooled over every pair."""

    def __init__(
        self,
        samples: list[Sample],
        mu_s_bounds: tuple[float, float],
        mu_r_bounds: tuple[float, float],
        scatter_deg: float,
        scatter_rises: bool = True,
    ) -> None:
        self.mu_s_bounds, self.mu_r_bounds = mu_s_bounds, mu_r_bounds
        by_pair = group_by_point(samples, lambda s: Point.of(s.mu_s, s.mu_r), lambda s: s.beta)
        pairs = np.array([(p.mu_s, p.mu_r) for p in by_pair])
        x = self._scaled(pairs[:, 0], pairs[:, 1])
        y = np.array([np.mean(b) for b in by_pair.values()])
        n = np.array([len(b) for b in by_pair.values()], dtype=float)
        groups = [tuple(b) for b in by_pair.values()]
        # a noiseless observable (a model's) still weighs its pairs alike
        noise = np.maximum(pair_noise_sd(groups, scatter_deg, scatter_rises), 1e-9)
        self.samples_used = int(n.sum())
        design = np.column_stack([np.ones(len(x)), x])
        weights = np.sqrt(n) / noise
        self.plane = np.linalg.lstsq(design * weights[:, None], y * weights, rcond=None)[0]
        # the plane's own uncertainty: a pair's mean has variance noise² / n, so the
        # weighted least-squares coefficients have covariance (Xᵀ W X)⁻¹, W = n / noise²
        self.plane_cov = np.linalg.pinv(design.T @ (design * (weights**2)[:, None]))
        residual = y - design @ self.plane
        self.scale = max(float(np.std(y)), float(noise.max()), 1e-6)
        kernel = ConstantKernel(0.3, (0.1, 1e2)) * RBF([0.3, 0.3], length_scale_bounds(x))
        self.gp = GaussianProcessRegressor(
            kernel, alpha=(noise / self.scale) ** 2 / n, n_restarts_optimizer=3, random_state=0
        )
        with warnings.catch_warnings():
            # a length scale at its bound means β hardly changes along that axis: an
            # answer, not a fault, so it is not shown to the user
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.gp.fit(x, residual / self.scale)
        self.reach = _reach(x, REACH_SD_FACTOR * float(np.std(y)) / self.scale)
        self.span = (x.min(axis=0), x.max(axis=0))  # the runs' scaled span, for the trend

    def _scaled(self, mu_s: np.ndarray, mu_r: np.ndarray) -> np.ndarray:
        (s0, s1), (r0, r1) = self.mu_s_bounds, self.mu_r_bounds
        return np.column_stack([(mu_s - s0) / (s1 - s0), (mu_r - r0) / (r1 - r0)])

    def predict(self, mu_s: np.ndarray, mu_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(mean β, its standard deviation) in degrees at each pair."""
        x = self._scaled(mu_s, mu_r)
        mean, sd = self.gp.predict(x, return_std=True)
        _, unknown = self.reach.predict(x, return_std=True)
        design = np.column_stack([np.ones(len(x)), x])
        plane_var = np.einsum("ij,jk,ik->i", design, self.plane_cov, design)
        var = self.scale**2 * (sd**2 + unknown**2) + plane_var + self._trend(x) ** 2
        return design @ self.plane + self.scale * mean, np.sqrt(var)

    def _trend(self, x: np.ndarray) -> np.ndarray:
        """How much the plane's trend adds beyond the runs' span, axis by axis: beyond
        them a trend may stop (μs saturates) or go on, and the runs cannot tell which,
        so the surrogate claims none of it. Between the runs, the reach term speaks."""
        low, high = self.span
        beyond = np.maximum(x - high, 0.0) + np.maximum(low - x, 0.0)
        return beyond @ np.abs(self.plane[1:])


def _reach(x: np.ndarray, amplitude: float) -> GaussianProcessRegressor:
    """A process fixed to the runs' places (zero at each, no noise) whose sd grows to
    ``amplitude`` away from them, over REACH_LENGTH of the runs' extent along each axis."""
    extent = np.maximum(REACH_LENGTH * np.ptp(x, axis=0), 2 * REACH_LENGTH * MIN_EXTENT)
    kernel = ConstantKernel(max(amplitude, 1e-6) ** 2, "fixed") * RBF(extent, "fixed")
    return GaussianProcessRegressor(kernel, alpha=1e-8, optimizer=None).fit(x, np.zeros(len(x)))


def pair_noise_sd(groups: list[tuple[float, ...]], fallback: float, rises: bool) -> np.ndarray:
    """One run's seed sd at each pair of ``groups`` (β over its seeds): with ``rises``,
    pooled over the pairs whose mean lies within NEAR_TARGET_DEG of the pair's own, or
    over every pair when those hold too few degrees of freedom (`near_target`); else over
    every pair; ``fallback`` when no pair has two seeds."""
    if not scatter_dof(groups):
        return np.full(len(groups), fallback)
    if not rises:
        return np.full(len(groups), seed_scatter(groups))
    return np.array([seed_scatter(near_target(groups, float(np.mean(g)))) for g in groups])


def length_scale_bounds(x: np.ndarray) -> list[tuple[float, float]]:
    """Per axis of the scaled pairs ``x``: from the closest spacing of distinct values
    (the runs cannot resolve a wiggle shorter than that: two values per axis, as a 2 × 2
    design has, resolve a plane only) to MAX_LENGTH_SCALE."""
    bounds = []
    for axis in x.T:
        values = np.unique(np.round(axis, 9))
        spacing = float(np.min(np.diff(values))) if len(values) > 1 else MIN_LENGTH_SCALE
        bounds.append((min(max(spacing, MIN_LENGTH_SCALE), MAX_LENGTH_SCALE), MAX_LENGTH_SCALE))
    return bounds
