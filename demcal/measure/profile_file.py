"""A measured heap profile (a laser line, ruler readings) from a CSV file: two columns,
x along the plate from its left end and z the height above the plate, each header
naming its unit (``x_mm,z_mm``, ``x (m),z (m)``, ``x [mm]``). The outline it gives is
read like a photo's (`demcal.measure.outline`)."""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from demcal.core.errors import ReadError
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.numbers import parse_number
from demcal.measure.outline import MIN_OUTLINE_POINTS

UNITS = {"m": 1.0, "mm": 1e-3}
HEADER = re.compile(r"^\s*([xz])\s*(?:[_/ ]\s*|\(\s*|\[\s*)(mm|m)\s*[)\]]?\s*$", re.IGNORECASE)


def _column(name: str, path: Path) -> tuple[str, float]:
    found = HEADER.match(name)
    if found is None:
        raise ReadError(
            f"{path}: column {name.strip()[:40]!r} does not name x or z with a unit; write the "
            "header as x_mm,z_mm (or x_m,z_m, x (mm), z [m])"
        )
    return found.group(1).lower(), UNITS[found.group(2).lower()]


def read_profile_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(x along the plate from its left end, z above the plate), in metres (ReadError
    naming the file and the row for anything else)."""
    rows = list(csv.reader(io.StringIO(read_text(path, "profile", MAX_TABLE_BYTES))))
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise ReadError(f"{path}: empty; a profile has a header x_mm,z_mm and one row a point")
    columns = [_column(name, path) for name in rows[0]]
    axes = [axis for axis, _ in columns]
    if sorted(axes) != ["x", "z"]:
        raise ReadError(f"{path}: the header must name x and z once each, got {rows[0][:4]}")
    values: dict[str, list[float]] = {"x": [], "z": []}
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != 2:
            raise ReadError(f"{path}: row {number} has {len(row)} values; a point has x and z")
        for (axis, scale), text in zip(columns, row, strict=True):
            try:
                value = parse_number(text.strip())  # the command line's one grammar
            except ValueError as err:
                raise ReadError(f"{path}: row {number}, {axis}: {err}") from None
            values[axis].append(value * scale)
    if len(values["x"]) < MIN_OUTLINE_POINTS:
        raise ReadError(
            f"{path}: {len(values['x'])} points; a profile needs at least {MIN_OUTLINE_POINTS} "
            "to give two slopes"
        )
    return np.array(values["x"]), np.array(values["z"])
