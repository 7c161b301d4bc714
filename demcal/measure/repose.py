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

MIN_FLANK_POINTS = 3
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
class Frame:
    """Where the plate and the two walls are, in metres."""

    plate_x_min: float
    plate_x_max: float
    plate_z: float
    y_front: float
    y_back: float

    @classmethod
    def reference(cls) -> Frame:
        """docs/flowbox.md's default frame (d = 10 mm): plate x ∈ [−0.15, 0.15] at z = 0,
        walls at y = 0 and y = 0.04."""
        return cls(plate_x_min=-0.15, plate_x_max=0.15, plate_z=0.0, y_front=0.0, y_back=0.04)


@dataclass(frozen=True)
class Reading:
    """How flank angles are read: ``fit`` over a height band; ``chord``, crest height over
    the run from the crest's edge to the plate's end; ``half_plate``, crest height over
    half the plate (the thesis's eq. 4.3 and Table 4.11: tan β = y / (x/2), which gives
    both flanks of one wall the same angle).

    ``band`` is (low, high) as fractions of the heap height; ``slab_width_m`` the depth
    of the layer against each wall whose grains make that wall's profile (centres within
    it); ``bin_width_m`` the spacing of the profile.
    """

    method: Literal["fit", "chord", "half_plate"] = "fit"
    band: tuple[float, float] = (0.15, 0.85)
    slab_width_m: float = 0.010
    bin_width_m: float = 0.005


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


def wall_profile(
    x: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    frame: Frame,
    reading: Reading,
    wall: Literal["front", "back"],
) -> WallProfile:
    """Profile and flanks of the grains whose centres lie in the slab against one wall."""
    n_bins = max(4, math.ceil((frame.plate_x_max - frame.plate_x_min) / reading.bin_width_m))
    edges = np.linspace(frame.plate_x_min, frame.plate_x_max, n_bins + 1)
    centres = (edges[:-1] + edges[1:]) / 2.0
    heights = free_surface_profile(x, z - frame.plate_z, radius, centres)
    heights = np.where(np.isfinite(heights), heights, 0.0)  # bare plate: height 0
    heap_height = float(heights.max()) if len(heights) else 0.0
    mean_radius = float(np.mean(radius)) if len(radius) else 0.0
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
        n_grains=len(x),
        left=left,
        right=right,
    )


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
    front = on_plate & (y <= frame.y_front + reading.slab_width_m)
    back = on_plate & (y >= frame.y_back - reading.slab_width_m)
    walls: tuple[tuple[Literal["front", "back"], np.ndarray], ...] = (
        ("front", front),
        ("back", back),
    )
    profiles: dict[str, WallProfile] = {
        name: wall_profile(x[mask], z[mask], radius[mask], frame, reading, name)
        for name, mask in walls
    }

    half_plate = (frame.plate_x_max - frame.plate_x_min) / 2.0

    def angle(profile: WallProfile, side: str) -> float:
        if reading.method == "half_plate":
            return math.degrees(math.atan(profile.heap_height_m / half_plate))
        flank: Flank = getattr(profile, side)
        return flank.angle_deg if reading.method == "fit" else flank.chord_deg

    lf = angle(profiles["front"], "left")
    lb = angle(profiles["back"], "left")
    rf = angle(profiles["front"], "right")
    rb = angle(profiles["back"], "right")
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
    if reading.method != "fit":
        return reading.method
    return f"fit {reading.band[0]:g}-{reading.band[1]:g}"
