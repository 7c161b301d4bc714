"""The heap's outline in a photo (`demcal.measure.photo`): grains told from the
background by Otsu's threshold on the smoothed grey levels (the background's side found
from the image's top rows, or given), specks opened away and grains closed into one
body, the connected region that stands on the plate kept, and its top edge over each
pixel along the plate, in metres (scikit-image)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from demcal.core.errors import MeasureError
from demcal.measure.photo import (
    MIN_PIXELS_PER_GRAIN,
    Background,
    PhotoOutline,
    PlateEnds,
    check_plate_ends,
)

TOP_ROWS = 0.05  # the share of the image's rows that shows background, above any heap
ON_PLATE_PX = 3  # a region stands on the plate when it reaches this close above it


def foreground(grey: np.ndarray, background: Background | None) -> tuple[np.ndarray, Background]:
    """The grains' mask and the background's side (found when not given: the side the
    image's top rows fall on)."""
    from skimage.filters import gaussian, threshold_otsu

    smooth = gaussian(grey, sigma=1.0)
    threshold = float(threshold_otsu(smooth))
    if background is None:
        top = smooth[: max(1, round(TOP_ROWS * len(smooth)))]
        background = "light" if float(np.median(top)) > threshold else "dark"
    mask = smooth < threshold if background == "light" else smooth > threshold
    return mask, background


def heap_region(mask: np.ndarray, ends: PlateEnds, grain_px: float, path: Path) -> np.ndarray:
    """The one connected region that stands on the plate: specks shorter than a third of
    a grain opened away, grains closed into a body, the region with most pixels just
    above the plate between its ends (MeasureError when none stands there)."""
    from skimage.measure import label
    from skimage.morphology import closing, disk, opening

    cleaned = opening(mask, disk(max(1, round(grain_px / 6))))
    cleaned = closing(cleaned, disk(max(1, round(grain_px / 4))))
    labels = label(cleaned, connectivity=2)
    along, above = plate_coordinates(mask.shape, ends)
    band = (along >= 0) & (along <= ends.length_px) & (above >= 0) & (above <= ON_PLATE_PX)
    counts = np.bincount(labels[band], minlength=int(labels.max()) + 1)
    counts[0] = 0  # the background
    if counts.max() == 0:
        raise MeasureError(
            f"{path}: no heap found on the plate: no grains stand just above the line "
            "between the plate ends (check the plate ends, or --background)"
        )
    return np.asarray(labels == int(counts.argmax()))


def plate_coordinates(shape: tuple[int, ...], ends: PlateEnds) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's distance along the plate from its left end and above it (pixels)."""
    rows, cols = np.indices(shape[:2], dtype=float)
    t = math.radians(ends.tilt_deg)
    dx, dy = cols - ends.x1, rows - ends.y1
    along = dx * math.cos(t) + dy * math.sin(t)
    above = dx * math.sin(t) - dy * math.cos(t)  # up in the photo is −y
    return along, above


def image_coordinates(
    ends: PlateEnds, along: np.ndarray, above: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Image pixels (x, y) of points ``along`` the plate from its left end and ``above``
    it (pixels): the inverse of `plate_coordinates`."""
    t = math.radians(ends.tilt_deg)
    return (
        ends.x1 + along * math.cos(t) + above * math.sin(t),
        ends.y1 + along * math.sin(t) - above * math.cos(t),
    )


def photo_outline(
    grey: np.ndarray,
    ends: PlateEnds,
    plate_length_m: float,
    grain_diameter_m: float,
    path: Path,
    background: Background | None = None,
) -> PhotoOutline:
    """The heap's top edge between the plate ends, in metres (MeasureError: ends outside
    the image or too close, a plate far from level, grains too coarse, no heap, a heap
    the photo cuts off)."""
    check_plate_ends(ends, grey.shape, path)
    pixels_per_m = ends.length_px / plate_length_m
    grain_px = grain_diameter_m * pixels_per_m
    if grain_px < MIN_PIXELS_PER_GRAIN - 1e-9:  # 3 pixels a grain, not 2.999…
        raise MeasureError(
            f"{path}: a grain is {grain_px:.1f} pixels across at this scale ({pixels_per_m:.0f} "
            f"pixels per metre): too coarse, at least {MIN_PIXELS_PER_GRAIN:g} are needed"
        )
    mask, side = foreground(grey, background)
    heap = heap_region(mask, ends, grain_px, path)
    along, above = plate_coordinates(grey.shape, ends)
    standing = heap & (above > 0)
    rows, cols = np.nonzero(standing)
    if not rows.size:
        raise MeasureError(f"{path}: no heap found on the plate: nothing stands above it")
    width = grey.shape[1]
    if rows.min() == 0 or cols.min() == 0 or cols.max() == width - 1:
        raise MeasureError(
            f"{path}: the heap touches the image's top or side: the photo cuts it off; "
            "frame the whole heap with a margin"
        )
    n = math.ceil(ends.length_px)
    top = np.zeros(n)
    column = np.clip(along[rows, cols].astype(int), 0, n - 1)
    inside = (along[rows, cols] >= 0) & (along[rows, cols] <= ends.length_px)
    np.maximum.at(top, column[inside], above[rows, cols][inside])
    u = np.arange(n) + 0.5
    edge_x, edge_y = image_coordinates(ends, u, top)
    return PhotoOutline(
        along_m=u / pixels_per_m,
        height_m=top / pixels_per_m,
        pixels_per_m=pixels_per_m,
        pixels_per_grain=grain_px,
        tilt_deg=ends.tilt_deg,
        background=side,
        outline_px=np.column_stack((edge_x, edge_y)),
    )
