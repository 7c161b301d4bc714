"""docs/validation.md and its figure, from what `demcal.studies.validation` measured."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from demcal.calibrate.summary import CalibrationSummary
from demcal.core.figures import pyplot, save_figure
from demcal.core.formatting import cell
from demcal.studies.published import (
    FORMA_TARGETS,
    THESIS_BAND_DEG,
    THESIS_BETA_DEG,
    THESIS_RETAINED,
    ZHOU_SWEEPS,
)
from demcal.studies.validation_tables import Link, Magnitude, Measured


@dataclass(frozen=True)
class ReportInputs:
    """Everything docs/validation.md is written from."""

    models: dict[str, tuple[Measured, Measured]]  # model: (chord, fit)
    forma: dict[str, Measured]  # case name: chord
    magnitudes: list[Magnitude]
    chains: dict[str, tuple[list[Link], float, str]]  # name: links, residual, its note
    calibration: CalibrationSummary | None
    seeds: int
    forma_seeds: int
    n_runs: int
    simulated_wall_s: float
    behind_wall_s: dict[str, float]
    wall_s: float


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
        label="demcal (chord, mean ± SE)",
    )
    left.plot(x, [FORMA_TARGETS[n] for n in names], "s", label="thesis (chord, EDEM)")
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


def report_lines(inputs: ReportInputs) -> list[str]:
    """docs/validation.md, line by line."""

    lines = [
        "# Validation against the thesis and Zhou et al. (2002)",
        "",
        "Written by `make validate` (`demcal study validate`, demcal.studies.validation): "
        f"{inputs.n_runs} runs through the run cache. This call took "
        f"{inputs.wall_s / 60:.1f} min, of which {inputs.simulated_wall_s / 60:.1f} min of "
        f"runs (summed over the jobs) were not in the cache; the {len(inputs.behind_wall_s)} "
        f"distinct runs behind it took {sum(inputs.behind_wall_s.values()) / 60:.1f} min "
        "of run wall time when they were made, on 2 cores with two serial runs at a time.",
        "",
        "Every β is a mean over seeds ± its standard error over seeds (n seeds given), in "
        "the reading named. A number from a paper is compared only in that paper's own "
        "reading, with its coefficients converted by its own model's definition: the thesis "
        "read a chord (crest height over half the plate) and ran EDEM RVD coefficients, "
        "which pass to LIGGGHTS unchanged; Zhou's rolling friction is a length (÷ R*).",
        "",
        "## The thesis material under each rolling model",
        "",
        "`cases/thesis_spheres.yaml` (Table 4.13; μr 0.05 / 0.1 as EDEM RVD coefficients), "
        f"{inputs.seeds} seeds per model; epsd and epsd3 with η_r = 0.3 (epsd3 at its "
        f"default stiffness 2.25, which is epsd's). The thesis: {THESIS_BETA_DEG:g}° ± "
        f"{THESIS_BAND_DEG:.2f} (chord), {THESIS_RETAINED} of 2000 spheres left on the plate.",
        "",
        "Made by: `demcal run thesis_spheres --seed S --set material.rolling_friction.model=M` "
        "(S = 1, 2, 3; for epsd and epsd3 also `--set "
        "material.rolling_friction.viscous_damping.pp=0.3 --set "
        "material.rolling_friction.viscous_damping.pw=0.3`).",
        "",
        "| model | β chord (°) | β fit 0.15–0.85 (°) | n | on the plate | chord − thesis (°) |",
        "|---|---|---|---|---|---|",
    ]
    for model, (chord, fit) in inputs.models.items():
        gap = cell(chord.mean - THESIS_BETA_DEG)
        lines.append(
            f"| {model} | {_beta(chord)} | {_beta(fit)} | {chord.n} of {chord.asked} "
            f"| {cell(chord.on_plate, '.0f')} | {gap} |"
        )
    lines += _forma_lines(inputs) + _zhou_lines(inputs)
    for name, published, title in (
        ("thesis", THESIS_BETA_DEG, "the thesis's"),
        ("zhou", 28.1, "Zhou's ≈"),
    ):
        lines += _chain_lines(inputs.chains[name], published, title)
    lines += _calibration_lines(inputs.calibration)
    return lines


def _forma_lines(inputs: ReportInputs) -> list[str]:

    lines = [
        "",
        "## Forma 1–4 under the thesis's conditions",
        "",
        "Table 4.13's conditions (EDEM RVD coefficients 0.05 / 0.1, epsd2), read by chord; "
        f"Forma 1 is the sphere ({inputs.seeds} seeds), Forma 2–4 the clumps "
        f"({inputs.forma_seeds} seeds each) at the thesis's counts. Made by: `demcal run "
        "formaN --seed S` (one serial run each, two at a time).",
        "",
        "| shape | thesis (°) | demcal chord (°) | n | demcal − thesis (°) |",
        "|---|---|---|---|---|",
    ]
    for name, beta in inputs.forma.items():
        shown = "Forma 1 (thesis_spheres)" if name == "thesis_spheres" else name
        lines.append(
            f"| {shown} | {FORMA_TARGETS[name]:g} | {_beta(beta)} | {beta.n} of "
            f"{beta.asked} | {cell(beta.mean - FORMA_TARGETS[name])} |"
        )
    ours = sorted(inputs.forma, key=lambda n: inputs.forma[n].mean)
    theirs = sorted(FORMA_TARGETS, key=lambda n: FORMA_TARGETS[n])
    means = [b.mean for b in inputs.forma.values() if math.isfinite(b.mean)]
    spread = max(means) - min(means) if means else math.nan
    target_spread = max(FORMA_TARGETS.values()) - min(FORMA_TARGETS.values())
    lines += [
        "",
        f"Order, lowest to highest: demcal {', '.join(ours)}; thesis {', '.join(theirs)} "
        f"({'the same' if ours == theirs else 'not the same'}). Spread: demcal "
        f"{cell(spread)}°, thesis {target_spread:.1f}°.",
    ]
    return lines


def _zhou_lines(inputs: ReportInputs) -> list[str]:
    lines = [
        "",
        "## Zhou's trends in magnitude",
        "",
        "`cases/zhou2002.yaml`, one parameter at a time from his base case to each end of "
        f"his range, {inputs.seeds} seeds per end, fit reading, his lengths (convention "
        "`length_m`), epsd2. Ratio: demcal's change of β "
        "over the range divided by his. Made by: `demcal run zhou2002 --seed S --set KEY=VALUE` "
        "for each end (the keys and values in demcal.studies.published.ZHOU_SWEEPS).",
        "",
        "![Forma 1–4 against the thesis; β's change over Zhou's ranges](validation.png)",
        "",
        "| parameter | range run | demcal β at the ends (°) | demcal change (°) | Zhou (°) "
        "| ratio | verdict |",
        "|---|---|---|---|---|---|---|",
    ]

    for m in inputs.magnitudes:
        delta, error = m.change
        z = m.zhou
        theirs = (
            f"{z.low_deg:g} ± {z.flat_band_deg:g} (flat)"
            if z.flat_band_deg is not None
            else f"{z.low_deg:g} → {z.high_deg:g} ({z.change_deg:+g})"
        )
        lines.append(
            f"| {z.variable} | {ZHOU_SWEEPS[z.symbol][0]} | {_beta(m.low)} → "
            f"{_beta(m.high)} | {cell(delta)} ± {cell(error)} | {theirs} | "
            f"{cell(m.ratio)} | {m.verdict} |"
        )
    return lines


def _chain_lines(found: tuple[list[Link], float, str], published: float, title: str) -> list[str]:
    links, residual, note = found
    lines = [
        "",
        f"## Why the numbers differ: {title} {published:g}°",
        "",
        "Each row changes one factor from the row above and gives β after it and the "
        "measured change (± combined standard error); the residual is what no row "
        "measured, so the rows add up to the gap. The runs are those of the tables above; "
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
        "| μs_pp | μr_pp | μs_pw | μr_pw | β chord (°) | ± SE | n | runs |",
        "|---|---|---|---|---|---|---|---|",
        f"| {summary.mu_s_pp:g} | {summary.mu_r_pp:g} | {summary.mu_s_pw:g} | "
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
            f"| {v.mu_s_pp:.4g} | {v.mu_r_pp:.4g} | {v.check} | "
            f"{cell(v.measured_beta_deg)} | {v.seeds} |"
            for v in summary.valley
            if v.role == "valley"
        ),
    ]
