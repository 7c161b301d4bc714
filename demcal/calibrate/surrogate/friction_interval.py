"""What β's 95 % interval says of the frictions themselves: a user carries μs and μr
into a hopper, not β.

One angle fixes a line in the (μs, μr) plane, not a point (the valley), so an interval
on a friction is conditional: with the other friction held at the answer's, β's 95 %
half-width E maps through the local slope of the surrogate over every run so far,
δμ = E / |∂β/∂μ| (demcal.calibrate.surrogate.identifiability.gradient). Where that half-width
spans the friction's whole bound range, β does not pin that friction here (μs saturates
above ≈ 0.5 on the thesis spheres: docs/two_observables.md) and none is stated. Pure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from demcal.calibrate.inputs.point import Point
from demcal.calibrate.surrogate.identifiability import Predict, gradient

BASIS = (
    "each friction with the other held at the answer's: β's 95 % interval over the "
    "surrogate's slope there (the valley's other pairs give the same β)"
)


@dataclass(frozen=True)
class FrictionIntervals:
    """95 % half-widths of μs_pp and μr_pp (None: β does not pin it within the bounds)
    and the slopes they rest on (° per unit of each)."""

    mu_s: float | None
    mu_r: float | None
    slope_mu_s: float
    slope_mu_r: float


def friction_intervals(
    predict: Predict,
    point: Point,
    beta_half_width_deg: float,
    mu_s_bounds: tuple[float, float],
    mu_r_bounds: tuple[float, float],
) -> FrictionIntervals:
    g = gradient(predict, point.mu_s, point.mu_r, mu_s_bounds, mu_r_bounds)
    halves = []
    for slope, (low, high) in zip(g, (mu_s_bounds, mu_r_bounds), strict=True):
        half = beta_half_width_deg / abs(slope) if slope else math.inf
        halves.append(half if math.isfinite(half) and half < high - low else None)
    return FrictionIntervals(halves[0], halves[1], float(g[0]), float(g[1]))


SATURATION_GRID = 41  # μs values the surrogate is read at, across the bounds


def saturated_from(
    predict: Predict, point: Point, beta_half_width_deg: float, mu_s_bounds: tuple[float, float]
) -> float | None:
    """Where β stops rising with μs (μr held at the answer's): the smallest μs from which
    the predicted β stays within ``beta_half_width_deg`` of its value at the bound, when
    the answer lies there (above it β no longer says which μs); None when β still rises
    at the answer (docs/two_observables.md: the spheres saturate above μs ≈ 0.5)."""
    mu_s = np.linspace(*mu_s_bounds, SATURATION_GRID)
    beta, _sd = predict(mu_s, np.full_like(mu_s, point.mu_r))
    flat = np.abs(beta - beta[-1]) <= beta_half_width_deg
    # the flat run that reaches the upper bound
    start = len(flat) - int(np.argmin(flat[::-1])) if not flat.all() else 0
    if start >= len(mu_s) or point.mu_s < mu_s[start]:
        return None
    return float(mu_s[start])
