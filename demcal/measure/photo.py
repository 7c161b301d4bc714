"""A photo of a heap through the flow box's front or back wall, read as an outline
(docs/photos.md): the grains segmented from the background (Otsu's threshold,
scikit-image), the connected region that stands on the plate kept (not the piles in the
bins below), its top edge taken between the plate's two ends, and scale and tilt
corrected from those ends, in metres along and above the plate. The outline is then
read by the dump's own code (`demcal.measure.outline`).

Image coordinates are pixels as any viewer shows them: origin at the top-left, x to
the right, y down. The camera is taken as square to the wall and far from it (an
orthographic view): the scale is the same over the plate.
"""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from demcal.core.errors import MeasureError, ReadError
from demcal.core.inputs import read_bytes
from demcal.core.numbers import parse_number

PHOTO_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff")
MAX_PHOTO_BYTES = 200_000_000
MAX_TILT_DEG = 15.0  # a plate further from horizontal is a camera that was not level
MIN_PIXELS_PER_GRAIN = 3.0  # coarser, a grain is no longer a grain in the outline
MIN_PLATE_PIXELS = 20
Background = Literal["dark", "light"]


@dataclass(frozen=True)
class PlateEnds:
    """The plate's two top ends in the image (pixels), left then right."""

    x1: float
    y1: float
    x2: float
    y2: float

    @classmethod
    def parse(cls, text: str) -> PlateEnds:
        """``X1,Y1,X2,Y2`` (ValueError with the one line a user reads)."""
        values = [parse_number(part.strip()) for part in text.split(",")]
        if len(values) != 4:
            raise ValueError(f"{text!r}: give the plate's two ends as X1,Y1,X2,Y2 (pixels)")
        ends = cls(*values)
        if ends.x2 < ends.x1:  # the left end first, whichever way the user gave them
            ends = cls(ends.x2, ends.y2, ends.x1, ends.y1)
        return ends

    @property
    def length_px(self) -> float:
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)

    @property
    def tilt_deg(self) -> float:
        """The plate's angle below the image's horizontal (°; y points down)."""
        return math.degrees(math.atan2(self.y2 - self.y1, self.x2 - self.x1))


@dataclass(frozen=True)
class PhotoOutline:
    """The heap's top edge in metres: ``along_m`` from the plate's left end, ``height_m``
    above the plate; the scale and tilt the plate ends gave, the background found, and
    the outline in image pixels (for the overlay)."""

    along_m: np.ndarray
    height_m: np.ndarray
    pixels_per_m: float
    pixels_per_grain: float
    tilt_deg: float
    background: Background
    outline_px: np.ndarray  # (n, 2): image x, y of the top edge


def load_photo(path: Path) -> np.ndarray:
    """The photo as grey levels in [0, 1] (ReadError: not an image, truncated, empty,
    beyond Pillow's decompression-bomb limit)."""
    from PIL import Image, UnidentifiedImageError

    data = read_bytes(path, "photo", MAX_PHOTO_BYTES)
    try:
        with warnings.catch_warnings():
            # Pillow warns past MAX_IMAGE_PIXELS and raises past twice that: both refused
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data)) as image:
                image.load()
                grey = image.convert("L")
    except (Image.DecompressionBombWarning, Image.DecompressionBombError):
        raise ReadError(
            f"{path}: more pixels than Pillow's decompression-bomb limit "
            f"({Image.MAX_IMAGE_PIXELS:,}); scale the photo down"
        ) from None
    except UnidentifiedImageError:
        raise ReadError(f"{path}: not an image demcal can read (PNG, JPEG or TIFF)") from None
    except (OSError, ValueError, SyntaxError) as err:
        raise ReadError(f"{path}: a damaged or truncated image ({err})") from None
    if grey.width == 0 or grey.height == 0:
        raise ReadError(f"{path}: the image has no pixels ({grey.width} × {grey.height})")
    return np.asarray(grey, dtype=float) / 255.0


def check_plate_ends(ends: PlateEnds, shape: tuple[int, int], path: Path) -> None:
    """MeasureError unless both ends lie in the image, apart, and the plate is near level."""
    height, width = shape
    for x, y in ((ends.x1, ends.y1), (ends.x2, ends.y2)):
        if not (0 <= x < width and 0 <= y < height):
            raise MeasureError(
                f"{path}: plate end ({x:g}, {y:g}) lies outside the {width} × {height} image "
                "(pixels: origin top-left, x right, y down)"
            )
    if ends.length_px < MIN_PLATE_PIXELS:
        raise MeasureError(
            f"{path}: the plate ends are {ends.length_px:.0f} pixels apart; mark the plate's "
            f"two ends (at least {MIN_PLATE_PIXELS} pixels apart)"
        )
    if abs(ends.tilt_deg) > MAX_TILT_DEG:
        raise MeasureError(
            f"{path}: the plate is {ends.tilt_deg:+.1f}° from horizontal (more than "
            f"{MAX_TILT_DEG:g}°): level the camera, or check the plate ends"
        )
