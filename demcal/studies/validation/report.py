"""docs/validation.md and its figure, from what `demcal.studies.validation.study` measured."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from demcal.calibrate.record.summary import CalibrationSummary
from demcal.core.figures import pyplot, save_figure
from demcal.core.formatting import cell, with_interval
from demcal.run.result import RunResult
from demcal.studies.fidelity import THESIS_UNCERTAINTY
from demcal.studies.validation.bed import bed_convergence_lines
from demcal.studies.validation.like import (
    forma4_lines,
    other_number_lines,
    reading_lines,
    stopping_lines,
)
from demcal.studies.validation.plan import PARTS
from demcal.studies.validation.published import (
    FORMA_TARGETS,
    THESIS_BAND_DEG,
    THESIS_BETA_DEG,
    THESIS_RETAINED,
    ZHOU_BETA_DEG,
    ZHOU_SWEEPS,
)
from demcal.studies.validation.tables import (
    CHORD,
    GAP_RULE,
    HALF_PLATE,
    Link,
    Magnitude,
    Measured,
    gap_with_scatter,
)
from demcal.studies.validation.zhou import (
    ZHOU_TREND_TITLES,
    material_lines,
    torsion_lines,
    trend_lines,
)


@dataclass(frozen=True)
class ReportInputs:
    """Everything docs/validation.md is written from."""

    models: dict[str, tuple[Measured, Measured]]  # model: (chord, fit)
    forma: dict[str, Measured]  # case name: at the thesis's end, in its compared reading
    # case name: reading (half_plate, chord): β at the thesis's end
    forma_readings: dict[str, dict[str, Measured]]
    magnitudes: list[Magnitude]
    tied: list[Magnitude]  # Zhou's ranges with the wall value tied to the particle's
    chains: dict[str, tuple[list[Link], float, str]]  # name: links, residual, its note
    calibration: CalibrationSummary | None
    seeds: int
    forma_seeds: int
    n_runs: int
    simulated_wall_s: float
    behind_wall_s: dict[str, float]
    wall_s: float
    runs: Mapping[str, list[RunResult]]
    parts: tuple[str, ...]
    # from the run records: the points still short of their seeds (have, asked), the
    # records whose deck no longer renders the same, and where the records lie
    waiting: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    stale: list[str] = field(default_factory=list)
    records: str = ""


def _beta(m: Measured) -> str:
    if m.flat:
        level, error = m.level()
        return f"{cell(level)} ± {cell(error)} ({m.flat} of {m.asked} left no heap: 0°)"
    return f"{cell(m.mean)} ± {cell(m.stderr)}"


def plot_validation(inputs: ReportInputs, path: Path) -> Path:
    """Two panels: Forma 1–4 by chord against the thesis, and β's change over each of
    Zhou's ranges against his."""

    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), dpi=100)
    names = list(inputs.forma)
    x = range(len(names))
    left.errorbar(
        x,
        [inputs.forma[n].mean for n in names],
        yerr=[inputs.forma[n].stderr for n in names],
        fmt="o",
        capsize=3,
        label="demcal (the compared reading, mean ± SE)",
    )
    left.plot(x, [FORMA_TARGETS[n] for n in names], "s", label="thesis (EDEM, its reading)")
    left.set_xticks(list(x), ["Forma 1" if n == "thesis_spheres" else n for n in names])
    left.set_ylabel("β (°)")
    left.legend(fontsize=8)
    left.grid(alpha=0.3)
    rows = inputs.magnitudes
    y = range(len(rows))
    right.barh(
        [i + 0.2 for i in y], [m.zhou.change_deg for m in rows], height=0.4, label="Zhou 2002"
    )
    right.barh(
        [i - 0.2 for i in y],
        [m.change[0] for m in rows],
        height=0.4,
        xerr=[m.change[1] for m in rows],
        label="demcal (fit)",
    )
    right.set_yticks(list(y), [m.zhou.symbol for m in rows])
    right.set_xlabel("change of β over Zhou's range (°)")
    right.axvline(0.0, color="0.3", linewidth=0.8)
    right.legend(fontsize=8)
    right.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def waiting_lines(inputs: ReportInputs) -> list[str]:
    """What the records do not hold yet: each point short of its seeds, and stale
    records; nothing when every row is complete."""
    if not inputs.waiting and not inputs.stale:
        return ["Every row below rests on its recorded runs.", ""]
    lines = [
        f"**Rows waiting for runs** ({sum(a - h for h, a in inputs.waiting.values())} runs; "
        "`make validate` runs them, `--budget-min M` as many as fit in M minutes):",
        "",
    ]
    lines += [
        f"- {name}: {have} of {asked} {'seeds' if asked > 1 else 'run'} recorded"
        for name, (have, asked) in inputs.waiting.items()
    ]
    if inputs.stale:
        lines += [
            "",
            "Stale records (their deck renders differently now): " + ", ".join(inputs.stale),
        ]
    return [*lines, ""]


def report_lines(inputs: ReportInputs) -> list[str]:
    """docs/validation.md, line by line."""
    not_run = [part for part in PARTS if part not in inputs.parts]
    lines = [
        "# Validation against the thesis and Zhou et al. (2002)",
        "",
        "Written by `make validate` (`demcal study validate`, demcal.studies.validation.study) "
        f"from the run records in `{inputs.records}` (demcal.studies.run_records: one "
        "line per run with its run key, readings, bed numbers, wall time, cores and load; "
        "a record whose deck no longer renders the same is stale and not used). "
        f"{inputs.n_runs} runs planned (parts: {', '.join(inputs.parts)}); the "
        f"{len(inputs.behind_wall_s)} distinct runs behind this page took "
        f"{sum(inputs.behind_wall_s.values()) / 60:.1f} min of run wall time when they were "
        "made, on 2 cores with two serial runs at a time.",
        "",
        (
            f"Parts not asked in this call: {', '.join(not_run)} (`demcal study validate "
            "--parts ...`); their rows say so."
            if not_run
            else "Every part was asked."
        ),
        "",
        *waiting_lines(inputs),
        "Every β is a mean over seeds ± its standard error over seeds (n seeds given), in "
        "the reading named. A number from a paper is compared only in a reading and a "
        "protocol that can produce it (next section), with its coefficients converted by "
        "its own model's definition: the thesis ran EDEM RVD coefficients, which pass to "
        "LIGGGHTS unchanged; Zhou's rolling friction is a length (÷ R*).",
    ]
    lines += reading_lines(inputs.runs)
    lines += [
        "",
        "## The thesis material under each rolling model",
        "",
        "`cases/thesis_spheres.yaml` (Table 4.13; μr 0.05 / 0.1 as EDEM RVD coefficients), "
        f"{inputs.seeds} seeds per model, at rest; epsd and epsd3 with η_r = 0.3. epsd3 at its "
        "default stiffness 2.25 is epsd by construction (LIGGGHTS 3.8.0's "
        "`rolling_model_epsd.h` hard-codes k_r = 2.25 k_n μr² R*²; epsd3 takes that factor "
        "from `rollingStiffness`), so its row repeats epsd's; `epsd3 k1` and `epsd3 k10` set "
        f"the stiffness to 1 and 10. The thesis: {THESIS_BETA_DEG:g}° ± "
        f"{THESIS_BAND_DEG:.2f}, {THESIS_RETAINED} of 2000 spheres left on the plate.",
        "",
        "Made by: `demcal run thesis_spheres --seed S --set material.rolling_friction.model=M` "
        "(S = 1, 2, 3; for epsd and epsd3 also `--set "
        "material.rolling_friction.viscous_damping.pp=0.3 --set "
        "material.rolling_friction.viscous_damping.pw=0.3`, and for k1 / k10 `--set "
        "material.rolling_friction.stiffness=1` / `=10`).",
        "",
        GAP_RULE,
        "",
        "| model | β chord (°) | β fit 0.15–0.85 (°) | n | on the plate | chord − thesis (°) |",
        "|---|---|---|---|---|---|",
    ]
    for model, (chord, fit) in inputs.models.items():
        gap = gap_with_scatter(chord, THESIS_BETA_DEG, THESIS_UNCERTAINTY)
        lines.append(
            f"| {model} | {_beta(chord)} | {_beta(fit)} | {chord.n} of {chord.asked} "
            f"| {cell(chord.on_plate, '.0f')} | {gap} |"
        )
    lines += stopping_lines(inputs.runs) + _forma_lines(inputs) + forma4_lines(inputs.runs)
    lines += other_number_lines(inputs.runs) + bed_convergence_lines(inputs.runs)
    lines += material_lines(inputs.runs)
    for (sweeps, title), rows in zip(
        ZHOU_TREND_TITLES, (inputs.magnitudes, inputs.tied), strict=True
    ):
        lines += trend_lines(rows, sweeps, inputs.seeds, title)
        if sweeps is ZHOU_SWEEPS:
            lines += [
                "",
                "![Forma 1–4 against the thesis; β's change over Zhou's ranges](validation.png)",
            ]
    lines += torsion_lines(inputs.runs)
    for name, published, title in (
        ("thesis", THESIS_BETA_DEG, "the thesis's spheres,"),
        *((n, FORMA_TARGETS[n], f"the thesis's {n},") for n in FORMA_TARGETS if n in inputs.chains),
        ("zhou", ZHOU_BETA_DEG, "Zhou's ≈"),
    ):
        lines += _chain_lines(inputs.chains[name], published, title)
    lines += _calibration_lines(inputs.calibration)
    return lines


def _forma_lines(inputs: ReportInputs) -> list[str]:

    lines = [
        "",
        "## Forma 1–4 under the thesis's conditions",
        "",
        "Table 4.13's conditions (EDEM RVD coefficients 0.05 / 0.1, epsd2) at the thesis's "
        "end times (`run.protocol: thesis`), in both the half-plate chord (the thesis's eq. "
        "4.3) and the chord, side by side: which of the two can give each number is the "
        "first section's question, answered there, not chosen here; "
        f"{inputs.seeds} seeds for the sphere, {inputs.forma_seeds} for each clump, at the "
        "thesis's counts. Made by: `demcal run formaN --seed S --set run.protocol=thesis` "
        f"(one serial run each, two at a time). {GAP_RULE}",
        "",
        "| shape | thesis (°) | demcal half_plate (°) | half_plate − thesis (°) | demcal chord "
        "(°) | chord − thesis (°) | n |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, by_reading in inputs.forma_readings.items():
        shown = "Forma 1 (thesis_spheres)" if name == "thesis_spheres" else name
        published = FORMA_TARGETS[name]
        cells = []
        for reading in (HALF_PLATE, CHORD):
            beta = by_reading[reading]
            gap = gap_with_scatter(beta, published, THESIS_UNCERTAINTY) if beta.n else ""
            cells += [_beta(beta) if beta.asked else "waits for its runs", gap]
        asked = by_reading[CHORD]
        lines.append(
            f"| {shown} | {published:g} | {' | '.join(cells)} | {asked.n} of {asked.asked} |"
        )
    for reading in (HALF_PLATE, CHORD):
        lines += _order_and_spread(inputs, reading)
    return lines


def _order_and_spread(inputs: ReportInputs, reading: str) -> list[str]:
    """The thesis's trend across the shapes: their order and spread, in one reading."""
    found = {
        n: r[reading] for n, r in inputs.forma_readings.items() if math.isfinite(r[reading].mean)
    }
    if len(found) < 2:
        return ["", f"Order and spread ({reading}): fewer than two shapes have runs yet."]
    ours = sorted(found, key=lambda n: found[n].mean)
    theirs = sorted(found, key=lambda n: FORMA_TARGETS[n])
    means = [b.mean for b in found.values()]
    target_spread = max(FORMA_TARGETS[n] for n in found) - min(FORMA_TARGETS[n] for n in found)
    return [
        "",
        f"Order ({reading}), lowest to highest: demcal {', '.join(ours)}; thesis "
        f"{', '.join(theirs)} ({'the same' if ours == theirs else 'not the same'}). Spread: "
        f"demcal {cell(max(means) - min(means))}°, thesis {target_spread:.1f}°.",
    ]


def _chain_lines(found: tuple[list[Link], float, str], published: float, title: str) -> list[str]:
    links, residual, note = found
    heading = ["", f"## Why the numbers differ: {title} {published:g}°", ""]
    if not math.isfinite(links[0].beta):
        return [*heading, "Waits for its runs (its part was not asked in this call)."]
    lines = [
        *heading,
        "Each row changes one factor from the row above and gives β after it and the "
        "measured change (± combined standard error); the residual is what no row "
        "measured, so the rows add up to the gap. A row whose runs were not made in this "
        "call reads —. The runs are those of the tables above; "
        "the careful setting adds `--set run.time_step_fraction=0.2 --set run.bed=rain --set "
        "run.settle=fixed_time --set run.rest.rule=kinetic` "
        "(demcal.studies.fidelity.CAREFUL_SETTING).",
        "",
        "| factor | setting | β (°) | contribution (°) |",
        "|---|---|---|---|",
    ]
    for link in links:
        shown = (
            "" if not math.isfinite(link.delta) else f"{link.delta:+.2f} ± {cell(link.delta_error)}"
        )
        lines.append(f"| {link.factor} | {link.setting} | {cell(link.beta)} | {shown} |")
    gap = published - links[0].beta
    lines += [
        f"| residual | {note} | {published:g} | {cell(residual)} |",
        "",
        f"Gap from the first row to {published:g}°: {cell(gap)}° = "
        + " + ".join(f"({link.delta:+.2f})" for link in links[1:] if math.isfinite(link.delta))
        + f" + residual ({cell(residual)}).",
    ]
    return lines


def _calibration_lines(summary: CalibrationSummary | None) -> list[str]:

    lines = ["", f"## The thesis in LIGGGHTS terms: calibrated to {THESIS_BETA_DEG:g}° (chord)", ""]
    if summary is None:
        return [*lines, "Not run in this call (`--no-calibration`)."]
    return [
        *lines,
        f"`demcal calibrate thesis_spheres --target {THESIS_BETA_DEG:g}` "
        f"({summary.directory}): {summary.status}, {summary.message}",
        "",
        "| μs_pp (± 95 %) | μr_pp (± 95 %) | μs_pw | μr_pw | β chord (°) | ± SE | n | runs |",
        "|---|---|---|---|---|---|---|---|",
        f"| {with_interval(summary.mu_s_pp, summary.mu_s_pp_interval)} | "
        f"{with_interval(summary.mu_r_pp, summary.mu_r_pp_interval)} | {summary.mu_s_pw:g} | "
        f"{summary.mu_r_pw:g} | {cell(summary.beta)} | "
        f"{cell(summary.beta_stderr)} | {summary.n_seeds} | {summary.runs} |",
        "",
        "Rolling friction in the case's convention (EDEM RVD = LIGGGHTS coefficients). One "
        "angle fixes a line, not a pair: the valley the calibration traced (its "
        "`valley.csv`), with the points run for real:",
        "",
        "![the valley of the 28.9° calibration](valley_thesis_spheres_28.9deg.png)",
        "",
        "| μs_pp | μr_pp | check | β measured (°) | n |",
        "|---|---|---|---|---|",
        *(
            # a valley point not checked is a prediction by design, not a row that waits
            f"| {v.mu_s_pp:.4g} | {v.mu_r_pp:.4g} | "
            f"{'predicted only' if v.check == 'not run' else v.check} | "
            f"{cell(v.measured_beta_deg)} | {v.seeds} |"
            for v in summary.valley
            if v.role == "valley"
        ),
    ]
