"""docs/validation.md and its figures, from what `demcal.validation` measured."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.fidelity import THESIS_UNCERTAINTY
from demcal.figures import pyplot, save_figure
from demcal.formatting import cell
from demcal.study import StudyPoint
from demcal.sweep import error_bars

THESIS_BETA_DEG = 28.9  # Santos (2013), reference glass spheres
# A trend is a sign only when the fitted slope across the sweep is at least this many
# standard errors from zero; less is "flat".
TREND_Z = 2.0


# Two friction pairs differ when μs differs by this much or μr by this factor.
DIFFERENT_MU_S, DIFFERENT_MU_R_FACTOR = 0.2, 2.0


def same_beta_pairs(pairs: pd.DataFrame) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """Couples of measured friction pairs that differ (DIFFERENT_MU_S, or μr by
    DIFFERENT_MU_R_FACTOR) yet whose β agree within two combined standard errors
    (each floored at 0.5°, the noise of a single seed being unknown)."""
    rows = pairs.to_dict("records")
    found = []
    for i, a in enumerate(rows):
        for b in rows[i + 1 :]:
            mu_r = sorted((a["mu_r_pp"], b["mu_r_pp"]))
            apart = abs(a["mu_s_pp"] - b["mu_s_pp"]) >= DIFFERENT_MU_S or (
                mu_r[1] > 0 and mu_r[0] * DIFFERENT_MU_R_FACTOR <= mu_r[1]
            )
            noise = 2.0 * math.hypot(*(max(np.nan_to_num(r["stderr"], nan=0.5), 0.5)
                                       for r in (a, b)))  # fmt: skip
            if apart and abs(a["beta"] - b["beta"]) <= noise:
                found.append((a, b))
    return found


def plot_iso_beta(pairs: pd.DataFrame, path: Path) -> Path:
    """β over the (μs_pp, μr_pp) plane: the measured points, coloured and labelled by β,
    with iso-β lines where the points span an area."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2), dpi=100)
    mu_r_mm = pairs["mu_r_pp"] * 1e3
    points = ax.scatter(pairs["mu_s_pp"], mu_r_mm, c=pairs["beta"], cmap="viridis", s=40)
    for _, row in pairs.iterrows():
        ax.annotate(f"{row['beta']:.1f}", (row["mu_s_pp"], row["mu_r_pp"] * 1e3), fontsize=7,
                    textcoords="offset points", xytext=(4, 3))  # fmt: skip
    if len(pairs) >= 4 and pairs["mu_s_pp"].nunique() > 1 and pairs["mu_r_pp"].nunique() > 1:
        try:
            lines = ax.tricontour(pairs["mu_s_pp"], mu_r_mm, pairs["beta"], levels=6,
                                  colors="0.4", linewidths=0.8)  # fmt: skip
            ax.clabel(lines, fmt="%.0f°", fontsize=7)
        except (ValueError, RuntimeError):
            pass  # points on a line: no triangulation, the labelled points remain
    fig.colorbar(points, ax=ax, label="β (°)")
    # room for the points on the bounds and their labels
    for set_limits, values in ((ax.set_xlim, pairs["mu_s_pp"]), (ax.set_ylim, mu_r_mm)):
        if len(values):
            pad = 0.1 * (float(values.max() - values.min()) or 1.0)
            set_limits(float(values.min()) - pad, float(values.max()) + pad)
    ax.set_xlabel("μs particle–particle")
    ax.set_ylabel("μr particle–particle (mm)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


@dataclass(frozen=True)
class ReportInputs:
    """Everything docs/validation.md is written from."""

    source: str
    seeds: int
    points: list[StudyPoint]
    table: pd.DataFrame
    trend_rows: list[tuple[str, Any, str, bool]]
    readings: pd.DataFrame
    pairs: pd.DataFrame
    wall_s: float
    simulated_wall_s: float
    runs_behind: dict[str, float]


def report_lines(inputs: ReportInputs) -> list[str]:
    """docs/validation.md, line by line."""
    from demcal.validation import THESIS_BETA_DEG, TREND_Z, same_beta_pairs

    (source, seeds, points, table, trend_rows, readings, pairs, wall_s, simulated_wall_s,
     runs_behind) = (inputs.source, inputs.seeds, inputs.points, inputs.table,
                     inputs.trend_rows, inputs.readings, inputs.pairs, inputs.wall_s,
                     inputs.simulated_wall_s, inputs.runs_behind)  # fmt: skip
    n_runs = sum(len(p.cases) for p in points)
    agree = sum(1 for *_, same in trend_rows if same)
    lines = [
        "# Validation against the literature",
        "",
        "Written by `demcal study validate` (`make validate`) from runs of "
        f"`{source}`: {len(points)} settings × {seeds} seeds = {n_runs} runs "
        f"through the run cache. This call took {wall_s / 60:.1f} min of wall time, of which "
        f"{simulated_wall_s / 60:.1f} min were runs not already in the cache (run wall times "
        f"summed over the jobs). The {len(runs_behind)} distinct runs behind this report took "
        f"{sum(runs_behind.values()) / 60:.1f} min of run wall time when they were made.",
        "",
        "Every β below is a mean over seeds ± E = √(seed² + fit²) (demcal.uncertainty).",
        "",
        "## Trends against Zhou et al. (2002)",
        "",
        f"Sign agreement: **{agree} of {len(trend_rows)}**. A trend is a sign when the "
        f"weighted slope of β over the sweep is at least {TREND_Z:g} standard errors from zero.",
        "",
        "| parameter | values → β (°) | slope (° per unit) | demcal | Zhou | agree |",
        "|---|---|---|---|---|---|",
    ]
    for key, trend, theirs, same in trend_rows:
        part = table[table["key"] == key]
        cells = ", ".join(f"{v}: {cell(b, '.1f')} ± {cell(e, '.1f')}"
                          for v, b, e in zip(part["value"], part["beta_mean"], error_bars(part),
                                             strict=True))  # fmt: skip
        lines.append(f"| `{key}` | {cells} | {trend.slope:.3g} ± {trend.slope_stderr:.2g} | "
                     f"{trend.sign} | {theirs} | {'yes' if same else 'no'} |")  # fmt: skip
    lines += ["", "![β against each parameter](validation_sweeps.png)", ""]
    band = THESIS_UNCERTAINTY * THESIS_BETA_DEG
    lines += [
        "## Rolling-friction convention",
        "",
        f"The thesis measured {THESIS_BETA_DEG:g}° ± {band:.2f}° (±5.16 %) for the reference "
        "glass spheres. The same material with μr read each way:",
        "",
        "| convention | β (°) | seed ± | fit ± | E | n | within the thesis's band |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in table[table["key"] == "convention"].iterrows():
        beta = r["beta_mean"]
        within = abs(beta - THESIS_BETA_DEG) <= band if math.isfinite(beta) else False
        lines.append(f"| {r['value']} | {cell(beta)} | {cell(r['beta_stderr'])} | "
                     f"{cell(r['beta_fit_error'])} | {cell(r['beta_error'])} | {r['n_seeds']} | "
                     f"{'yes' if within else 'no'} |")  # fmt: skip
    spread = readings["beta"].max() - readings["beta"].min() if len(readings) else math.nan
    scatter = readings["sd"].mean() if len(readings) else math.nan
    lines += [
        "",
        "## Readings of the same heaps",
        "",
        f"The reference heaps (length convention, {seeds} seeds) read three ways. The reading "
        f"alone moves β by {cell(spread)}°; the seed scatter (sd) is about {cell(scatter)}°.",
        "",
        "| reading | β (°) | sd over seeds | n |",
        "|---|---|---|---|",
    ]
    for _, r in readings.iterrows():
        lines.append(f"| {r['reading']} | {cell(r['beta'])} | {cell(r['sd'])} | {r['n']} |")
    lines += [
        "",
        "## The μs–μr trade-off",
        "",
        f"{len(pairs)} friction pairs of the reference material are in the run cache (these "
        "sweeps and any calibration ladders run into the same `runs/`).",
        "",
    ]
    same = same_beta_pairs(pairs)
    if same:
        lines.append(
            f"{len(same)} couples of different pairs give the same β within the noise "
            "(two combined standard errors), so one measured angle does not fix one pair:"
        )
        lines.append("")
        for a, b in same[:12]:
            lines.append(
                f"- μs {a['mu_s_pp']:g}, μr {a['mu_r_pp'] * 1e3:g} mm: {a['beta']:.1f}° and "
                f"μs {b['mu_s_pp']:g}, μr {b['mu_r_pp'] * 1e3:g} mm: {b['beta']:.1f}°"
            )
    else:
        lines.append("No two of them that differ give the same β within the noise.")
    lines += [
        "",
        "![β over the friction plane](validation_iso_beta.png)",
        "",
        "| μs_pp | μr_pp (mm) | β (°) | ± stderr | n |",
        "|---|---|---|---|---|",
    ]
    for _, r in pairs.sort_values("beta").iterrows():
        lines.append(f"| {r['mu_s_pp']:g} | {r['mu_r_pp'] * 1e3:g} | {cell(r['beta'])} | "
                     f"{cell(r['stderr'])} | {int(r['n'])} |")  # fmt: skip
    lines += [
        "",
        "## Every setting",
        "",
        "| key | value | β (°) | seed ± | fit ± | E | n | statuses | wall s a run |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(f"| `{r['key']}` | {r['value']} | {cell(r['beta_mean'])} | "
                     f"{cell(r['beta_stderr'])} | {cell(r['beta_fit_error'])} | "
                     f"{cell(r['beta_error'])} | {r['n_seeds']} | {r['statuses']} | "
                     f"{r['wall_time_s']:.0f} |")  # fmt: skip
    return lines
