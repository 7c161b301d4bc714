"""Studies over many runs: one-factor sweeps, and the fidelity study (error against
run time). Every point goes through the run cache, so a point run before is free.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.atomic import write_text_atomic
from demcal.case import Case, apply_override, case_from_dict
from demcal.errors import CaseError
from demcal.executor import Executor
from demcal.figures import pyplot, save_figure
from demcal.formatting import cell
from demcal.uncertainty import beta_error

STUDY_NAME = "study.json"
SWEEP_COLUMNS = [
    "key",
    "value",
    "beta_mean",
    "beta_stderr",
    "beta_sd",
    "beta_fit_error",
    "beta_error",
    "n_seeds",
    "n_on_plate_mean",
    "wall_time_s",
    "simulated_time_s",
    "steps",
    "statuses",
]


@dataclass(frozen=True)
class StudyPoint:
    """One setting of a study: a label, the overrides that make it, its cases by seed."""

    key: str
    value: Any
    cases: tuple[Case, ...]


def parse_vary(text: str) -> tuple[str, list[Any]]:
    """``KEY=V1,V2,...`` into the key and its values (each read as YAML)."""
    if "=" not in text:
        raise CaseError(f"--vary {text!r}: expected KEY=V1,V2,...")
    key, _, raw = text.partition("=")
    values = [v.strip() for v in raw.split(",") if v.strip()]
    if not values:
        raise CaseError(f"--vary {text!r}: no values")
    return key.strip(), values


def seeded_point(data: dict[str, Any], source: str, key: str, value: Any, seeds: int) -> StudyPoint:
    """A study point: the case ``data`` at ``seeds`` consecutive seeds, validated."""
    first = case_from_dict(data, source).run.seed
    cases = tuple(
        case_from_dict(apply_override(data, f"run.seed={first + i}"), source) for i in range(seeds)
    )
    return StudyPoint(key=key, value=_plain(value), cases=cases)


def make_points(
    data: dict[str, Any], source: str, key: str, values: list[Any], seeds: int
) -> list[StudyPoint]:
    """Validate every value of ``key`` (and its seeds) before anything runs."""
    case_from_dict(data, source)
    return [
        seeded_point(apply_override(data, f"{key}={v}"), f"{source} with {key}={v}", key, v, seeds)
        for v in values
    ]


def _plain(value: Any) -> Any:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return value
    return int(number) if number.is_integer() and "." not in str(value) else number


def run_points(
    points: list[StudyPoint],
    executor: Executor,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> list[list[dict[str, Any]]]:
    """Run every case of every point on the executor; results in the same order."""
    tasks = [(p, c) for p in points for c in p.cases]
    futures = [executor.submit(case) for _, case in tasks]
    results = []
    try:
        for (point, _), future in zip(tasks, futures, strict=True):
            result = future.result()
            if on_result is not None:
                on_result(point, result)
            results.append(result)
    finally:
        for future in futures:
            future.cancel()
    grouped, i = [], 0
    for point in points:
        grouped.append(results[i : i + len(point.cases)])
        i += len(point.cases)
    return grouped


def summarise(point: StudyPoint, results: list[dict[str, Any]]) -> dict[str, Any]:
    """A sweep row: β mean, standard error and spread over the ok runs of one point,
    the flank fits' error of the mean and the two combined (demcal.uncertainty)."""
    ok = [r for r in results if r["status"] == "ok" and r["beta"] is not None]
    error = beta_error([r["beta"] for r in ok], [r.get("beta_fit_stderr") for r in ok])
    plate = [r["n_on_plate"] for r in results if r["status"] == "ok" and r["n_on_plate"]]
    walls = [r["wall_time_s"] for r in results if not r.get("cached")] or [
        r["wall_time_s"] for r in results
    ]
    # steps are the cost a noisy machine cannot blur: wall time varies run to run
    timed = [r for r in results if r.get("simulated_time_s") and r.get("time_step_s")]
    return {
        "key": point.key,
        "value": point.value,
        "beta_mean": error.mean,
        "beta_stderr": error.scatter,
        "beta_sd": error.sd,
        "beta_fit_error": error.fit,
        "beta_error": error.combined,
        "n_seeds": error.n,
        "n_on_plate_mean": float(np.mean(plate)) if plate else math.nan,
        "wall_time_s": float(np.mean(walls)) if walls else math.nan,
        "simulated_time_s": _mean([r["simulated_time_s"] for r in timed]),
        "steps": _mean([r["simulated_time_s"] / r["time_step_s"] for r in timed]),
        "statuses": json.dumps(dict(Counter(r["status"] for r in results)), sort_keys=True),
    }


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


def sweep(
    data: dict[str, Any],
    source: str,
    vary: list[tuple[str, list[Any]]],
    seeds: int,
    executor: Executor,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> pd.DataFrame:
    """One-factor sweeps of each ``(key, values)`` around the case; a row per value."""
    points = [p for key, values in vary for p in make_points(data, source, key, values, seeds)]
    grouped = run_points(points, executor, on_result)
    rows = [summarise(p, r) for p, r in zip(points, grouped, strict=True)]
    return pd.DataFrame(rows, columns=SWEEP_COLUMNS)


def plot_sweep(table: pd.DataFrame, path: Path) -> Path:
    """β against each varied key with error bars (E = √(seed² + fit²)), a panel per key."""
    plt = pyplot()

    keys = list(dict.fromkeys(table["key"]))
    fig, axes = plt.subplots(1, len(keys), figsize=(4.5 * len(keys), 3.6), dpi=110, squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        part = table[table["key"] == key]
        x = pd.to_numeric(part["value"], errors="coerce")
        error = part["beta_error"].fillna(part["beta_stderr"]).fillna(0)
        ax.errorbar(x, part["beta_mean"], yerr=error, fmt="o-", capsize=3)
        ax.set_xlabel(key)
        ax.set_ylabel("β (°)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


# The knobs that trade accuracy for run time, and their most careful value (the
# reference setting). Particle-count scaling is its own axis (`scale`): the box length,
# plate width and grain count shrink together, thickness and heights stay. `fixed_end_s`
# replaces the rest rule by a fixed end time, as the thesis ran (7 s for spheres).
# The rest checks are also the thermo output (`run.rest.check_interval_s`); a time series
# dump (`run.snapshot_interval_s`) costs output only, its careful value is none.
FIDELITY_KNOBS: dict[str, tuple[list[str], str]] = {
    "run.time_step_fraction": (["0.1", "0.2", "0.3", "0.4", "0.5"], "0.1"),
    "run.rest.ke_ratio": (["1.0e-5", "1.0e-4", "1.0e-3"], "1.0e-5"),
    "run.rest.hold_time_s": (["0.25", "0.5", "1.0"], "1.0"),
    "fixed_end_s": (["none", "5", "7", "10"], "none"),
    "run.rest.check_interval_s": (["0.02", "0.05", "0.1"], "0.02"),
    "run.snapshot_interval_s": (["null", "0.1", "1.0"], "null"),
    "mpi_ranks": (["1", "2"], "1"),
    "scale": (["0.5", "0.75", "1.0"], "1.0"),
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


def scaled(data: dict[str, Any], factor: float) -> dict[str, Any]:
    """The case with its box length, plate width and grain count scaled by ``factor``."""
    base = case_from_dict(data)
    g, count = base.geometry, base.particles.count
    out = apply_override(data, f"geometry.box_length_d={g.box_length_d * factor!r}")
    out = apply_override(out, f"geometry.plate_width_d={g.plate_width_d * factor!r}")
    return apply_override(out, f"particles.count={max(1, round(count * factor))}")


def _knob_data(data: dict[str, Any], knob: str, value: str) -> dict[str, Any]:
    if knob == "scale":
        return scaled(data, float(value))
    if knob == "fixed_end_s":
        if value == "none":
            return data
        fixed = apply_override(data, "run.rest.rule=fixed_time")
        return apply_override(fixed, f"run.max_time_s={value}")
    return apply_override(data, f"{knob}={value}")


def fidelity(
    data: dict[str, Any],
    source: str,
    seeds: int,
    executor: Executor,
    knobs: dict[str, tuple[list[str], str]] | None = None,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Error of each cheaper setting against the most careful one (2× the seeds).

    Returns the table and the reference row. Every setting is validated first.
    """
    knobs = knobs or FIDELITY_KNOBS
    if case_from_dict(data, source).particles.is_clump:
        knobs = {k: v for k, v in knobs.items() if k != "mpi_ranks"}  # clumps are serial
    reference_data = data
    for knob, (_, careful) in knobs.items():
        reference_data = _knob_data(reference_data, knob, careful)
    reference = seeded_point(reference_data, f"{source} (reference)", "reference", "", 2 * seeds)
    labelled = [
        seeded_point(
            _knob_data(data, knob, value), f"{source} with {knob}={value}", knob, value, seeds
        )
        for knob, (values, _) in knobs.items()
        for value in values
    ]
    everything = [reference, *labelled]
    grouped = run_points(everything, executor, on_result)
    ref = summarise(reference, grouped[0])
    rows = []
    for point, results in zip(labelled, grouped[1:], strict=True):
        row = summarise(point, results)
        error = abs(row["beta_mean"] - ref["beta_mean"])
        rows.append(
            {
                "knob": point.key,
                "value": point.value,
                "wall_time_s": row["wall_time_s"],
                "simulated_time_s": row["simulated_time_s"],
                "steps": row["steps"],
                "beta_mean": row["beta_mean"],
                "beta_stderr": row["beta_stderr"],
                "beta_sd": row["beta_sd"],
                "error_deg": error,
                "error_stderr": math.hypot(
                    np.nan_to_num(row["beta_stderr"]), np.nan_to_num(ref["beta_stderr"])
                ),
                "n_seeds": row["n_seeds"],
                "statuses": row["statuses"],
            }
        )
    return pd.DataFrame(rows, columns=FIDELITY_COLUMNS), ref


def cheapest_within_scatter(
    table: pd.DataFrame, reference: dict[str, Any]
) -> dict[str, Any] | None:
    """The fastest setting whose error is within the seed scatter of the reference (sd)
    and within two standard errors of zero: an error below the noise is not an error."""
    scatter = reference["beta_sd"]
    ok = table[
        (table["error_deg"] <= np.nan_to_num(scatter, nan=0.0))
        | (table["error_deg"] <= 2.0 * table["error_stderr"])
    ]
    if ok.empty:
        return None
    return ok.sort_values("wall_time_s").iloc[0].to_dict()


def plot_fidelity(table: pd.DataFrame, reference: dict[str, Any], path: Path) -> Path:
    """Error against wall time (log axis) per knob, with the thesis's ±5.16 % band."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    band = THESIS_UNCERTAINTY * reference["beta_mean"]
    ax.axhspan(0, band, color="tab:green", alpha=0.12, label=f"thesis ±5.16 % ({band:.1f}°)")
    if math.isfinite(reference["beta_sd"]):
        ax.axhline(reference["beta_sd"], color="0.4", ls="--", lw=1, label="seed scatter (sd)")
    for knob, part in table.groupby("knob", sort=False):
        ax.errorbar(part["wall_time_s"], part["error_deg"], yerr=part["error_stderr"],
                    fmt="o-", capsize=3, label=knob)  # fmt: skip
        for _, row in part.iterrows():
            ax.annotate(str(row["value"]), (row["wall_time_s"], row["error_deg"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3))  # fmt: skip
    ax.set_xscale("log")
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel("|β − β_ref| (°)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, path)


NUMBERS = ("beta_mean", "beta_stderr", "error_deg", "error_stderr")


def fidelity_markdown(table: pd.DataFrame, reference: dict[str, Any], case_name: str) -> str:
    """fidelity.md: the reference, the table, and the cheapest setting within the scatter."""
    lines = [
        f"# Fidelity study of {case_name}",
        "",
        f"Reference (most careful setting, {reference['n_seeds']} seeds): "
        f"β = {reference['beta_mean']:.2f} ± {reference['beta_stderr']:.2f}° "
        f"(seed scatter sd {reference['beta_sd']:.2f}°), {reference['wall_time_s']:.0f} s a run, "
        f"{cell(reference['steps'] / 1e3, '.0f')} k steps.",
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


def cheapest_sentence(table: pd.DataFrame, reference: dict[str, Any], bold: str = "") -> str:
    """The fidelity study's conclusion in one sentence."""
    best = cheapest_within_scatter(table, reference)
    if best is None:
        return "No cheaper setting stays within the seed scatter of the reference."
    return (
        f"Cheapest setting within the seed scatter: {bold}{best['knob']} = {best['value']}{bold} "
        f"({best['wall_time_s']:.0f} s a run, error {best['error_deg']:.2f} ± "
        f"{best['error_stderr']:.2f}°)."
    )


def run_row(point: StudyPoint, result: dict[str, Any]) -> dict[str, Any]:
    """One run of a study, as study.json lists it."""
    return {
        "key": point.key,
        "value": point.value,
        "seed": result.get("seed"),
        "status": result.get("status"),
        "beta": result.get("beta"),
        "wall_time_s": result.get("wall_time_s"),
        "cached": bool(result.get("cached")),
        "run_dir": result.get("run_dir"),
    }


def write_study_record(
    folder: Path,
    kind: str,
    data: dict[str, Any],
    runs: list[dict[str, Any]],
    reference: dict[str, Any] | None = None,
    conclusion: str | None = None,
) -> None:
    """study.json: the case, every run and its directory, for `demcal report`."""
    record = {
        "kind": kind,
        "case_name": case_from_dict(data).name,
        "case": data,
        "reference": reference,
        "conclusion": conclusion,
        "runs": runs,
        "run_dirs": [r["run_dir"] for r in runs if r.get("run_dir")],
    }
    text = json.dumps(_finite(record), indent=2, allow_nan=False, default=str)
    write_text_atomic(folder / STUDY_NAME, text + "\n")


def _finite(value: Any) -> Any:
    """NaN and infinity as null, so that study.json is strict JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value
