"""Synthetic heaps of known slopes, for testing the measurement without LIGGGHTS."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from demcal.measure.repose import Frame

D = 0.010
R = D / 2
FRAME = Frame.reference()  # plate x ∈ [−0.15, 0.15], walls y = 0 and 0.04

Surface = Callable[[np.ndarray], np.ndarray]


def heap_surface(
    crest_x: float,
    height: float,
    left_deg: float,
    right_deg: float,
    flat_top: float | None = None,
    shoulder: float = 0.0,
) -> Surface:
    """Free-surface height above the plate: two straight flanks meeting at the crest."""

    def surface(x: np.ndarray) -> np.ndarray:
        left = height - math.tan(math.radians(left_deg)) * (crest_x - x)
        right = height - math.tan(math.radians(right_deg)) * (x - crest_x)
        h = np.where(x < crest_x, left, right)
        if flat_top is not None:
            h = np.minimum(h, flat_top)
        return np.maximum(h, shoulder)

    return surface


def grains_under(
    surface: Surface, y: float, rng: np.random.Generator, frame: Frame = FRAME
) -> np.ndarray:
    """Grains (x, y, z, r) whose upper envelope is ``surface`` (above the plate).

    Surface grains sit with their tops on the surface every quarter diameter (jittered
    by ±0.05 r); bulk grains fill the heap below them.
    """
    xs = np.arange(frame.plate_x_min + R, frame.plate_x_max - R + 1e-9, D / 4)
    tops = surface(xs)
    keep = tops >= D
    xs, tops = xs[keep], tops[keep]
    z_surface = frame.plate_z + tops - R + rng.uniform(-0.05, 0.05, xs.size) * R
    rows = [np.column_stack([xs, np.full(xs.size, y), z_surface, np.full(xs.size, R)])]
    for x, top in zip(xs[::4], tops[::4], strict=False):
        zs = np.arange(frame.plate_z + R, frame.plate_z + top - 2 * R, D)
        rows.append(
            np.column_stack([np.full(zs.size, x), np.full(zs.size, y), zs, np.full(zs.size, R)])
        )
    return np.vstack(rows)


def two_wall_heap(
    front: Surface, back: Surface, seed: int = 0, middle: Surface | None = None
) -> np.ndarray:
    """A heap with its own surface at each wall (and, optionally, in the middle)."""
    rng = np.random.default_rng(seed)
    parts = [grains_under(front, FRAME.y_front + R, rng), grains_under(back, FRAME.y_back - R, rng)]
    if middle is not None:
        parts.append(grains_under(middle, (FRAME.y_front + FRAME.y_back) / 2, rng))
    return np.vstack(parts)


def noisy_surface_grains(
    surface: Surface, rng: np.random.Generator, sigma_m: float, frame: Frame = FRAME
) -> np.ndarray:
    """Surface grains along both walls with their heights scattered by a normal noise of
    ``sigma_m``: a heap of known slope and known roughness."""
    rows = []
    for y in (frame.y_front + R, frame.y_back - R):
        xs = np.arange(frame.plate_x_min + R, frame.plate_x_max - R + 1e-9, D / 4)
        tops = surface(xs)
        keep = tops >= D
        xs, tops = xs[keep], tops[keep]
        z = frame.plate_z + tops - R + rng.normal(0.0, sigma_m, xs.size)
        rows.append(np.column_stack([xs, np.full(xs.size, y), z, np.full(xs.size, R)]))
    return np.vstack(rows)
