"""A run's final state measured as its case reads it: the frame, the reading, and the
comparison readings every result carries (docs/flowbox.md, 'The reading changes the number').
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from demcal.case import Case
from demcal.core.errors import MeasureError
from demcal.measure.bed import BedNumbers, Container, Grains, measure_bed
from demcal.measure.bodies import body_ids
from demcal.measure.dump import Snapshot, read_final_snapshot
from demcal.measure.readings import ReadingAngles, compare_readings
from demcal.measure.repose import (
    Frame,
    Reading,
    ReposeResult,
    measure_heap,
    reading_name,
)
from demcal.scene.plan import Scene

# Fit bands every result also reads, beside the case's own reading and the two chords:
# the default, one above the shoulder of 1–2 grains along the plate edges, and the
# flank's upper part (a line drawn along the steep top of a flank, below its crest).
COMPARISON_BANDS = ((0.15, 0.85), (0.3, 0.85), (0.5, 0.9))


def frame_of(scene: Scene) -> Frame:
    """The measurement frame of a planned scene."""
    b = scene.box
    return Frame(
        plate_x_min=b.plate_x_min,
        plate_x_max=b.plate_x_max,
        plate_z=b.plate_z,
        y_front=b.y_front,
        y_back=b.y_back,
    )


def reading_of(case: Case) -> Reading:
    """The flank reading a case asks for, in metres."""
    d = case.particles.diameter_m
    return Reading(
        method=case.measure.method,
        band=case.measure.band,
        slab_width_m=case.measure.slab_width_d * d,
        bin_width_m=case.measure.bin_width_d * d,
        view=case.measure.view,
    )


def comparison_readings(case: Case) -> list[Reading]:
    """The case's own reading first, then the others every result carries for
    comparison: fits over COMPARISON_BANDS, the chord and the half-plate chord."""
    own = reading_of(case)
    readings = [own, *(replace(own, method="fit", band=b) for b in COMPARISON_BANDS)]
    readings += [replace(own, method="chord"), replace(own, method="half_plate")]
    unique: dict[str, Reading] = {}
    for reading in readings:
        unique.setdefault(reading_name(reading), reading)
    return list(unique.values())


def spheres(snapshot: Snapshot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """x, y, z and radius of every sphere of a snapshot."""
    x, y, z, r = (snapshot.column(name) for name in ("x", "y", "z", "radius"))
    return x, y, z, r


def bodies(snapshot: Snapshot, scene: Scene, source: str = "dump") -> np.ndarray | None:
    """The clump each sphere belongs to (None for single spheres), its ids checked
    against the scene's shape (demcal.measure.bodies)."""
    per_body = scene.grain.n_spheres if scene.grain.multisphere else 1
    return body_ids(snapshot, per_body, source)


def check_fits(snapshot: Snapshot, scene: Scene, source: str) -> None:
    """MeasureError unless every sphere of the snapshot lies in the scene's box (within
    one diameter): a dump of another box would be measured in the wrong frame."""
    x, y, z, _ = spheres(snapshot)
    b, d = scene.box, scene.diameter_m
    outside = (
        (x < b.x_min - d)
        | (x > b.x_max + d)
        | (y < b.y_front - d)
        | (y > b.y_back + d)
        | (z < b.catch_z - d)
        | (z > b.z_top + d)
    )
    if outside.any():
        raise MeasureError(
            f"{source}: {int(outside.sum())} of {len(x)} spheres lie outside this case's box "
            f"(x {b.x_min:g} to {b.x_max:g} m, y {b.y_front:g} to {b.y_back:g} m, z "
            f"{b.catch_z:g} to {b.z_top:g} m): the dump is of another box; pass its own --case"
        )


@dataclass(frozen=True)
class Measurement:
    """The heap in the case's reading, every comparison reading of it by name, and the
    run's other numbers (None when only a final state was measured)."""

    snapshot: Snapshot
    heap: ReposeResult
    readings: dict[str, ReadingAngles]
    bed: BedNumbers | None = None


def container_of(scene: Scene) -> Container:
    """Where a planned scene's bed lies, for `demcal.measure.bed`."""
    b = scene.box
    return Container(frame_of(scene), b.x_min, b.x_max, scene.diameter_m)


def grains_of(snapshot: Snapshot, scene: Scene) -> Grains:
    """The spheres of a snapshot, with their clumps."""
    return Grains(*spheres(snapshot), body=bodies(snapshot, scene))


def measure_snapshot(
    snapshot: Snapshot, case: Case, scene: Scene, settled: Snapshot | None = None
) -> Measurement:
    """Measure a final state as ``case`` reads it (MeasureError if there is no heap);
    with the ``settled`` bed, the run's other numbers too."""
    frame, grains, body = frame_of(scene), spheres(snapshot), bodies(snapshot, scene)
    heap = measure_heap(*grains, frame, reading_of(case), body)
    others = compare_readings(*grains, frame, comparison_readings(case), body)
    bed = None
    if settled is not None:
        bed = measure_bed(
            grains_of(settled, scene),
            grains_of(snapshot, scene),
            container_of(scene),
            scene.grain.volume_m3,
            scene.density_kg_m3,
        )
    return Measurement(snapshot=snapshot, heap=heap, readings=others, bed=bed)


def measure_dump(
    path: Path, case: Case, scene: Scene, settled_path: Path | None = None
) -> Measurement:
    """Read a final dump (and the settled bed's, when given) and measure them
    (DumpError, MeasureError)."""
    settled = read_final_snapshot(settled_path) if settled_path is not None else None
    return measure_snapshot(read_final_snapshot(path), case, scene, settled)
