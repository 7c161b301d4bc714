"""What `demcal measure` reads, by what it is: a LIGGGHTS dump (the four sides, or the
outline view), a photo of a heap or a measured profile (an outline), each with the frame,
grain and reading of its case (or the reference's) and the options given."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from demcal.case import Case
from demcal.core.errors import UsageError
from demcal.measure.bodies import body_ids
from demcal.measure.dump import read_final_snapshot
from demcal.measure.lab_heap import (
    PhotoReading,
    is_photo,
    measure_photo,
    measure_profile,
    plate_frame,
)
from demcal.measure.measurement import bodies, check_fits, frame_of, reading_of, spheres
from demcal.measure.outline import OutlineReading
from demcal.measure.photo import Background, PlateEnds
from demcal.measure.repose import ReposeResult, measure_heap
from demcal.measure.ruler import Frame, Reading
from demcal.scene.plan import plan_scene

REFERENCE_DIAMETER_M = 0.010  # the reference frame's grain (docs/flowbox.md)
METHODS, VIEWS, BACKGROUNDS = (
    ("fit", "chord", "half_plate"),
    ("walls", "outline"),
    ("dark", "light"),
)


@dataclass(frozen=True)
class Ruler:
    """The frame, the reading and the grain diameter (m) a heap is read with."""

    frame: Frame
    reading: Reading
    grain_diameter_m: float


def ruler_of(
    case: Case | None,
    method: str | None = None,
    band: tuple[float, float] | None = None,
    view: str | None = None,
) -> Ruler:
    """The case's ruler (or the reference's), with the options given (UsageError names a
    method or view that is none)."""
    if method is not None and method not in METHODS:
        raise UsageError(f"--reading {method!r}: choose fit, chord or half_plate")
    if view is not None and view not in VIEWS:
        raise UsageError(f"--view {view!r}: choose walls or outline")
    if case is not None:
        frame, reading = frame_of(plan_scene(case)), reading_of(case)
        diameter = case.particles.diameter_m
    else:
        frame, reading, diameter = Frame.reference(), Reading(), REFERENCE_DIAMETER_M
    changes: dict[str, Any] = {"method": method, "band": band, "view": view}
    reading = dataclasses.replace(reading, **{k: v for k, v in changes.items() if v is not None})
    return Ruler(frame, reading, diameter)


def is_lab_heap(path: Path) -> bool:
    """A photo or a profile CSV (else a dump)."""
    return is_photo(path) or path.suffix.lower() == ".csv"


def measure_dump_file(path: Path, case: Case | None, ruler: Ruler) -> ReposeResult:
    """The heap of a dump: with its case, its grains checked against the case's."""
    snapshot = read_final_snapshot(path)
    if case is not None:
        scene = plan_scene(case)
        check_fits(snapshot, scene, str(path))
        body = bodies(snapshot, scene, str(path))
    else:
        # clumps are told by their body ids, checked: the count on the plate counts grains
        body = body_ids(snapshot, None, str(path))
    return measure_heap(*spheres(snapshot), ruler.frame, ruler.reading, body)


def measure_lab_heap(
    path: Path,
    ruler: Ruler,
    plate_ends: PlateEnds | None = None,
    plate_length_m: float | None = None,
    background: str | None = None,
) -> tuple[OutlineReading | PhotoReading, Frame]:
    """A photo's or a profile's outline, read in the outline view whatever the case's
    (a photo sees an outline); the plate's frame it was read on."""
    frame = plate_frame(ruler.frame, plate_length_m)
    outline = dataclasses.replace(ruler.reading, view="outline")
    if not is_photo(path):
        return measure_profile(path, frame, outline, ruler.grain_diameter_m), frame
    if plate_ends is None:
        raise UsageError("--plate-ends X1,Y1,X2,Y2 is needed to read a photo (pixels)")
    sides: dict[str | None, Background | None] = {None: None, "dark": "dark", "light": "light"}
    if background not in sides:
        raise UsageError(f"--background {background!r}: choose dark or light")
    side = sides[background]
    read = measure_photo(path, plate_ends, frame, outline, ruler.grain_diameter_m, side)
    return read, frame
