"""The four-sided angle of repose of a heap on the flow-box plate (docs/flowbox.md).

For each of the two large walls (front y = y_front, back y = y_back) the grains in a
slab against it give a free-surface profile over the plate: the upper envelope of
their silhouettes in the x–z plane. Each profile has a crest (not necessarily at
x = 0) and two flanks; a flank's angle is read from the part of the profile between
the toe and the crest. With the four flank angles (left/right × front/back):

    β_E = (β_ef + β_ev)/2,  β_D = (β_df + β_dv)/2,  β = (β_E + β_D)/2     (Santos 2013)

Measurement is pure: arrays in, a `ReposeResult` out.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from demcal.core.errors import MeasureError
from demcal.measure.flanks import WallProfile, flank_angle, wall_profile
from demcal.measure.ruler import Frame, Reading

# Raised whenever the rules of measure_heap change, so that cached runs measured by
# older rules are measured again (runner.reread) instead of being trusted.
# 2: a bed that stands over the plate's ends is no heap (MAX_END_HEIGHT_FRACTION).
# 3: the half-plate chord and the upper-flank fit among the readings, and the bed's
# and heap's other numbers (demcal.measure.bed) in every result
MEASURE_VERSION = 3


# The angles a measurement reports, in degrees.
ANGLE_KEYS = (
    "beta",
    "beta_left",
    "beta_right",
    "beta_left_front",
    "beta_left_back",
    "beta_right_front",
    "beta_right_back",
)


@dataclass(frozen=True)
class ReposeResult:
    """The four flank angles, their means and how they were read (degrees)."""

    beta_left_front: float
    beta_left_back: float
    beta_right_front: float
    beta_right_back: float
    beta_left: float
    beta_right: float
    beta: float
    n_on_plate: int
    reading: Reading
    profiles: dict[str, WallProfile] = field(repr=False)

    @property
    def beta_fit_stderr(self) -> float | None:
        """Standard error of β from the four flank fits (°): β is their mean, so
        σ_β = √(Σ σ_i²) / 4, each σ_i the slope's standard error through d(atan s)/ds.
        None for the chord, which is not a fit."""
        if self.reading.method != "fit":
            return None
        errors = [
            getattr(profile, side).stderr_deg
            for profile in self.profiles.values()
            for side in ("left", "right")
        ]
        return math.sqrt(sum(e * e for e in errors)) / len(errors)

    def summary(self) -> dict[str, object]:
        """The angles and the reading, without the profiles."""
        data: dict[str, object] = {
            name: getattr(self, name) for name in (*ANGLE_KEYS, "n_on_plate")
        }
        data["beta_fit_stderr"] = self.beta_fit_stderr
        data["reading"] = asdict(self.reading)
        data["fit_quality"] = {
            f"{flank}_{wall}": {
                "stderr_deg": getattr(profile, flank).stderr_deg,
                "r_squared": getattr(profile, flank).r_squared,
                "n_points": getattr(profile, flank).n_points,
            }
            for wall, profile in self.profiles.items()
            for flank in ("left", "right")
        }
        return data


def four_sided_mean(
    left_front: float, left_back: float, right_front: float, right_back: float
) -> tuple[float, float, float]:
    """(β_left, β_right, β): the flank means and their mean (Santos 2013, Table 2.1)."""
    left = (left_front + left_back) / 2.0
    right = (right_front + right_back) / 2.0
    return left, right, (left + right) / 2.0


def measure_heap(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    frame: Frame,
    reading: Reading | None = None,
    body: np.ndarray | None = None,
) -> ReposeResult:
    """Four-sided angle of repose of the spheres at (x, y, z) with radii ``radius`` (m).

    Spheres below the plate (spilled through the gates) and beyond its ends are
    ignored. For clumps, ``body`` holds each sphere's clump id: the free surface is the
    outermost sphere surfaces all the same, and the count on the plate counts clumps.
    """
    reading = reading or Reading()
    x, y, z, radius = (np.asarray(a, dtype=float) for a in (x, y, z, radius))
    on_plate = (z > frame.plate_z) & (x >= frame.plate_x_min) & (x <= frame.plate_x_max)
    if not on_plate.any():
        raise MeasureError(
            f"no grains on the plate: none of the {len(x)} spheres lies above z = "
            f"{frame.plate_z:g} m between x = {frame.plate_x_min:g} and {frame.plate_x_max:g} m "
            "(is this the frame of the run that made the dump? pass its --case)"
        )
    outline = reading.view == "outline"  # every grain on the plate, seen through a wall
    front = on_plate & (outline | (y <= frame.y_front + reading.slab_width_m))
    back = on_plate & (outline | (y >= frame.y_back - reading.slab_width_m))
    walls: tuple[tuple[Literal["front", "back"], np.ndarray], ...] = (
        ("front", front),
        ("back", back),
    )
    profiles: dict[str, WallProfile] = {
        name: wall_profile(x[mask], z[mask], radius[mask], frame, reading, name)
        for name, mask in walls
    }

    lf = flank_angle(profiles["front"], "left", reading, frame)
    lb = flank_angle(profiles["back"], "left", reading, frame)
    rf = flank_angle(profiles["front"], "right", reading, frame)
    rb = flank_angle(profiles["back"], "right", reading, frame)
    left, right, beta = four_sided_mean(lf, lb, rf, rb)
    return ReposeResult(
        beta_left_front=lf,
        beta_left_back=lb,
        beta_right_front=rf,
        beta_right_back=rb,
        beta_left=left,
        beta_right=right,
        beta=beta,
        n_on_plate=int(on_plate.sum() if body is None else len(np.unique(body[on_plate]))),
        reading=reading,
        profiles=profiles,
    )


def reading_name(reading: Reading) -> str:
    """A reading's short name: ``fit 0.15-0.85``, ``chord`` or ``half_plate``."""
    name = (
        reading.method
        if reading.method != "fit"
        else f"fit {reading.band[0]:g}-{reading.band[1]:g}"
    )
    return f"{name} outline" if reading.view == "outline" else name
