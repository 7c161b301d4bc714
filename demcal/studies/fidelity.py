"""`demcal study fidelity`: the error in β against run time, knob by knob, around the
most careful setting, written to a study folder (``fidelity.csv``, ``fidelity.png``,
``fidelity.md``, ``study.json``)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.case import Case
from demcal.core.atomic import write_text_atomic
from demcal.core.figures import pyplot, save_figure
from demcal.core.formatting import cell
from demcal.run.executor import Executor
from demcal.studies.study import (
    OnResult,
    PointSummary,
    StudyRequest,
    StudyRuns,
    run_points,
    seeded_point,
    study_folder,
    summarise,
    write_study_record,
)

# The knobs that trade accuracy for run time, and their most careful value (the
# reference setting). Particle-count scaling is its own axis (`scale`): the box length,
# plate width and grain count shrink together, thickness and heights stay. `fixed_end_s`
# replaces the rest rule by a fixed end time, as the thesis ran (7 s for spheres).
# The rest checks are also the thermo output (`run.rest.check_interval_s`); a time series
# dump (`run.snapshot_interval_s`) costs output only, its careful value is none.
# A knob's values, the most careful first; None is "none" (no fixed end, no series).
# The careful time step is 0.2 T_R, the default until 2026-12: 0.1 T_R gave the same β
# (0.44° apart, within 1.1° of noise, 3 seeds each; docs/fidelity_glass_spheres.md of
# that date) at twice the cost. The careful bed is rained and settled for a fixed time,
# the careful rest rule waits for the last grain to stop (`kinetic`).
Knobs = dict[str, tuple[list[Any], Any]]
FIDELITY_KNOBS: Knobs = {
    "run.time_step_fraction": ([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 0.2),
    "run.bed": (["rain", "pack"], "rain"),
    "run.settle": (["fixed_time", "still"], "fixed_time"),
    "run.rest.rule": (["kinetic", "heap"], "kinetic"),
    "run.rest.ke_ratio": ([1.0e-5, 1.0e-4, 1.0e-3], 1.0e-5),
    "run.rest.hold_time_s": ([0.25, 0.5, 1.0], 1.0),
    "fixed_end_s": ([None, 5, 7, 10], None),
    "run.rest.check_interval_s": ([0.02, 0.05, 0.1], 0.02),
    "run.snapshot_interval_s": ([None, 0.1, 1.0], None),
    "mpi_ranks": ([1, 2], 1),
    "scale": ([0.5, 0.75, 1.0], 1.0),
}
# The careful setting of the knobs the faster defaults changed: demcal's defaults until
# 2026-12, the reference every fidelity study of them is judged against.
CAREFUL_SETTING: dict[str, Any] = {
    key: FIDELITY_KNOBS[key][1]
    for key in ("run.time_step_fraction", "run.bed", "run.settle", "run.rest.rule")
}
# Santos (2013): ±1 pixel (1.31 %) and random packing (5 %) combined.
THESIS_UNCERTAINTY = math.hypot(1.31, 5.0) / 100.0
FIDELITY_COLUMNS = [
    "knob",
    "value",
    "wall_time_s",
    "simulated_time_s",
    "steps",
    "beta_mean",
    "beta_stderr",
    "beta_sd",
    "error_deg",
    "error_stderr",
    "n_seeds",
    "statuses",
]


def scaled(case: Case, factor: float) -> Case:
    """The case with its box length, plate width and grain count scaled by ``factor``."""
    g, count = case.geometry, case.particles.count
    return case.with_values(
        {
            "geometry.box_length_d": g.box_length_d * factor,
            "geometry.plate_width_d": g.plate_width_d * factor,
            "particles.count": max(1, round(count * factor)),
        },
        f"{case.name} scaled by {factor:g}",
    )


def knob_case(case: Case, knob: str, value: Any) -> Case:
    """The case with one knob set (``scale`` and ``fixed_end_s`` are knobs of their own)."""
    if knob == "scale":
        return scaled(case, float(value))
    if knob == "fixed_end_s":
        if value is None:
            return case
        return case.with_values({"run.rest.rule": "fixed_time", "run.max_time_s": float(value)})
    return case.with_values({knob: value}, f"{case.name} with {knob} {value!r}")


def _label(value: Any) -> Any:
    return "none" if value is None else value


def fidelity(
    case: Case,
    seeds: int,
    executor: Executor,
    knobs: Knobs | None = None,
    on_result: OnResult | None = None,
    reference_seeds: int | None = None,
) -> tuple[pd.DataFrame, PointSummary]:
    """Error of each cheaper setting against the most careful one.

    The first row is the case as given (``default``); the others change one knob of
    it. The reference and the default get ``reference_seeds`` seeds (2× ``seeds``
    unless given), every other row ``seeds``. Returns the table and the reference row.
    Every setting is validated first.
    """
    both = reference_seeds or 2 * seeds
    knobs = knobs or FIDELITY_KNOBS
    careful = case
    for knob, (_, value) in knobs.items():
        careful = knob_case(careful, knob, value)
    reference = seeded_point(careful, "reference", "", both)
    # the case as given (demcal's defaults) with as many seeds as the reference
    default = seeded_point(case, "default", "as given", both)
    labelled = [default] + [
        seeded_point(knob_case(case, knob, value), knob, _label(value), seeds)
        for knob, (values, _) in knobs.items()
        for value in values
    ]
    everything = [reference, *labelled]
    grouped = run_points(everything, executor, on_result)
    ref = summarise(reference, grouped[0])
    rows = []
    for point, results in zip(labelled, grouped[1:], strict=True):
        row = summarise(point, results)
        b = row.beta
        rows.append(
            {
                "knob": point.key,
                "value": point.value,
                "wall_time_s": row.wall_time_s,
                "simulated_time_s": row.simulated_time_s,
                "steps": row.steps,
                "beta_mean": b.mean,
                "beta_stderr": b.scatter,
                "beta_sd": b.sd,
                "error_deg": abs(b.mean - ref.beta.mean),
                "error_stderr": math.hypot(
                    np.nan_to_num(b.scatter), np.nan_to_num(ref.beta.scatter)
                ),
                "n_seeds": b.n,
                "statuses": row.columns()["statuses"],
            }
        )
    return pd.DataFrame(rows, columns=FIDELITY_COLUMNS), ref


def cheapest_within_scatter(table: pd.DataFrame, reference: PointSummary) -> dict[str, Any] | None:
    """The fastest setting whose error is within the seed scatter of the reference (sd)
    and within two standard errors of zero: an error below the noise is not an error."""
    scatter = reference.beta.sd
    ok = table[
        (table["error_deg"] <= np.nan_to_num(scatter, nan=0.0))
        | (table["error_deg"] <= 2.0 * table["error_stderr"])
    ]
    if ok.empty:
        return None
    return ok.sort_values("wall_time_s").iloc[0].to_dict()


def plot_fidelity(table: pd.DataFrame, reference: PointSummary, path: Path) -> Path:
    """Error against wall time (log axis) per knob, with the thesis's ±5.16 % band."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    band = THESIS_UNCERTAINTY * reference.beta.mean
    ax.axhspan(0, band, color="tab:green", alpha=0.12, label=f"thesis ±5.16 % ({band:.1f}°)")
    if math.isfinite(reference.beta.sd):
        ax.axhline(reference.beta.sd, color="0.4", ls="--", lw=1, label="seed scatter (sd)")
    for knob, part in table.groupby("knob", sort=False):
        ax.errorbar(
            part["wall_time_s"],
            part["error_deg"],
            yerr=part["error_stderr"],
            fmt="o-",
            capsize=3,
            label=knob,
        )
        for _, row in part.iterrows():
            ax.annotate(
                str(row["value"]),
                (row["wall_time_s"], row["error_deg"]),
                fontsize=7,
                textcoords="offset points",
                xytext=(3, 3),
            )
    ax.set_xscale("log")
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel("|β − β_ref| (°)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, path)


NUMBERS = ("beta_mean", "beta_stderr", "error_deg", "error_stderr")


def fidelity_markdown(table: pd.DataFrame, reference: PointSummary, case_name: str) -> str:
    """fidelity.md: the reference, the table, and the cheapest setting within the scatter."""
    lines = [
        f"# Fidelity study of {case_name}",
        "",
        f"Reference (most careful setting, {reference.beta.n} seeds): "
        f"β = {reference.beta.mean:.2f} ± {reference.beta.scatter:.2f}° "
        f"(seed scatter sd {reference.beta.sd:.2f}°), {reference.wall_time_s:.0f} s a run, "
        f"{cell(reference.steps / 1e3, '.0f')} k steps.",
        "",
        "Wall times are means over the runs as they were measured (a loaded machine blurs "
        "them); steps are LIGGGHTS time steps a run, a cost that load does not change.",
        "",
        "| knob | value | wall s | simulated s | k steps | β | ± | error | ± | n | statuses |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        cells = [cell(r[k], ".2f") for k in NUMBERS]
        lines.append(
            f"| {r['knob']} | {r['value']} | {r['wall_time_s']:.0f} | "
            f"{cell(r['simulated_time_s'], '.2f')} | {cell(r['steps'] / 1e3, '.0f')} | "
            + " | ".join(cells)
            + f" | {r['n_seeds']} | {r['statuses']} |"
        )
    lines += ["", cheapest_sentence(table, reference, bold="**")]
    lines += ["", "![error against wall time](fidelity.png)", ""]
    return "\n".join(lines)


def cheapest_sentence(table: pd.DataFrame, reference: PointSummary, bold: str = "") -> str:
    """The fidelity study's conclusion in one sentence."""
    best = cheapest_within_scatter(table, reference)
    if best is None:
        return "No cheaper setting stays within the seed scatter of the reference."
    return (
        f"Cheapest setting within the seed scatter: {bold}{best['knob']} = {best['value']}{bold} "
        f"({best['wall_time_s']:.0f} s a run, error {best['error_deg']:.2f} ± "
        f"{best['error_stderr']:.2f}°)."
    )


@dataclass(frozen=True, kw_only=True)
class FidelityRequest(StudyRequest):
    """What `demcal study fidelity` was asked for: the knobs (default FIDELITY_KNOBS)."""

    knobs: Knobs | None = None
    reference_seeds: int | None = None  # of the reference and the default; None: 2× seeds


@dataclass(frozen=True)
class FidelityOutcome:
    table: pd.DataFrame
    reference: PointSummary
    folder: Path

    @property
    def markdown(self) -> Path:
        return self.folder / "fidelity.md"


def run_fidelity(
    request: FidelityRequest, on_progress: Callable[[str], None] | None = None
) -> FidelityOutcome:
    """Run (or reuse) every setting of the fidelity study and write its study folder."""
    case = request.case
    folder = request.folder("fidelity")
    runs = StudyRuns(on_progress)
    with request.executor_pool() as pool:
        table, reference = fidelity(
            case, request.seeds, pool, request.knobs, runs, request.reference_seeds
        )
    with study_folder(folder):
        write_text_atomic(folder / "fidelity.csv", table.to_csv(index=False, float_format="%.6g"))
        plot_fidelity(table, reference, folder / "fidelity.png")
        write_text_atomic(folder / "fidelity.md", fidelity_markdown(table, reference, case.name))
        conclusion = cheapest_sentence(table, reference)
        write_study_record(folder, "fidelity", case, runs.rows, reference.columns(), conclusion)
    return FidelityOutcome(table=table, reference=reference, folder=folder)
