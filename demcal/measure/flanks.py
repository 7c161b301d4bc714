"""One free-surface profile read into two flanks (docs/flowbox.md): the profile on the
reading's bins, the checks that it is a heap, its crest, and each flank's fit and
chord. The profile may come from a dump's grains (`free_surface_profile`), a photo or
a measured line (`demcal.measure.outline`): this code does not know which."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from demcal.core.errors import MeasureError
from demcal.measure.ruler import Frame, Reading

MIN_FLANK_POINTS = 3


# Below this height (in grain radii) a pile is a layer, not a heap with slopes.
MIN_HEAP_HEIGHT_RADII = 3.0


# For the chord, the crest is where the profile is within one grain radius of its top.
CREST_TOLERANCE_RADII = 1.0


# A heap's flanks run down to the plate's ends: LIGGGHTS heaps keep a shoulder of a grain
# or two there, at most 0.25 of the heap's height in the full-size runs measured. A pile
# standing higher than this fraction at an end is the bed that did not flow (a block
# held up by very high rolling friction, measured at 0.73); its shoulders are no slope.
# Piles only a few grains high (tiny test counts) keep a shoulder of half their height
# (0.42 measured), so a block must also stand at least this many radii high at the end.
MAX_END_HEIGHT_FRACTION = 0.5


MIN_BLOCK_END_RADII = 6.0


@dataclass(frozen=True)
class Flank:
    """One flank of one wall's profile."""

    angle_deg: float
    stderr_deg: float
    r_squared: float
    n_points: int
    x_from_m: float
    x_to_m: float
    chord_deg: float
    slope: float
    intercept_m: float


@dataclass(frozen=True)
class WallProfile:
    """The free surface along one wall and its two flanks."""

    wall: Literal["front", "back"]
    x_m: list[float]
    height_m: list[float]
    heap_height_m: float
    crest_from_m: float
    crest_to_m: float
    n_grains: int
    left: Flank
    right: Flank


def free_surface_profile(
    x: np.ndarray, top_z: np.ndarray, radius: np.ndarray, bin_centres: np.ndarray
) -> np.ndarray:
    """Upper envelope of circles (centre x, z; radius) at ``bin_centres``.

    ``top_z`` is the centre height; the envelope at b is max over grains of
    z + √(r² − (b − x)²). Bins no grain covers get −inf.
    """
    dx = bin_centres[None, :] - x[:, None]
    r2 = radius[:, None] ** 2
    cover = r2 - dx**2
    with np.errstate(invalid="ignore"):
        heights = np.where(cover >= 0.0, top_z[:, None] + np.sqrt(np.maximum(cover, 0.0)), -np.inf)
    if heights.size == 0:
        return np.full(bin_centres.shape, -np.inf)
    return heights.max(axis=0)


def _fit_flank(
    x: np.ndarray,
    h: np.ndarray,
    band: tuple[float, float],
    heap_height: float,
    rising: bool,
    chord_run: float,
    wall: str,
    side: str,
) -> Flank:
    lo, hi = band[0] * heap_height, band[1] * heap_height
    keep = (h >= lo) & (h <= hi)
    xs, hs = x[keep], h[keep]
    chord = math.degrees(math.atan2(heap_height, chord_run)) if chord_run > 0 else 90.0
    if len(xs) < MIN_FLANK_POINTS or np.ptp(xs) <= 0:
        raise MeasureError(
            f"{side} flank at the {wall} wall has {len(xs)} profile points in the height band "
            f"{band[0]:g}–{band[1]:g} of the heap: too few to fit a slope"
        )
    from scipy import stats  # here: a cached run is shown without loading scipy.stats

    fit = stats.linregress(xs, hs)
    slope = fit.slope if rising else -fit.slope
    angle = math.degrees(math.atan(slope))
    stderr = math.degrees(fit.stderr / (1.0 + slope**2))
    return Flank(
        angle_deg=angle,
        stderr_deg=stderr,
        r_squared=float(fit.rvalue**2),
        n_points=len(xs),
        x_from_m=float(xs.min()),
        x_to_m=float(xs.max()),
        chord_deg=chord,
        slope=float(fit.slope),
        intercept_m=float(fit.intercept),
    )


def _refuse_no_heap(heights: np.ndarray, heap_height: float, mean_radius: float, wall: str) -> None:
    """MeasureError when the profile is no heap: too low to read, or a block that
    stands high at an end of the plate (the bed did not flow off)."""
    if heap_height <= MIN_HEAP_HEIGHT_RADII * mean_radius:
        raise MeasureError(
            f"no heap at the {wall} wall: the free surface is {heap_height * 1e3:.1f} mm "
            f"high, less than {MIN_HEAP_HEIGHT_RADII / 2:g} grain diameters",
            reason="no_heap",
        )
    end_height = max(float(heights[0]), float(heights[-1]))
    if end_height > max(MAX_END_HEIGHT_FRACTION * heap_height, MIN_BLOCK_END_RADII * mean_radius):
        raise MeasureError(
            f"no heap at the {wall} wall: the grains stand {end_height * 1e3:.0f} mm high at "
            f"an end of the plate, {end_height / heap_height:.0%} of the pile's "
            f"{heap_height * 1e3:.0f} mm (more than {MAX_END_HEIGHT_FRACTION:.0%}): the bed "
            "did not flow off into a heap",
            reason="did_not_flow",
        )


def bin_centres(frame: Frame, reading: Reading) -> np.ndarray:
    """The x of the profile's bins over the plate (m): about ``reading.bin_width_m`` apart."""
    n_bins = max(4, math.ceil((frame.plate_x_max - frame.plate_x_min) / reading.bin_width_m))
    edges = np.linspace(frame.plate_x_min, frame.plate_x_max, n_bins + 1)
    return (edges[:-1] + edges[1:]) / 2.0


def wall_profile(
    x: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    frame: Frame,
    reading: Reading,
    wall: Literal["front", "back"],
) -> WallProfile:
    """Profile and flanks of the grains whose centres lie in the slab against one wall
    (or, in the outline view, of every grain on the plate)."""
    centres = bin_centres(frame, reading)
    heights = free_surface_profile(x, z - frame.plate_z, radius, centres)
    heights = np.where(np.isfinite(heights), heights, 0.0)  # bare plate: height 0
    mean_radius = float(np.mean(radius)) if len(radius) else 0.0
    return profile_flanks(centres, heights, frame, reading, mean_radius, wall, len(x))


def profile_flanks(
    centres: np.ndarray,
    heights: np.ndarray,
    frame: Frame,
    reading: Reading,
    mean_radius: float,
    wall: Literal["front", "back"],
    n_grains: int,
) -> WallProfile:
    """The two flanks of a profile: ``heights`` above the plate (m) at the bins
    ``centres`` (`bin_centres`), read as ``reading`` says; ``mean_radius`` sets what is
    too low to be a heap and where the crest is."""
    heap_height = float(heights.max()) if len(heights) else 0.0
    _refuse_no_heap(heights, heap_height, mean_radius, wall)
    # Each flank runs from its plate edge inward to where the profile first reaches the
    # top of the band: what lies beyond (a flat top, the dips of a rough crest) is not
    # part of that slope, and the crest need not be at x = 0.
    top = np.flatnonzero(heights >= reading.band[1] * heap_height)
    first, last = int(top[0]), int(top[-1])
    crest = np.flatnonzero(heights >= heap_height - CREST_TOLERANCE_RADII * mean_radius)
    crest_first, crest_last = int(crest[0]), int(crest[-1])
    left = _fit_flank(
        centres[: first + 1],
        heights[: first + 1],
        reading.band,
        heap_height,
        rising=True,
        chord_run=centres[crest_first] - frame.plate_x_min,
        wall=wall,
        side="left",
    )
    right = _fit_flank(
        centres[last:],
        heights[last:],
        reading.band,
        heap_height,
        rising=False,
        chord_run=frame.plate_x_max - centres[crest_last],
        wall=wall,
        side="right",
    )
    return WallProfile(
        wall=wall,
        x_m=centres.tolist(),
        height_m=heights.tolist(),
        heap_height_m=heap_height,
        crest_from_m=float(centres[crest_first]),
        crest_to_m=float(centres[crest_last]),
        n_grains=n_grains,
        left=left,
        right=right,
    )


def flank_angle(profile: WallProfile, side: str, reading: Reading, frame: Frame) -> float:
    """One flank's angle (°) as ``reading`` reads it: the fit's slope, the chord, or the
    crest height over half the plate (the thesis's eq. 4.3)."""
    if reading.method == "half_plate":
        half_plate = (frame.plate_x_max - frame.plate_x_min) / 2.0
        return math.degrees(math.atan(profile.heap_height_m / half_plate))
    flank: Flank = getattr(profile, side)
    return flank.angle_deg if reading.method == "fit" else flank.chord_deg
