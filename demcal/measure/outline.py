"""A heap's outline from outside a dump, read by the dump's own ruler: a photo's
(`demcal.measure.photo`) or a measured line's (`demcal.measure.profile_file`), as
heights above the plate (m) along it, handed to the same flank code as a dump's
profile (`demcal.measure.flanks`). One outline is one wall's view: β is the mean of
its two flanks."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from demcal.core.errors import MeasureError
from demcal.measure.flanks import WallProfile, bin_centres, flank_angle, profile_flanks
from demcal.measure.ruler import Frame, Reading

MIN_OUTLINE_POINTS = 8  # a measured profile with fewer points says nothing of two slopes


@dataclass(frozen=True)
class OutlineReading:
    """β of one outline and its two flanks (°), read as ``reading`` says."""

    beta_left: float
    beta_right: float
    beta: float
    reading: Reading
    profile: WallProfile

    @property
    def beta_fit_stderr(self) -> float | None:
        """β's standard error from the two flank fits (°; None for the chords)."""
        if self.reading.method != "fit":
            return None
        left, right = self.profile.left.stderr_deg, self.profile.right.stderr_deg
        return math.hypot(left, right) / 2.0

    def summary(self) -> dict[str, object]:
        """The keys a dump's measurement carries (``beta``, ``beta_left``, ``beta_right``,
        ``beta_fit_stderr``, ``reading``) and the outline's fit quality."""
        return {
            "beta": self.beta,
            "beta_left": self.beta_left,
            "beta_right": self.beta_right,
            "beta_fit_stderr": self.beta_fit_stderr,
            "reading": asdict(self.reading),
            "fit_quality": {
                side: {
                    "stderr_deg": getattr(self.profile, side).stderr_deg,
                    "r_squared": getattr(self.profile, side).r_squared,
                    "n_points": getattr(self.profile, side).n_points,
                }
                for side in ("left", "right")
            },
        }


def read_outline(
    x_m: np.ndarray,
    height_m: np.ndarray,
    frame: Frame,
    reading: Reading,
    grain_diameter_m: float,
) -> OutlineReading:
    """β of an outline: heights above the plate ``height_m`` at ``x_m`` (the frame's x),
    sampled at the reading's bins (bare plate beyond the outline's ends); the grain
    diameter sets what is too low to be a heap (MeasureError, as for a dump)."""
    x, h = np.asarray(x_m, dtype=float), np.asarray(height_m, dtype=float)
    if len(x) < MIN_OUTLINE_POINTS:
        raise MeasureError(
            f"the outline has {len(x)} points: at least {MIN_OUTLINE_POINTS} are needed to "
            "read two slopes"
        )
    order = np.argsort(x)
    x, h = x[order], np.clip(h[order], 0.0, None)
    centres = bin_centres(frame, reading)
    heights = np.interp(centres, x, h)
    # beyond the outline's ends by more than half a bin the plate is bare (a bin at an
    # end, a rounding away from the outline's last point, keeps that point's height)
    beyond = (centres < x[0] - reading.bin_width_m / 2) | (
        centres > x[-1] + reading.bin_width_m / 2
    )
    heights[beyond] = 0.0
    profile = profile_flanks(centres, heights, frame, reading, grain_diameter_m / 2, "front", 0)
    left = flank_angle(profile, "left", reading, frame)
    right = flank_angle(profile, "right", reading, frame)
    return OutlineReading(left, right, (left + right) / 2.0, reading, profile)
