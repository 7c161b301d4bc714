"""Whether two observables of one run pin a friction pair (μs, μr): the angle between
their iso-lines, and the region of pairs consistent with both targets.

Each observable y_k(μs, μr) has an iso-line through a pair; near it, y_k changes by
∇y_k · δ for a step δ in the plane. Two targets y_1 = t_1, y_2 = t_2 cross at a pair
when their iso-lines are not parallel; with J the 2 × 2 matrix of the two gradients,
an error e in the observables moves the crossing by J⁻¹ e, so measured means with
standard errors σ_1, σ_2 put the pair in the ellipse of covariance
C = J⁻¹ diag(σ_1², σ_2²) J⁻ᵀ (a linearisation: good while the ellipse is small against
the curvature of the surfaces). The 95 % region is the ellipse scaled by
√χ²₂(0.95) = 2.45 when σ_1, σ_2 are known, or by √(2 F₂,ν(0.95)) when they are seed
scatters estimated with ν degrees of freedom (2.86 at ν = 10): a scatter from a few
seeds is often low, and the region must hold all the same. Pure numbers: no runs, no
files.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2
from scipy.stats import f as f_dist

CONFIDENCE = 0.95
# An iso-line angle below this (°) is taken as parallel: J is then too close to singular
# for a linear region to mean anything.
MIN_CROSSING_DEG = 1.0


@dataclass(frozen=True)
class Region:
    """The pairs consistent with two targets: the crossing, its covariance in
    (μs, μr), and the 95 % ellipse's half-widths along μs and μr and its semi-axes."""

    mu_s: float
    mu_r: float
    covariance: tuple[tuple[float, float], tuple[float, float]]
    half_width_mu_s: float
    half_width_mu_r: float
    semi_axes: tuple[float, float]
    orientation_deg: float  # of the major axis, from the μs axis in the (μs, μr) plane
    level: float = math.sqrt(chi2.ppf(CONFIDENCE, 2))  # the ellipse's scale, k

    def contains(self, mu_s: float, mu_r: float) -> bool:
        """Whether a pair lies inside the 95 % ellipse."""
        d = np.array([mu_s - self.mu_s, mu_r - self.mu_r])
        c = np.array(self.covariance)
        return float(d @ np.linalg.solve(c, d)) <= self.level**2

    def ellipse(self, points: int = 100) -> np.ndarray:
        """(points × 2) pairs on the 95 % ellipse, for a picture."""
        values, vectors = np.linalg.eigh(np.array(self.covariance))
        k = self.level
        t = np.linspace(0.0, 2.0 * math.pi, points)
        circle = np.column_stack([np.cos(t), np.sin(t)]) * k * np.sqrt(np.maximum(values, 0))
        return circle @ vectors.T + np.array([self.mu_s, self.mu_r])


Predict = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def gradient(
    predict: Predict,
    mu_s: float,
    mu_r: float,
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
) -> np.ndarray:
    """(∂/∂μs, ∂/∂μr) of a model's mean (``predict(μs, μr) -> (mean, sd)``) by central
    differences of 1 % of each bound range."""
    hs = 0.01 * (mu_s_bounds[1] - mu_s_bounds[0])
    hr = 0.01 * (mu_r_bounds[1] - mu_r_bounds[0])
    s = np.array([mu_s + hs, mu_s - hs, mu_s, mu_s])
    r = np.array([mu_r, mu_r, mu_r + hr, mu_r - hr])
    value, _ = predict(s, r)
    return np.array([(value[0] - value[1]) / (2 * hs), (value[2] - value[3]) / (2 * hr)])


Scales = tuple[float, float]


def bound_scales(mu_s_bounds: tuple[float, float], mu_r_bounds: tuple[float, float]) -> Scales:
    """The bound ranges (Δμs, Δμr) that normalise the plane: an angle between iso-lines
    means something only in axes of one scale (μr may be a length of 1e-4 m while μs is
    of order 1; in raw units two lines crossing at 50° read as 0.3°)."""
    return (mu_s_bounds[1] - mu_s_bounds[0], mu_r_bounds[1] - mu_r_bounds[0])


def crossing_angle_deg(
    gradient_a: np.ndarray, gradient_b: np.ndarray, scales: Scales | None = None
) -> float:
    """The angle between two iso-lines (°, 0 parallel to 90 square), that is between the
    two gradients, folded into [0, 90], in the plane normalised by ``scales`` (each axis
    divided by its bound range: ∂y/∂(μ/Δμ) = Δμ ∂y/∂μ), raw units when None. NaN when a
    gradient is zero."""
    a, b = np.asarray(gradient_a, float), np.asarray(gradient_b, float)
    if scales is not None:
        a, b = a * np.asarray(scales, float), b * np.asarray(scales, float)
    norms = float(np.linalg.norm(a) * np.linalg.norm(b))
    if norms == 0.0 or not math.isfinite(norms):
        return math.nan
    cos = min(1.0, abs(float(a @ b)) / norms)
    return math.degrees(math.acos(cos))


def consistent_region(
    mu_s: float,
    mu_r: float,
    gradient_a: np.ndarray,
    gradient_b: np.ndarray,
    stderr_a: float,
    stderr_b: float,
    dof: int | None = None,
    scales: Scales | None = None,
) -> Region | None:
    """The 95 % region of pairs around the crossing (``mu_s``, ``mu_r``) consistent with
    both targets, each observable's mean known to its standard error (estimated with
    ``dof`` degrees of freedom, or known when None); None when the iso-lines are
    parallel (within MIN_CROSSING_DEG in the plane normalised by ``scales``)."""
    angle = crossing_angle_deg(gradient_a, gradient_b, scales)
    if not math.isfinite(angle) or angle < MIN_CROSSING_DEG:
        return None
    jacobian = np.vstack([np.asarray(gradient_a, float), np.asarray(gradient_b, float)])
    inverse = np.linalg.inv(jacobian)
    cov = inverse @ np.diag([stderr_a**2, stderr_b**2]) @ inverse.T
    k = region_level(dof)
    values, vectors = np.linalg.eigh(cov)
    major = vectors[:, int(np.argmax(values))]
    return Region(
        mu_s=mu_s,
        mu_r=mu_r,
        covariance=((float(cov[0, 0]), float(cov[0, 1])), (float(cov[1, 0]), float(cov[1, 1]))),
        half_width_mu_s=k * math.sqrt(cov[0, 0]),
        half_width_mu_r=k * math.sqrt(cov[1, 1]),
        semi_axes=(k * math.sqrt(max(values.max(), 0.0)), k * math.sqrt(max(values.min(), 0.0))),
        orientation_deg=math.degrees(math.atan2(major[1], major[0])),
        level=k,
    )


def region_level(dof: int | None) -> float:
    """The 95 % ellipse's scale k: √χ²₂ for known errors, √(2 F₂,ν) for estimated ones."""
    if dof is None or dof <= 0:
        return math.sqrt(chi2.ppf(CONFIDENCE, 2))
    return math.sqrt(2.0 * f_dist.ppf(CONFIDENCE, 2, dof))


# A pair is pinned, by default, when its 95 % region's half-widths are under this
# fraction of each friction's bound range (a region wider is a segment of the valley).
PINNED_FRACTION = 1.0 / 8.0
# (± μs, ± μr): the 95 % half-widths a region must stay under to pin a pair.
Precision = tuple[float, float]


def default_precision(
    mu_s_bounds: tuple[float, float], mu_r_bounds: tuple[float, float]
) -> Precision:
    """PINNED_FRACTION of each bound range."""
    return (
        (mu_s_bounds[1] - mu_s_bounds[0]) * PINNED_FRACTION,
        (mu_r_bounds[1] - mu_r_bounds[0]) * PINNED_FRACTION,
    )


def pins_the_pair(
    region: Region | None,
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
    precision: Precision | None = None,
) -> bool:
    """Whether a region pins the pair: it exists and its 95 % half-widths along μs and
    μr are under ``precision`` (by default `default_precision` of the bounds)."""
    if region is None:
        return False
    within_s, within_r = precision or default_precision(mu_s_bounds, mu_r_bounds)
    return region.half_width_mu_s < within_s and region.half_width_mu_r < within_r
