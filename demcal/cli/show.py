"""The numbers as a person reads them: the four flanks, their means and β; a shear
cell's μ_eff."""

from __future__ import annotations

from collections.abc import Mapping

from rich.table import Table

from demcal.cli.common import out
from demcal.core.formatting import cell
from demcal.measure.repose import Reading
from demcal.measure.shear import ShearNumbers
from demcal.run.result import ReadingAngles


def print_angles(
    angles: Mapping[str, float | None],
    fit_stderr: float | None,
    reading: Reading | None,
    readings: Mapping[str, ReadingAngles] | None = None,
) -> None:
    """The flank table, β with its fit error, and β under each comparison reading."""
    method: str = reading.method if reading is not None else "?"
    if reading is not None and method == "fit":
        method = f"fit over {reading.band[0]:g}–{reading.band[1]:g} of the heap height"
    out.print(f"  angle of repose (°), reading: {method}")
    table = Table(box=None, padding=(0, 2))
    for column, justify in (
        ("flank", "left"),
        ("front", "right"),
        ("back", "right"),
        ("mean", "right"),
    ):
        table.add_column(column, justify=justify)  # type: ignore[arg-type]
    for side in ("left", "right"):
        table.add_row(
            side,
            cell(angles[f"beta_{side}_front"], ".1f"),
            cell(angles[f"beta_{side}_back"], ".1f"),
            cell(angles[f"beta_{side}"], ".1f"),
        )
    out.print(table)
    shown = f" ± {fit_stderr:.1f} (flank fits)" if fit_stderr is not None else ""
    out.print(f"  [bold]β = {cell(angles['beta'], '.1f')}°[/]{shown}")
    others = [
        f"{name} {cell(values.beta, '.1f')}°"
        for name, values in (readings or {}).items()
        if values.beta is not None
    ]
    if others:
        out.print(f"  readings of this heap: {', '.join(others)}", markup=False)


def print_shear(numbers: ShearNumbers, diameter_m: float) -> None:
    """A shear cell's numbers (demcal.measure.shear), the window and method named."""
    low, high = (w / diameter_m for w in numbers.window_m)
    out.print(
        f"  μ_eff = {numbers.steady_friction:.3f} ± {numbers.steady_friction_se:.3f} "
        f"(φ = {numbers.steady_angle_deg:.1f}°), steady over {low:g}–{high:g} d of travel; "
        f"peak {numbers.peak_friction:.3f} at {numbers.peak_travel_m / diameter_m:.2f} d",
        markup=False,
    )
    out.print(
        f"  σn {numbers.normal_stress_pa:.4g} Pa (lid's target "
        f"{numbers.target_normal_stress_pa:.4g} Pa) · I = {numbers.inertial_number:.2g} · "
        f"lid {numbers.lid_height_m / diameter_m:.1f} d above the floor · periodic, no side walls",
        markup=False,
    )
    out.print(f"  ({numbers.method}; ± is within this run, not over seeds)", markup=False)
