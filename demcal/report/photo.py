"""demcal's own photo of a run (`demcal render --photo`): the heap as a camera square to
the transparent front wall sees it (docs/photos.md), every grain over the box's depth
projected onto the wall's plane, grains dark on a light background (or light on dark),
the plate as a grey bar under its top. The plate ends it used are returned and kept in
the PNG's text (``demcal:plate_ends``), so `demcal measure PHOTO --plate-ends …` reads
it as a lab photo."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from demcal.core.atomic import write_through_temporary
from demcal.core.errors import ReadError
from demcal.measure.dump import read_final_snapshot
from demcal.measure.measurement import frame_of, spheres
from demcal.measure.photo import Background, PlateEnds
from demcal.measure.ruler import Frame
from demcal.run.rundir import FINAL_DUMP, RunDir
from demcal.scene.plan import plan_scene

PIXELS_PER_GRAIN = 16.0  # the default scale: a grain 16 pixels across
MARGIN_PLATES = 0.12  # room around the heap and the plate, in plate lengths
SUPERSAMPLE = 2  # drawn at twice the size and scaled down: smooth edges, like a lens
SHADES = {"light": (0.92, 0.22, 0.55), "dark": (0.08, 0.80, 0.45)}  # background, grain, plate


def draw_photo(
    x: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    frame: Frame,
    pixels_per_m: float,
    background: Background = "light",
    seed: int = 0,
) -> tuple[np.ndarray, PlateEnds]:
    """The grey image (0–1) of spheres at (x, z) with ``radius`` (m) seen along y, and
    the plate's two top ends in it (pixels)."""
    from PIL import Image, ImageDraw

    length = frame.plate_x_max - frame.plate_x_min
    margin = MARGIN_PLATES * length
    x0 = frame.plate_x_min - margin
    top = max(float(np.max(z + radius)) if len(z) else frame.plate_z, frame.plate_z) + margin
    bottom = frame.plate_z - margin
    scale = pixels_per_m * SUPERSAMPLE
    size = (math.ceil((length + 2 * margin) * scale), math.ceil((top - bottom) * scale))
    back, grain, plate = SHADES[background]
    image = Image.new("L", size, round(255 * back))
    draw = ImageDraw.Draw(image)
    shade = np.random.default_rng(seed).uniform(-0.06, 0.06, len(x))  # grains differ a little
    for xi, zi, ri, si in zip(x, z, radius, shade, strict=True):
        cx, cy, r = (xi - x0) * scale, (top - zi) * scale, ri * scale
        draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=round(255 * (grain + si)))
    plate_y = (top - frame.plate_z) * scale
    left, right = margin * scale, (margin + length) * scale
    draw.rectangle((left, plate_y, right, plate_y + 0.02 * length * scale), fill=round(255 * plate))
    shown = image.resize((size[0] // SUPERSAMPLE, size[1] // SUPERSAMPLE), Image.Resampling.LANCZOS)
    ends = PlateEnds(
        left / SUPERSAMPLE, plate_y / SUPERSAMPLE, right / SUPERSAMPLE, plate_y / SUPERSAMPLE
    )
    return np.asarray(shown, dtype=float) / 255.0, ends


def write_photo(path: Path, grey: np.ndarray, ends: PlateEnds) -> Path:
    """The image as an 8-bit PNG, its plate ends in its text, written atomically."""
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    info.add_text("demcal:plate_ends", plate_ends_text(ends))
    image = Image.fromarray(np.clip(np.round(grey * 255), 0, 255).astype(np.uint8), mode="L")
    return write_through_temporary(path, lambda tmp: image.save(tmp, format="PNG", pnginfo=info))


def plate_ends_text(ends: PlateEnds) -> str:
    """``X1,Y1,X2,Y2`` as `demcal measure --plate-ends` takes it."""
    return ",".join(f"{v:.1f}" for v in (ends.x1, ends.y1, ends.x2, ends.y2))


def render_photo(
    run_dir: Path,
    out: Path | None = None,
    background: Background = "light",
    pixels_per_grain: float = PIXELS_PER_GRAIN,
) -> tuple[Path, PlateEnds]:
    """RUN_DIR/photo.png (or ``out``): the run's final heap as a camera through the
    wall sees it, at ``pixels_per_grain`` pixels a grain diameter; its plate ends."""
    folder = RunDir(run_dir)
    result = folder.load()
    if not folder.final_dump.exists():
        raise ReadError(f"{folder.path}: no final state to draw ({FINAL_DUMP} is missing)")
    scene = plan_scene(result.case)
    x, _y, z, radius = spheres(read_final_snapshot(folder.final_dump))
    pixels_per_m = pixels_per_grain / result.case.particles.diameter_m
    grey, ends = draw_photo(x, z, radius, frame_of(scene), pixels_per_m, background)
    return write_photo(out or folder.path / "photo.png", grey, ends), ends
