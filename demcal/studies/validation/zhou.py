"""The Zhou et al. (2002) sections of docs/validation.md: his own material, his trends in
magnitude (each wall value alone and tied to the particle's), and torsion."""

from __future__ import annotations

from collections.abc import Mapping

from demcal.core.formatting import cell
from demcal.run.result import RunResult
from demcal.studies.validation.published import ZHOU_BETA_DEG, ZHOU_SWEEPS, ZHOU_TIED_SWEEPS
from demcal.studies.validation.tables import FIT, Magnitude, Measured, measured

NOT_RUN = "waits for its runs"


def beta_text(m: Measured) -> str:
    """β ± its standard error, with the runs that left no heap counted as 0°."""
    if m.asked == 0:
        return NOT_RUN
    if m.flat:
        level, error = m.level()
        return f"{cell(level)} ± {cell(error)} ({m.flat} of {m.asked} left no heap: 0°)"
    return f"{cell(m.mean)} ± {cell(m.stderr)}"


def material_lines(runs: Mapping[str, list[RunResult]]) -> list[str]:
    """His own Young's modulus against LIGGGHTS' floor without soft particles."""
    his, floor = measured(runs.get("zhou", []), FIT), measured(runs.get("zhou E 5e6", []), FIT)
    delta, error = his.minus(floor)
    return [
        "",
        "## Zhou's own material",
        "",
        "LIGGGHTS 3.8.0 takes a Young's modulus below 5e6 Pa in SI units once the deck says "
        "`soft_particles yes` (src/global_properties.cpp); demcal writes it into a deck only "
        "when the case's softest modulus is below 5e6 Pa. `cases/zhou2002.yaml` now runs his "
        "E = 2.16e6 Pa (grains and walls) at 0.2 Rayleigh times (1.9e-4 s; at half a Rayleigh "
        "time a falling grain would cross more than half the neighbour skin in a step). Fit "
        "reading, his lengths, epsd2; mean ± standard error over seeds. Made by: `demcal run "
        "zhou2002 --seed S` and, at the floor it ran before, `--set "
        "material.elastic.youngs_modulus_pa=5e6 --set wall.youngs_modulus_pa=5e6`.",
        "",
        "| E (Pa) | β fit (°) | n | on the plate |",
        "|---|---|---|---|",
        f"| 2.16e6 (his) | {beta_text(his)} | {his.n} of {his.asked} | "
        f"{cell(his.on_plate, '.0f')} |",
        f"| 5e6 (LIGGGHTS' floor without soft particles) | {beta_text(floor)} | {floor.n} of "
        f"{floor.asked} | {cell(floor.on_plate, '.0f')} |",
        "",
        f"His E − the floor: {cell(delta)} ± {cell(error)}° ({his.effect_bound(floor)}); his "
        f"base case: ≈ {ZHOU_BETA_DEG:g}°.",
    ]


def trend_lines(
    magnitudes: list[Magnitude], sweeps: dict[str, tuple[str, dict, dict]], seeds: int, title: str
) -> list[str]:
    name = "ZHOU_SWEEPS" if sweeps is ZHOU_SWEEPS else "ZHOU_TIED_SWEEPS"
    """One of Zhou's trend tables: β at each end of his ranges against his change."""
    lines = [
        "",
        f"## {title}",
        "",
        "`cases/zhou2002.yaml`, one parameter at a time from his base case to each end of "
        f"his range, {seeds} seeds per end, fit reading, his lengths (convention "
        "`length_m`), epsd2. Ratio: demcal's change of β over the range divided by his. "
        "Made by: `demcal run zhou2002 --seed S --set KEY=VALUE` for each end (the keys and "
        f"values in demcal.studies.validation.published.{name}).",
        "",
        "| parameter | range run | demcal β at the ends (°) | demcal change (°) | Zhou (°) "
        "| ratio | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in magnitudes:
        z = m.zhou
        if m.low.asked == 0 or m.high.asked == 0:
            lines.append(f"| {z.variable} | {sweeps[z.symbol][0]} | {NOT_RUN} | | | | |")
            continue
        delta, error = m.change
        theirs = (
            f"{z.low_deg:g} ± {z.flat_band_deg:g} (flat)"
            if z.flat_band_deg is not None
            else f"{z.low_deg:g} → {z.high_deg:g} ({z.change_deg:+g})"
        )
        lines.append(
            f"| {z.variable} | {sweeps[z.symbol][0]} | {beta_text(m.low)} → "
            f"{beta_text(m.high)} | {cell(delta)} ± {cell(error)} | {theirs} | "
            f"{cell(m.ratio)} | {m.verdict} |"
        )
    return lines


def torsion_lines(runs: Mapping[str, list[RunResult]]) -> list[str]:
    """torsionTorque on against off, at his 4 d box and at 24 d."""
    rows = []
    for width, off, on in (
        ("4 d", "zhou", "zhou torsion"),
        ("24 d", "zhou w high", "zhou w high torsion"),
    ):
        before, after = (measured(runs.get(n, []), FIT) for n in (off, on))
        delta, error = after.minus(before)
        bound = after.effect_bound(before)
        shown = f"{cell(delta)} ± {cell(error)}; {bound}" if before.n and after.n else NOT_RUN
        rows.append(f"| {width} | {beta_text(before)} | {beta_text(after)} | {shown} |")
    return [
        "",
        "## Torsion",
        "",
        "LIGGGHTS' rolling models subtract the relative spin about the contact normal before "
        "they apply the rolling torque, unless `torsionTorque on` (src/rolling_model_epsd2.h); "
        "at the front and back walls that normal is the axis a grain rolls about going down "
        "a flank. `material.rolling_friction.torsion_torque: true` turns it on (the deck "
        "appends `torsionTorque on` to the pair style and every wall). zhou2002, fit, epsd2; "
        "his thickness trend is 28° → 19° from 4 d to 24 d. Made by: `demcal run zhou2002 "
        "--seed S --set material.rolling_friction.torsion_torque=true` (24 d: with the w "
        "range's high end).",
        "",
        "| box | β torsion off (°) | β torsion on (°) | on − off (°) |",
        "|---|---|---|---|",
        *rows,
    ]


ZHOU_TREND_TITLES = (
    (ZHOU_SWEEPS, "Zhou's trends in magnitude"),
    (ZHOU_TIED_SWEEPS, "Zhou's trends with the wall value tied (his Table 4.1)"),
)
