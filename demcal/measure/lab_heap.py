"""A lab's heap read by the simulation's ruler: a photo through the front or back wall
(`demcal.measure.photo`, `demcal.measure.photo_segment`) or a measured profile
(`demcal.measure.profile_file`), each an outline in metres handed to the reading code a
dump uses (`demcal.measure.outline`), on a plate of the given length."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from demcal.measure.outline import OutlineReading, read_outline
from demcal.measure.photo import PHOTO_SUFFIXES, Background, PhotoOutline, PlateEnds, load_photo
from demcal.measure.photo_segment import photo_outline
from demcal.measure.profile_file import read_profile_csv
from demcal.measure.ruler import Frame, Reading


def plate_frame(frame: Frame, plate_length_m: float | None) -> Frame:
    """``frame`` with its plate ``plate_length_m`` long about the same centre (as it is,
    when None)."""
    if plate_length_m is None:
        return frame
    middle = (frame.plate_x_min + frame.plate_x_max) / 2.0
    half = plate_length_m / 2.0
    return Frame(middle - half, middle + half, frame.plate_z, frame.y_front, frame.y_back)


def is_photo(path: Path) -> bool:
    return path.suffix.lower() in PHOTO_SUFFIXES


@dataclass(frozen=True)
class PhotoReading:
    """A photo's outline (scale, tilt, background) and its reading."""

    outline: PhotoOutline
    reading: OutlineReading

    def summary(self) -> dict[str, object]:
        """The keys of a dump's measurement, and the photo's scale and tilt."""
        o = self.outline
        return {
            **self.reading.summary(),
            "pixels_per_m": o.pixels_per_m,
            "pixels_per_grain": o.pixels_per_grain,
            "tilt_deg": o.tilt_deg,
            "background": o.background,
        }


def measure_photo(
    path: Path,
    ends: PlateEnds,
    frame: Frame,
    reading: Reading,
    grain_diameter_m: float,
    background: Background | None = None,
) -> PhotoReading:
    """β of the heap in a photo whose plate ends are ``ends`` (pixels), on ``frame``'s
    plate (ReadError, MeasureError: one line each)."""
    grey = load_photo(path)
    length = frame.plate_x_max - frame.plate_x_min
    outline = photo_outline(grey, ends, length, grain_diameter_m, path, background)
    read = read_outline(
        frame.plate_x_min + outline.along_m, outline.height_m, frame, reading, grain_diameter_m
    )
    return PhotoReading(outline, read)


def measure_profile(
    path: Path, frame: Frame, reading: Reading, grain_diameter_m: float
) -> OutlineReading:
    """β of a measured profile (x from the plate's left end, z above the plate)."""
    along, height = read_profile_csv(path)
    return read_outline(frame.plate_x_min + along, height, frame, reading, grain_diameter_m)
