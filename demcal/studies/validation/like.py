"""The sections of docs/validation.md that make the thesis comparison like with like:
which reading can produce each of its numbers, its stopping times, its Forma 4, and the
experiment's other numbers (retained grains, porosity). Pure functions of finished runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from demcal.core.formatting import cell
from demcal.physics.shapes import SHAPES
from demcal.run.result import RunResult
from demcal.studies.validation.published import (
    THESIS_GATES_AT_S,
    THESIS_PIXEL_ERROR,
    THESIS_SHAPE_RUNS,
    ThesisRun,
)
from demcal.studies.validation.tables import (
    CHORD,
    FIT,
    HALF_PLATE,
    UPPER_FIT,
    Measured,
    measured,
    observed,
)

Runs = Mapping[str, list[RunResult]]
NOT_RUN = "waits for its runs"
# The thesis's worked example (eq. 4.3, Table 4.11): the plate 185 px wide, the heap 71 px.
WORKED_PLATE_PX, WORKED_HEIGHT_PX = 185.0, 71.0


def at_rest(name: str) -> str:
    return f"{name} series"


def at_end(name: str) -> str:
    return f"{name} thesis"


def shape_label(name: str) -> str:
    return "Forma 1 (spheres)" if name == "thesis_spheres" else name


def group(runs: Runs, name: str) -> list[RunResult]:
    return runs.get(name, [])


def plate_and_bed_m(runs: Runs, name: str) -> tuple[float, float]:
    """(plate width, mean settled-bed height) of a group's runs (m; NaN when none ran)."""
    ok = [r for r in group(runs, name) if r.ok and r.bed is not None]
    frame = ok[0].frame if ok else None
    if frame is None:
        return math.nan, math.nan
    plate = frame.plate_x_max - frame.plate_x_min
    return plate, float(np.mean([r.bed.bed_height_m for r in ok if r.bed is not None]))


def half_plate_bound_deg(plate_m: float, bed_m: float) -> float:
    """The steepest half-plate chord a heap no higher than the bed can give."""
    return math.degrees(math.atan(2.0 * bed_m / plate_m))


def half_plate_can_give(thesis: ThesisRun, bound_deg: float) -> bool:
    """Whether a half-plate chord can give the thesis's numbers: β within the bound, and
    its two flanks equal within twice the thesis's pixel error (the chord gives a wall's
    two flanks one angle)."""
    spread = abs(thesis.beta_left - thesis.beta_right)
    return thesis.beta <= bound_deg and spread <= 2.0 * THESIS_PIXEL_ERROR * thesis.beta


def compared_reading(runs: Runs, name: str) -> str:
    """The reading a thesis number is compared in: the half-plate chord where it can give
    that number, else the chord, which gives each flank its own run from the crest."""
    plate, bed = plate_and_bed_m(runs, at_end(name))
    if not math.isfinite(bed):
        plate, bed = plate_and_bed_m(runs, at_rest(name))
    bound = half_plate_bound_deg(plate, bed) if math.isfinite(bed) else math.nan
    return HALF_PLATE if half_plate_can_give(THESIS_SHAPE_RUNS[name], bound) else CHORD


def _flanks(m_left: Measured, m_right: Measured, m_beta: Measured) -> str:
    if m_beta.n == 0:
        return NOT_RUN if m_beta.asked == 0 else "no angle"
    sides = f"{cell(m_left.mean, '.1f')} / {cell(m_right.mean, '.1f')}"
    return f"{sides} / {cell(m_beta.mean)} ± {cell(m_beta.stderr)}"


def flanks(runs: Runs, name: str, reading: str) -> str:
    results = group(runs, name)
    return _flanks(*(measured(results, reading, a) for a in ("beta_left", "beta_right", "beta")))


def reading_lines(runs: Runs) -> list[str]:
    """Section 1: which reading can produce each of the thesis's numbers."""
    worked = math.degrees(math.atan(WORKED_HEIGHT_PX / (WORKED_PLATE_PX / 2.0)))
    plate, bed = plate_and_bed_m(runs, at_end("thesis_spheres"))
    nominal = half_plate_bound_deg(0.30, 0.12)
    measured_bound = half_plate_bound_deg(plate, bed) if math.isfinite(bed) else math.nan
    lines = [
        "",
        "## Which reading can produce each of the thesis's numbers",
        "",
        f"The thesis's worked example (its eq. 4.3 and Table 4.11) reads the plate as "
        f"x = {WORKED_PLATE_PX:g} px and the heap's height as y = {WORKED_HEIGHT_PX:g} px: "
        f"β = atan(y / (x/2)) = {worked:.1f}°, the heap's height over *half the plate* "
        "(demcal's `half_plate` reading). A heap stands no higher than the settled bed, so "
        "on this bed that reading cannot exceed atan(2 h_bed / plate): "
        f"{nominal:.1f}° for the nominal 12 d bed on the 30 d plate, "
        f"{cell(measured_bound, '.1f')}° for the bed demcal's spheres settle into "
        f"(h_bed = {cell(bed * 1e3, '.1f')} mm, the mean free surface of the settled bed). "
        "It also gives a wall's two flanks one angle, so β_E and β_D can differ only by "
        f"the reading's own error (±1 pixel: {THESIS_PIXEL_ERROR:.2%} of β). The thesis's "
        "clump angles exceed the bound and their flank pairs differ by 3–9°: they cannot "
        "come from the half-plate chord. demcal's `chord` (crest height over the run from "
        "the crest's edge to the plate's end: x/2 replaced by each flank's own run) reaches "
        "them and gives each flank its own angle; so do the fits (`fit 0.15-0.85`, and "
        "`fit 0.5-0.9`, a line along the flank's upper part).",
        "",
        "Rule used below: a thesis number is compared in the half-plate chord where that "
        "reading can give it (β under the bound, flanks equal within twice the pixel "
        "error), else in the chord. Angles are β_E / β_D / β (mean ± standard error over "
        "seeds), demcal's at the thesis's end time (`run.protocol: thesis`).",
        "",
        "| shape | thesis β_E / β_D / β (°) | half-plate chord can give it | demcal half_plate "
        "| demcal chord | demcal fit 0.15–0.85 | demcal fit 0.5–0.9 | compared in |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, thesis in THESIS_SHAPE_RUNS.items():
        end = at_end(name)
        can = compared_reading(runs, name) == HALF_PLATE
        lines.append(
            f"| {shape_label(name)} | {thesis.beta_left:g} / {thesis.beta_right:g} / "
            f"{thesis.beta:g} | {'yes' if can else 'no'} | {flanks(runs, end, HALF_PLATE)} | "
            f"{flanks(runs, end, CHORD)} | {flanks(runs, end, FIT)} | "
            f"{flanks(runs, end, UPPER_FIT)} | {compared_reading(runs, name)} |"
        )
    return lines


def gates_open_s(results: list[RunResult]) -> float:
    """The mean simulated time at which the gates opened (from the settled bed's dump)."""
    from demcal.studies.validation.series import gates_open_at_s

    times = [gates_open_at_s(r) for r in results if r.ok]
    return float(np.mean(times)) if times else math.nan


def _beta(m: Measured) -> str:
    if m.n == 0:
        return NOT_RUN if m.asked == 0 else f"no angle (0 of {m.asked})"
    return f"{cell(m.mean)} ± {cell(m.stderr)} ({m.n})"


def stopping_lines(runs: Runs) -> list[str]:
    """Section 2: β at the thesis's end times against β at rest."""
    lines = [
        "",
        "## The thesis's stopping times",
        "",
        "The thesis stopped every run at a fixed simulated time (Appendix A: 7 s spheres, "
        "5 s Forma 2 and 3, 4 s Forma 4) after filling for about 1 s and settling for 1 s; "
        "demcal runs each heap to rest. `run.protocol: thesis` is the thesis's: settle 1 s, "
        "stop at its end time. Each β below is in the reading the thesis number is compared "
        "in (previous section), mean ± standard error (seeds). Made by: `demcal run NAME "
        "--seed S --set run.snapshot_interval_s=0.25` (at rest, with the snapshots drawn "
        "below) and `demcal run NAME --seed S --set run.protocol=thesis`.",
        "",
        "| shape | reading | gates opened (s) | thesis's end (s) | β at rest (°) | at rest after "
        "(s) | β at the thesis's end (°) | end − rest (°) | thesis (°) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in (*THESIS_SHAPE_RUNS, "forma4_equal"):
        thesis = THESIS_SHAPE_RUNS.get(name, THESIS_SHAPE_RUNS["forma4"])
        reading = compared_reading(runs, name if name in THESIS_SHAPE_RUNS else "forma4")
        rest, end = (
            measured(group(runs, at_rest(name)), reading),
            measured(group(runs, at_end(name)), reading),
        )
        delta, error = end.minus(rest)
        rested = [r.simulated_time_s or math.nan for r in group(runs, at_rest(name)) if r.ok]
        lines.append(
            f"| {shape_label(name)} | {reading} | {cell(gates_open_s(group(runs, at_end(name))))} "
            f"| {thesis.end_time_s:g} | {_beta(rest)} | "
            f"{cell(float(np.mean(rested)) if rested else math.nan, '.1f')} | {_beta(end)} | "
            f"{cell(delta)} ± {cell(error)} | {thesis.beta:g} |"
        )
    lines += [
        "",
        f"The thesis's gates opened at about {THESIS_GATES_AT_S:g} s; demcal's open when "
        "its bed has been rained in and settled for 1 s (the column above), so the time "
        "after the gates differs by that column's difference from 2 s.",
        "",
        "![β over time after the gates open, one seed of each shape](beta_over_time.png)",
        "",
        "β against simulated time after the gates open (seed 1 of each shape at rest, a "
        "snapshot every 0.25 s, every reading; bold: the reading compared with the thesis; "
        "dashed: where the thesis stopped, its end time less its 2 s of fill and settle).",
    ]
    return lines


def forma4_lines(runs: Runs) -> list[str]:
    """Section 3: the thesis's Forma 4 (a 2.0 mm sphere) against the equal-sphere clump."""
    lines = [
        "",
        "## Forma 4's spheres",
        "",
        "The Rayleigh time scales with the smallest sphere's radius; the thesis's (Appendix "
        "A: 5.59e-5 s for the 3 mm spheres of Forma 2 and 3, 3.72e-5 s for Forma 4) puts "
        "Forma 4's smallest sphere at 3 × 3.72/5.59 = 2.0 mm. `forma4` now has one (three "
        "spheres of 2.77 mm capped by one of 2.0 mm); `forma4_equal` is demcal's earlier "
        "clump of four equal 2.556 mm spheres. Both keep the thesis's volume, surface and "
        "sphericity within 1 % (`demcal shapes`).",
        "",
        "| clump | smallest sphere (mm) | β at rest (°, chord) | β at 4 s (°, chord) | "
        "retained at 4 s | bed porosity |",
        "|---|---|---|---|---|---|",
    ]
    for name in ("forma4", "forma4_equal"):
        rest, end = (measured(group(runs, n), CHORD) for n in (at_rest(name), at_end(name)))
        retained = observed(group(runs, at_end(name)), "retained_fraction")
        porosity = observed(group(runs, at_rest(name)), "bed_porosity")
        lines.append(
            f"| {name} | {SHAPES[name].smallest_radius_m * 1e3:.3g} | {_beta(rest)} | "
            f"{_beta(end)} | {cell(retained.mean, '.3f')} ± {cell(retained.stderr, '.3f')} | "
            f"{cell(porosity.mean, '.3f')} ± {cell(porosity.stderr, '.3f')} |"
        )
    new, old = (measured(group(runs, at_end(n)), CHORD) for n in ("forma4", "forma4_equal"))
    delta, error = new.minus(old)
    lines += [
        "",
        f"forma4 − forma4_equal at the thesis's end time: {cell(delta)} ± {cell(error)}°.",
    ]
    return lines


def other_number_lines(runs: Runs) -> list[str]:
    """Section 6: retained grains and porosities against the thesis's Appendix A."""
    lines = [
        "",
        "## The experiment's other numbers",
        "",
        "Every run records the grains left on the plate and their share of the bed's mass, "
        "and the bulk density and porosity of the settled bed just before the gates open "
        "(`demcal.measure.bed`): in a central region 3 d from the end walls and 1 d from "
        "the front and back walls, the base and the free surface (the solid fraction of "
        "that block, sampled), and over the whole bed (its mass over the volume under its "
        "mean free surface); and of the heap (the retained mass over the volume under its "
        "free surface). At the thesis's end time, mean ± standard error over seeds. The "
        "thesis does not say whether its porosity is the bed's or the heap's; the last "
        "column names the nearest of demcal's three, and by how much.",
        "",
        "| shape | retained (of total) | thesis | bed porosity, central | whole bed | heap | "
        "thesis porosity | nearest |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, thesis in THESIS_SHAPE_RUNS.items():
        results = group(runs, at_end(name))
        ok = [r.bed for r in results if r.ok and r.bed is not None]
        if not ok:
            lines.append(f"| {shape_label(name)} | {NOT_RUN} | | | | | | |")
            continue
        kept = float(np.mean([b.retained_grains for b in ok]))
        total = float(np.mean([b.total_grains for b in ok]))
        porosities = {
            label: observed(results, key)
            for label, key in (
                ("central bed", "bed_porosity"),
                ("whole bed", "bed_porosity_whole"),
                ("heap", "heap_porosity"),
            )
        }
        nearest = min(porosities, key=lambda k: abs(porosities[k].mean - thesis.porosity))
        gap = porosities[nearest].mean - thesis.porosity
        shown = " | ".join(
            f"{cell(p.mean * 100, '.1f')} ± {cell(p.stderr * 100, '.1f')} %"
            for p in porosities.values()
        )
        lines.append(
            f"| {shape_label(name)} | {kept:.0f} of {total:.0f} ({kept / total:.1%}) | "
            f"{thesis.retained} of {thesis.total} ({thesis.retained / thesis.total:.1%}) | "
            f"{shown} | {thesis.porosity * 100:.2f} % | {nearest} ({gap * 100:+.1f} points) |"
        )
    return lines
