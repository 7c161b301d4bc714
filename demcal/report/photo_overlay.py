"""What `demcal measure PHOTO --plot` draws: the photo, the plate between the ends it
was given, the heap's outline found in it, and the two flank lines of its reading
(the fit over the points it kept, or the chord), each with its angle; and for a
measured profile, the profile and its lines (`plot_outline`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demcal.core.figures import pyplot, save_figure
from demcal.measure.lab_heap import PhotoReading
from demcal.measure.outline import OutlineReading
from demcal.measure.photo import PlateEnds, load_photo
from demcal.measure.photo_segment import image_coordinates
from demcal.measure.ruler import Frame
from demcal.report.render import flank_line

COLOURS = {"left": "tab:blue", "right": "tab:orange"}


def to_pixels(
    points_m: list[tuple[float, float]], frame: Frame, ends: PlateEnds, pixels_per_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) in the frame (m) as image pixels, through the plate ends' scale and tilt."""
    along = (np.array([p[0] for p in points_m]) - frame.plate_x_min) * pixels_per_m
    above = (np.array([p[1] for p in points_m]) - frame.plate_z) * pixels_per_m
    return image_coordinates(ends, along, above)


def plot_overlay(
    photo_path: Path, photo: PhotoReading, ends: PlateEnds, frame: Frame, path: Path
) -> Path:
    """The photo with its plate, outline and flank lines drawn over it."""
    plt = pyplot()
    grey = load_photo(photo_path)
    height, width = grey.shape
    fig, ax = plt.subplots(figsize=(8, 8 * height / width + 0.6), dpi=110)
    ax.imshow(grey, cmap="gray", vmin=0, vmax=1)
    ax.plot([ends.x1, ends.x2], [ends.y1, ends.y2], color="tab:green", lw=2, label="plate")
    edge = photo.outline.outline_px
    ax.plot(edge[:, 0], edge[:, 1], color="yellow", lw=1, label="outline")
    read = photo.reading
    for side in ("left", "right"):
        line = flank_line(read.reading, read.profile, side, frame.plate_z, *_ends(frame))
        xs, ys = to_pixels(line, frame, ends, photo.outline.pixels_per_m)
        angle = getattr(read, f"beta_{side}")
        ax.plot(xs, ys, color=COLOURS[side], lw=2, label=f"{side} {angle:.1f}°")
    ax.set_title(f"{photo_path.name}: β = {read.beta:.1f}° ({read.reading.method})", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_axis_off()
    fig.tight_layout()
    return save_figure(fig, path)


def plot_outline(read: OutlineReading, path: Path, title: str, frame: Frame) -> Path:
    """A measured profile with the two flank lines of its reading."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.2), dpi=110)
    profile = read.profile
    ax.step(np.array(profile.x_m) * 1e3, np.array(profile.height_m) * 1e3, where="mid",
            color="0.5", lw=1, label="profile")  # fmt: skip
    for side in ("left", "right"):
        line = flank_line(read.reading, profile, side, 0.0, *_ends(frame))
        ax.plot(*(np.array(v) * 1e3 for v in zip(*line, strict=True)), color=COLOURS[side], lw=2,
                label=f"{side} {getattr(read, f'beta_{side}'):.1f}°")  # fmt: skip
    ax.set_xlabel("x along the plate (mm)")
    ax.set_ylabel("height (mm)")
    ax.set_title(f"{title}: β = {read.beta:.1f}° ({read.reading.method})", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def _ends(frame: Frame) -> tuple[float, float]:
    return frame.plate_x_min, frame.plate_x_max
