"""Values read back from a calibration's journal pass the bounds of values typed.

A journal is checked line by line as it is read (`demcal.calibrate.record.journal`: types,
finite values in the ranges any calibration allows); here, before a calibration uses
it, every pair it names must lie in this calibration's own bounds (or be the case's
own pair, where the ladder starts), and every bed number must be possible for this
case's grains (a bulk density below the solid's density). A forged pair at μs 9.9
would otherwise be run; a forged density of 29 000 kg/m³ would become a verdict.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.record.journal import RunRecord, StartEntry, ValleyEntry
from demcal.core.errors import ReadError

# Pairs are quantised (demcal.calibrate.inputs.point): a bound is met within this.
SLACK = 1e-9


def check_journal_values(entries: Iterable[Any], friction: FrictionCase, path: Path) -> None:
    """ReadError naming the journal and the value if an entry lies outside what this
    calibration could have run or measured."""
    s_bounds, r_bounds = friction.bounds.mu_s, friction.bounds.mu_r
    start = friction.start
    density = friction.base.particles.density_kg_m3

    def pair(mu_s: float, mu_r: float, what: str) -> None:
        if abs(mu_s - start.mu_s) <= SLACK and abs(mu_r - start.mu_r) <= SLACK:
            return
        for value, (low, high), name in ((mu_s, s_bounds, "μs"), (mu_r, r_bounds, "μr")):
            if not low - SLACK <= value <= high + SLACK:
                raise ReadError(
                    f"{path}: {what} at {name} {value:g} lies outside this calibration's "
                    f"bounds [{low:g}, {high:g}]; it is not this calibration's journal "
                    "(pass --fresh to start over)"
                )

    for entry in entries:
        if isinstance(entry, RunRecord | StartEntry):
            pair(entry.mu_s, entry.mu_r, f"a journaled {entry.kind}")
        if isinstance(entry, ValleyEntry):
            for point in entry.points:
                pair(point.mu_s, point.mu_r, "a journaled valley point")
        if isinstance(entry, RunRecord):
            rho = entry.bed_bulk_density_kg_m3
            if rho is not None and not 0.0 < rho < density:
                raise ReadError(
                    f"{path}: a journaled run's bed bulk density {rho:g} kg/m³ is not below "
                    f"the grains' density {density:g} kg/m³: no bed can hold it"
                )
