"""A shear-cell run read into its numbers: τ/σn against the shear displacement, the
peak and the steady friction μ_eff = tan φ, the inertial number (docs/shear_cell.md,
'What a run reports').

Pure: the samples the deck printed in, a typed `ShearNumbers` out. Each sample is an
average over its steps (LIGGGHTS' ``fix ave/time``) of the force the bed puts on the
lid: its shear force along x over its normal force is τ/σn, as a ring shear tester
reads it from the lid's tie rods and its load. The cell is periodic along and across
the shear, so no wall friction enters it: the base and the lid are its only walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict

from demcal.core.errors import MeasureError
from demcal.physics.contact_mechanics import inertial_number

# The steady friction's standard error: the window's samples in this many consecutive
# batches, the sd of their means over √n (batch means: the samples are correlated).
STEADY_BATCHES = 5
# The peak is the largest running mean of this many samples (one sample is noisy).
PEAK_SMOOTHING_SAMPLES = 5
# The steady friction needs at least this many samples in its window.
LEAST_WINDOW_SAMPLES = 2 * STEADY_BATCHES


@dataclass(frozen=True)
class ShearSample:
    """One printed sample: the base's travel (m), the mean forces (N) of the bed on the
    lid over the sample's steps — up, and along x (the way the base drags the bed) — and
    the lid's height (m)."""

    travel_m: float
    lid_force_n: float
    shear_force_n: float
    lid_z_m: float


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class ShearCurve(_Frozen):
    """τ and σn on the lid against the travel, one point a sample."""

    travel_m: tuple[float, ...]
    shear_stress_pa: tuple[float, ...]
    normal_stress_pa: tuple[float, ...]

    @property
    def friction(self) -> np.ndarray:
        """τ/σn at each sample."""
        return np.asarray(self.shear_stress_pa) / np.asarray(self.normal_stress_pa)


class ShearNumbers(_Frozen):
    """What one shear-cell run measured (the module docstring). ``steady_friction`` is
    μ_eff, its ``steady_friction_se`` from batch means within the run (not over seeds);
    ``lid_height_m`` the lid's plate above the floor when the shear started."""

    steady_friction: float
    steady_friction_se: float
    peak_friction: float
    peak_travel_m: float
    window_m: tuple[float, float]
    normal_stress_pa: float
    target_normal_stress_pa: float
    inertial_number: float
    lid_height_m: float
    curve: ShearCurve
    method: str

    @property
    def steady_angle_deg(self) -> float:
        """The angle of internal friction φ = atan μ_eff (degrees)."""
        return math.degrees(math.atan(self.steady_friction))


@dataclass(frozen=True)
class ShearTest:
    """What a run's numbers are read against: the cell, the test and the grains."""

    area_m2: float  # the lid's
    travel_m: float
    window: tuple[float, float]  # fractions of the travel
    target_normal_stress_pa: float
    shear_speed_m_s: float
    diameter_m: float
    density_kg_m3: float
    band_d: float  # the shear band the inertial number's rate is taken over


def shear_numbers(samples: list[ShearSample], test: ShearTest) -> ShearNumbers:
    """The numbers of one run's samples (MeasureError when its steady window holds too
    few samples or the lid lost the bed)."""
    if not samples:
        raise MeasureError("no shear samples in the log: the run never sheared")
    travel = np.array([s.travel_m for s in samples])
    normal = np.array([s.lid_force_n for s in samples])
    shear = np.array([s.shear_force_n for s in samples])
    if np.any(normal <= 0.0) or shear.sum() <= 0.0:
        raise MeasureError(
            "the lid carried no load in a sample, or felt no shear force: it lost the bed"
        )
    tau, sigma = shear / test.area_m2, normal / test.area_m2
    mu = tau / sigma
    low, high = (f * test.travel_m for f in test.window)
    inside = (travel >= low - 1e-12) & (travel <= high + 1e-12)
    if inside.sum() < LEAST_WINDOW_SAMPLES:
        raise MeasureError(
            f"only {int(inside.sum())} shear samples between {low * 1e3:.3g} and "
            f"{high * 1e3:.3g} mm of travel (at least {LEAST_WINDOW_SAMPLES})"
        )
    batches = [float(b.mean()) for b in np.array_split(mu[inside], STEADY_BATCHES)]
    smooth = np.convolve(mu, np.ones(PEAK_SMOOTHING_SAMPLES) / PEAK_SMOOTHING_SAMPLES, "valid")
    peak_at = int(np.argmax(smooth)) + PEAK_SMOOTHING_SAMPLES // 2 if len(smooth) else 0
    stress = float(sigma[inside].mean())
    rate = test.shear_speed_m_s / (test.band_d * test.diameter_m)
    return ShearNumbers(
        steady_friction=float(mu[inside].mean()),
        steady_friction_se=float(np.std(batches, ddof=1) / math.sqrt(len(batches))),
        peak_friction=float(smooth.max()) if len(smooth) else float(mu.max()),
        peak_travel_m=float(travel[min(peak_at, len(travel) - 1)]),
        window_m=(low, high),
        normal_stress_pa=stress,
        target_normal_stress_pa=test.target_normal_stress_pa,
        inertial_number=inertial_number(rate, test.diameter_m, stress, test.density_kg_m3),
        lid_height_m=samples[0].lid_z_m,
        curve=ShearCurve(
            travel_m=tuple(travel.tolist()),
            shear_stress_pa=tuple(tau.tolist()),
            normal_stress_pa=tuple(sigma.tolist()),
        ),
        method=(
            f"μ_eff: mean τ/σn over {test.window[0]:g}–{test.window[1]:g} of the travel, se of "
            f"{STEADY_BATCHES} batch means; peak: largest running mean of "
            f"{PEAK_SMOOTHING_SAMPLES} samples; I with γ̇ = v / {test.band_d:g} d"
        ),
    )
