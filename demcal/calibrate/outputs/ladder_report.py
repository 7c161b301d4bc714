"""Tables and plots of a calibration: ladder.csv, report.md and its PNG."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd

from demcal.calibrate.ladder.rungs import Outcome, Rung
from demcal.calibrate.record.summary import CalibrationSummary, uncertainty_line
from demcal.core.atomic import write_text_atomic
from demcal.core.figures import pyplot, save_figure
from demcal.core.formatting import cell
from demcal.core.text import escaped
from demcal.measure.uncertainty import BETA_COLUMNS

LADDER_COLUMNS = [
    "rung",
    "role",
    "placed_by",
    "accepted",
    "mu_s_pp",
    "mu_r_pp",
    "mu_s_pw",
    "mu_r_pw",
    *BETA_COLUMNS,
    "failed_runs",
    "wall_time_s",
]


def ladder_table(rungs: list[Rung], wall_values: Any) -> pd.DataFrame:
    """One row per measured rung (the thesis tables 4.2–4.8, produced by the tool)."""
    rows = []
    for rung in rungs:
        s = rung.stats
        mu_s_pw, mu_r_pw = wall_values(s.point)
        rows.append(
            {
                "rung": rung.index,
                "role": rung.role,
                "placed_by": "surrogate" if rung.surrogate else "ladder",
                "accepted": rung.accepted,
                "mu_s_pp": s.point.mu_s,
                "mu_r_pp": s.point.mu_r,
                "mu_s_pw": mu_s_pw,
                "mu_r_pw": mu_r_pw,
                **s.error.columns(),
                "failed_runs": s.failed,
                "wall_time_s": s.wall_s,
            }
        )
    return pd.DataFrame(rows, columns=LADDER_COLUMNS)


def _by_surrogate(row: pd.Series) -> str:
    return " (surrogate)" if row.get("placed_by") == "surrogate" else ""


def write_ladder_csv(path: Path, table: pd.DataFrame) -> None:
    write_text_atomic(path, table.to_csv(index=False, float_format="%.6g"))


def plot_ladder(path: Path, table: pd.DataFrame, target: float, tolerance: float) -> None:
    """β per rung with error bars (E, or the standard error where E is unknown) and
    the target band (PNG)."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    band = tolerance if math.isfinite(tolerance) else 0.5
    ax.axhspan(
        target - band, target + band, color="tab:green", alpha=0.15, label="target ± tolerance"
    )
    ax.axhline(target, color="tab:green", lw=1)
    stderr = table["beta_error"].fillna(table["beta_stderr"]).fillna(0.0)
    for accepted, colour, label in (
        (True, "tab:blue", "accepted rung"),
        (False, "tab:grey", "other"),
    ):
        part = table[table["accepted"] == accepted]
        ax.errorbar(
            part["rung"],
            part["beta_mean"],
            yerr=stderr[part.index],
            fmt="o",
            color=colour,
            capsize=3,
            label=label,
        )
    for _, row in table.iterrows():
        ax.annotate(
            f"{row['mu_s_pp']:.3g}/{row['mu_r_pp']:.3g}",
            (row["rung"], row["beta_mean"]),
            textcoords="offset points",
            xytext=(4, -12),
            fontsize=7,
        )
    ax.set_xlabel("rung (labels: μs_pp / μr_pp)")
    ax.xaxis.get_major_locator().set_params(integer=True)  # rungs are counted, not measured
    ax.set_ylabel("β (°)")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def _beta_line(summary: CalibrationSummary) -> str:
    """β with its 95 % interval (a converged answer), then its one-sigma parts."""
    parts = (
        f"one standard error E = √(seed² + fit²) = {cell(summary.beta_error)}°: seed "
        f"scatter ± {cell(summary.beta_stderr)}, flank fits ± {cell(summary.beta_fit_error)}"
    )
    if summary.beta_interval_deg is None:
        return f"- β = {cell(summary.beta)}° ({parts})"
    return (
        f"- β = {cell(summary.beta)} ± {cell(summary.beta_interval_deg)}° "
        f"({summary.beta_basis}, 95 %); over the answer's own {summary.n_seeds} seeds, {parts}"
    )


def calibration_markdown(
    summary: CalibrationSummary, table: pd.DataFrame, outcome: Outcome, plot_name: str
) -> str:
    """report.md of a calibration."""
    lines = [
        f"# Calibration of {summary.case} to β = {summary.target:g}°",
        "",
        f"**{summary.status}**: {outcome.message}",
        "",
        f"- friction: μs_pp {summary.mu_s_pp:g}, μr_pp {summary.mu_r_pp:g}, "
        f"μs_pw {summary.mu_s_pw:g}, μr_pw {summary.mu_r_pw:g} "
        f"(rolling friction convention `{summary.rolling_friction_convention}`)",
        _beta_line(summary),
        f"- {uncertainty_line(summary)}",
        f"- LIGGGHTS runs executed: {summary.runs} ({summary.ladder_runs} for the "
        f"answer, {summary.valley_runs} checking the valley); wall time "
        f"{summary.wall_time_s:.0f} s; a role marked (surrogate) is a rung the surrogate "
        "placed where it predicted the target",
        f"- calibrated case: `{summary.calibrated_case}`",
        *(f"- warning: {w}" for w in summary.warnings),
        "",
        f"![ladder]({plot_name})",
        "",
        "| rung | role | accepted | μs_pp | μr_pp | μs_pw | μr_pw | β | ± seeds | ± fit | E |"
        " n | failed |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        lines.append(
            f"| {r['rung']} | {r['role']}{_by_surrogate(r)} | {'yes' if r['accepted'] else ''} | "
            f"{r['mu_s_pp']:.4g} | {r['mu_r_pp']:.4g} | {r['mu_s_pw']:.4g} | {r['mu_r_pw']:.4g} | "
            f"{cell(r['beta_mean'])} | {cell(r['beta_stderr'])} | {cell(r['beta_fit_error'])} | "
            f"{cell(r['beta_error'])} | {r['n_seeds']} | "
            f"{r['failed_runs']} |"
        )
    valley = [v for v in summary.valley if v.role == "valley"]
    lines += [
        "",
        "## The valley",
        "",
        "One angle fixes a line in the (μs, μr) plane, not a point: every pair on the line "
        "below is predicted to give the target as well (a Gaussian process fitted to every "
        "run of this material in the run cache; `valley.csv`).",
        "",
        "![the valley](valley.png)",
        "",
        "| μs_pp | μr_pp | predicted sd (°) | check | β measured | n |",
        "|---|---|---|---|---|---|",
    ]
    rows = [
        f"| {v.mu_s_pp:.4g} | {v.mu_r_pp:.4g} | {cell(v.predicted_beta_sd_deg)} "
        f"| {v.check} | {cell(v.measured_beta_deg)} | {v.seeds} |"
        for v in valley
    ]
    lines += rows or ["No valley: too few distinct pairs of this material yet."]
    # each entry is one line: a path or message in it is escaped, never a line of its own
    return "\n".join(escaped(line) for line in lines) + "\n"
