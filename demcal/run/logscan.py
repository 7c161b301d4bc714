"""Read what a LIGGGHTS run said: ERROR and WARNING lines, thermo rows, demcal markers.

The deck prints ``DEMCAL ...`` markers (templates/stages.j2); this module turns a
log's text into a `LogScan` and has no opinion on what the run's status is.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from demcal.measure.shear import ShearSample

_VERSION = re.compile(r"^LIGGGHTS \(Version (?P<version>[^,)]+)")
_TIMESTEP_WARNING = re.compile(
    r"WARNING: time-step is\s+(?P<percent>[0-9.eE+-]+|nan|inf)\s*% of (?P<kind>rayleigh|hertz) time"
)
_INSERTED = re.compile(r"^DEMCAL inserted (?P<n>\d+) of (?P<of>\d+)")
_CHECK = re.compile(
    r"^DEMCAL check time=(?P<time>\S+) ke_grain=(?P<ke>\S+) plate=(?P<plate>\d+) "
    r"grains=(?P<grains>\d+) quiet=(?P<quiet>\d+)"
)
_END = re.compile(r"^DEMCAL (?P<kind>at_rest|not_settled) time=(?P<time>\S+)")
_ESCAPED = re.compile(r"^DEMCAL escaped (?P<n>-?\d+)")
_SHEAR = re.compile(
    r"^DEMCAL shear travel=(?P<travel>\S+) lid_force=(?P<lid>\S+) shear_force=(?P<shear>\S+) "
    r"lid_z=(?P<z>\S+)"
)
_STAGE = re.compile(r"^DEMCAL stage (?P<stage>\w+)")
_THERMO_HEADER = re.compile(r"^\s*Step\s+Atoms\s+KinEng\s+CPU\s*$")
_NUMBER = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|nan|inf|-nan)"
_THERMO_ROW = re.compile(rf"^\s*(\d+)\s+(\d+)\s+({_NUMBER})\s+({_NUMBER})\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class RestCheck:
    """One check of the rest rule."""

    time_s: float
    ke_per_grain_j: float
    on_plate: int
    grains: int
    quiet: int


@dataclass
class LogScan:
    """What a log says; fields stay at their defaults where the log is silent."""

    liggghts_version: str | None = None
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    timestep_warnings: list[tuple[str, float]] = field(default_factory=list)
    stage: str | None = None
    inserted: int | None = None
    requested: int | None = None
    checks: list[RestCheck] = field(default_factory=list)
    end: str | None = None
    end_time_s: float | None = None
    escaped: int | None = None
    done: bool = False
    thermo_ke_per_atom_max_j: float = 0.0
    non_finite_thermo: bool = False
    last_step: int = 0  # the latest thermo row's step: how far the run has come
    shear: list[ShearSample] = field(default_factory=list)  # a shear cell's samples


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def scan_line(scan: LogScan, line: str, in_thermo: bool) -> bool:
    """Fold one line into ``scan``; return whether the next line may be a thermo row."""
    line = line.rstrip("\n")
    if scan.liggghts_version is None and (m := _VERSION.match(line)):
        scan.liggghts_version = m["version"].strip()
    if line.startswith("ERROR"):
        scan.errors.append(line.strip())
        return False
    if line.startswith("WARNING"):
        if m := _TIMESTEP_WARNING.search(line):
            scan.timestep_warnings.append((m["kind"], _float(m["percent"])))
        elif line.strip() != "WARNING:":
            scan.warnings.append(line.strip())
        return in_thermo
    if line.startswith("DEMCAL "):
        _scan_marker(scan, line)
        return False
    if _THERMO_HEADER.match(line):
        return True
    if in_thermo:
        if m := _THERMO_ROW.match(line):
            scan.last_step = max(scan.last_step, int(m[1]))
            atoms, ke = int(m[2]), _float(m[3])
            if not math.isfinite(ke):
                scan.non_finite_thermo = True
            elif atoms > 0:
                scan.thermo_ke_per_atom_max_j = max(scan.thermo_ke_per_atom_max_j, ke / atoms)
            return True
        return False
    return False


def _scan_marker(scan: LogScan, line: str) -> None:
    if m := _STAGE.match(line):
        scan.stage = m["stage"]
    elif m := _INSERTED.match(line):
        scan.inserted, scan.requested = int(m["n"]), int(m["of"])
    elif m := _CHECK.match(line):
        scan.checks.append(
            RestCheck(
                time_s=_float(m["time"]),
                ke_per_grain_j=_float(m["ke"]),
                on_plate=int(m["plate"]),
                grains=int(m["grains"]),
                quiet=int(m["quiet"]),
            )
        )
    elif m := _SHEAR.match(line):
        scan.shear.append(
            ShearSample(
                travel_m=_float(m["travel"]),
                lid_force_n=_float(m["lid"]),
                shear_force_n=_float(m["shear"]),
                lid_z_m=_float(m["z"]),
            )
        )
    elif m := _END.match(line):
        scan.end, scan.end_time_s = m["kind"], _float(m["time"])
    elif m := _ESCAPED.match(line):
        scan.escaped = int(m["n"])
    elif line.strip() == "DEMCAL done":
        scan.done = True


def scan_log(text: str) -> LogScan:
    """Scan a whole log text."""
    scan = LogScan()
    in_thermo = False
    for line in text.splitlines():
        in_thermo = scan_line(scan, line, in_thermo)
    return scan
