"""`make validate`: demcal against the literature, written to docs/validation.md.

From full-size runs of the reference case (cases/glass_spheres.yaml), all through the
run cache, so a second call re-simulates nothing:

- one-factor sweeps of μs_pp, μr_pp, restitution, density and box thickness (4 d to
  24 d, the grain count growing with the thickness so the bed keeps its height), the
  direction of each trend set beside Zhou et al. (2002)'s, with the sign agreement;
- the reference material under each rolling-friction convention (a length, as Zhou
  prints it; EDEM's dimensionless coefficient): which one reproduces the thesis's
  28.9° within its ±5.16 %;
- the readings side by side on the same heaps (two fit bands, the chord): how far the
  reading alone moves β, against the seed scatter;
- the μs–μr trade-off: every (μs_pp, μr_pp) pair of the reference material found in
  the run cache (sweeps and calibration ladders) with its β, as an iso-β plot.
"""

from __future__ import annotations

import csv
import json
import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.atomic import write_text_atomic
from demcal.case import apply_override, case_from_dict, read_case_data
from demcal.executor import Executor
from demcal.figures import pyplot, save_figure
from demcal.formatting import cell
from demcal.study import (
    THESIS_UNCERTAINTY,
    StudyPoint,
    make_points,
    run_points,
    seeded_point,
    summarise,
)
from demcal.uncertainty import beta_error

THESIS_BETA_DEG = 28.9  # Santos (2013), reference glass spheres
# The sweeps: case key → values (the reference value among them), and the row of
# zhou2002_dem_parameters.csv that gives Zhou's trend for it.
SWEEPS: dict[str, tuple[list[str], str]] = {
    "material.static_friction.pp": (["0.2", "0.4", "0.6"], "mu_s_pp"),
    "material.rolling_friction.pp": (["0.0", "0.05e-3", "0.1e-3"], "mu_r_pp"),
    "material.restitution.pp": (["0.2", "0.5", "0.8"], "e"),
    "particles.density_kg_m3": (["500", "2500", "5000"], "rho"),
}
THICKNESS_KEY = "geometry.box_thickness_d"
THICKNESSES_D = [4, 8, 16, 24]
CONVENTIONS = {
    "length_m (Zhou: 0.05 mm, 0.1 mm)": {"convention": "length_m", "pp": 0.05e-3, "pw": 0.1e-3},
    "edem (coefficient 0.05, 0.1)": {"convention": "edem", "pp": 0.05, "pw": 0.1},
}
# A trend is a sign only when the fitted slope across the sweep is at least this many
# standard errors from zero; less is "flat".
TREND_Z = 2.0
# Zhou's angle range is a trend when its ends differ by more than this (degrees).
ZHOU_FLAT_DEG = 2.0


@dataclass(frozen=True)
class Trend:
    sign: str  # "+", "−" or "flat"
    slope: float  # degrees per unit of the key
    slope_stderr: float


def trend_of(values: list[float], means: list[float], errors: list[float]) -> Trend:
    """The sign of β's trend over a sweep: a weighted least-squares line through the
    means (weights 1/E², E floored at 0.1°); "flat" when the slope is within TREND_Z
    standard errors of zero."""
    x = np.asarray(values, dtype=float)
    y = np.asarray(means, dtype=float)
    e = np.maximum(np.nan_to_num(np.asarray(errors, dtype=float), nan=1.0), 0.1)
    keep = np.isfinite(y)
    x, y, e = x[keep], y[keep], e[keep]
    if len(x) < 2 or np.ptp(x) == 0:
        return Trend("flat", math.nan, math.nan)
    w = 1.0 / e**2
    xm, ym = np.average(x, weights=w), np.average(y, weights=w)
    sxx = np.sum(w * (x - xm) ** 2)
    slope = float(np.sum(w * (x - xm) * (y - ym)) / sxx)
    stderr = float(math.sqrt(1.0 / sxx))
    if abs(slope) < TREND_Z * stderr:
        return Trend("flat", slope, stderr)
    return Trend("+" if slope > 0 else "−", slope, stderr)


def zhou_trends(path: Path) -> dict[str, str]:
    """Zhou's trend sign per symbol from zhou2002_dem_parameters.csv: ``a to b`` in
    degrees over the range (the sign of b − a, flat within ZHOU_FLAT_DEG), ``a +- b``
    is flat."""
    out = {}
    with open(path, newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            text = (row.get("angle_range_deg") or "").strip()
            ends = re.fullmatch(r"([\d.]+)\s*to\s*([\d.]+)", text)
            if ends:
                change = float(ends[2]) - float(ends[1])
                out[row["symbol"]] = (
                    "flat" if abs(change) <= ZHOU_FLAT_DEG else ("+" if change > 0 else "−")
                )
            elif "+-" in text:
                out[row["symbol"]] = "flat"
    return out


def thickness_points(data: dict[str, Any], source: str, seeds: int) -> list[StudyPoint]:
    """Box thickness 4 d … 24 d, the count scaled with it (the bed keeps its height)."""
    base = case_from_dict(data, source)
    points = []
    for thickness in THICKNESSES_D:
        scaled = apply_override(data, f"{THICKNESS_KEY}={thickness}")
        count = round(base.particles.count * thickness / base.geometry.box_thickness_d)
        scaled = apply_override(scaled, f"particles.count={count}")
        label = f"{source} with {THICKNESS_KEY}={thickness}"
        points.append(seeded_point(scaled, label, THICKNESS_KEY, thickness, seeds))
    return points


def convention_points(data: dict[str, Any], source: str, seeds: int) -> list[StudyPoint]:
    points = []
    for label, rolling in CONVENTIONS.items():
        changed = data
        for name, value in rolling.items():
            changed = apply_override(changed, f"material.rolling_friction.{name}={value}")
        points.append(seeded_point(changed, f"{source} ({label})", "convention", label, seeds))
    return points


def readings_table(results: list[dict[str, Any]]) -> pd.DataFrame:
    """β under each reading on the same heaps: mean, seed sd and n per reading."""
    names = list(dict.fromkeys(n for r in results for n in (r.get("readings") or {})))
    rows = []
    for name in names:
        betas = [r["readings"][name]["beta"] for r in results
                 if "beta" in (r.get("readings") or {}).get(name, {})]  # fmt: skip
        error = beta_error(betas)
        rows.append({"reading": name, "beta": error.mean, "sd": error.sd, "n": error.n})
    return pd.DataFrame(rows, columns=["reading", "beta", "sd", "n"])


def friction_pairs(runs_dir: Path, reference: dict[str, Any]) -> pd.DataFrame:
    """Every ok run in the cache of the reference case but for its friction pair: mean β
    per (μs_pp, μr_pp), with its seed count and standard error."""

    def without_friction(case: dict[str, Any]) -> dict[str, Any]:
        material = {k: v for k, v in case["material"].items()
                    if k not in ("static_friction", "rolling_friction")}  # fmt: skip
        run = {k: v for k, v in case["run"].items() if k != "seed"}
        return {**case, "material": material, "run": run, "calibration": None, "name": None}

    wanted = without_friction(reference)
    rows = []
    for path in runs_dir.glob("*/result.json"):
        try:
            result = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        case = result.get("case")
        if result.get("status") != "ok" or not isinstance(case, dict):
            continue
        try:
            same = without_friction(case) == wanted
        except (KeyError, TypeError):
            continue
        rf = case["material"]["rolling_friction"]
        if same and rf["convention"] == reference["material"]["rolling_friction"]["convention"]:
            rows.append({"mu_s_pp": case["material"]["static_friction"]["pp"],
                         "mu_r_pp": rf["pp"], "beta": result["beta"]})  # fmt: skip
    if not rows:
        return pd.DataFrame(columns=["mu_s_pp", "mu_r_pp", "beta", "n", "stderr"])
    frame = pd.DataFrame(rows)
    grouped = frame.groupby(["mu_s_pp", "mu_r_pp"])["beta"]
    table = grouped.agg(beta="mean", n="count", sd="std").reset_index()
    table["stderr"] = table["sd"] / np.sqrt(table["n"])
    return table.drop(columns="sd")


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


# Axis label and scale of each swept key in the sweep figure.
SWEEP_AXES: dict[str, tuple[str, float]] = {
    "material.static_friction.pp": ("μs particle–particle", 1.0),
    "material.rolling_friction.pp": ("μr particle–particle (mm)", 1e3),
    "material.restitution.pp": ("restitution particle–particle", 1.0),
    "particles.density_kg_m3": ("density (kg/m³)", 1.0),
    THICKNESS_KEY: ("box thickness (grain diameters)", 1.0),
}


def plot_sweeps(table: pd.DataFrame, path: Path) -> Path:
    plt = pyplot()
    keys = list(dict.fromkeys(table["key"]))
    fig, axes = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 3.0), dpi=100,
                             squeeze=False)  # fmt: skip
    for ax, key in zip(axes[0], keys, strict=True):
        part = table[table["key"] == key]
        label, scale = SWEEP_AXES.get(key, (key, 1.0))
        x = pd.to_numeric(part["value"]) * scale
        ax.errorbar(x, part["beta_mean"], yerr=_error(part).fillna(0),
                    fmt="o-", capsize=3)  # fmt: skip
        ax.set_xlabel(label, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("β (°)")
    fig.tight_layout()
    return save_figure(fig, path)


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


def _error(part: pd.DataFrame) -> pd.Series:
    """E per setting, or the seed standard error where E is unknown."""
    return part["beta_error"].fillna(part["beta_stderr"])


def validate(
    case_path: Path,
    zhou_csv: Path,
    docs: Path,
    executor: Executor,
    runs_dir: Path,
    seeds: int = 3,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> Path:
    """Run (or reuse) every point and write docs/validation.md and its figures."""
    started = time.monotonic()
    data = read_case_data(case_path)
    source = str(case_path)
    sweep_points = [p for key, (values, _) in SWEEPS.items()
                    for p in make_points(data, source, key, values, seeds)]  # fmt: skip
    points = [*sweep_points, *thickness_points(data, source, seeds),
              *convention_points(data, source, seeds)]  # fmt: skip
    grouped = run_points(points, executor, on_result)
    rows = [summarise(p, r) for p, r in zip(points, grouped, strict=True)]
    table = pd.DataFrame(rows)
    sweeps = table[table["key"] != "convention"]
    zhou = zhou_trends(zhou_csv)
    symbols = {key: symbol for key, (_, symbol) in SWEEPS.items()} | {THICKNESS_KEY: "w"}
    trend_rows = []
    for key, part in sweeps.groupby("key", sort=False):
        trend = trend_of(list(pd.to_numeric(part["value"])), list(part["beta_mean"]),
                         list(_error(part)))  # fmt: skip
        theirs = zhou.get(symbols[key], "?")
        trend_rows.append((key, trend, theirs, trend.sign == theirs))
    reference_results = grouped[next(i for i, p in enumerate(points) if p.key == "convention")]
    readings = readings_table(reference_results)
    pairs = friction_pairs(runs_dir.resolve(), case_from_dict(data, source).model_dump(mode="json"))
    docs.mkdir(parents=True, exist_ok=True)
    plot_sweeps(sweeps, docs / "validation_sweeps.png")
    plot_iso_beta(pairs, docs / "validation_iso_beta.png")
    simulated = sum(r["wall_time_s"] for results in grouped for r in results if not r.get("cached"))
    # every distinct run behind the report, cached or not: the cost of an empty cache
    behind = {r["run_dir"]: r["wall_time_s"] for results in grouped for r in results}
    lines = _report_lines(case_path, seeds, points, table, trend_rows, readings, pairs,
                          time.monotonic() - started, simulated, behind)  # fmt: skip
    path = docs / "validation.md"
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def _report_lines(
    case_path: Path,
    seeds: int,
    points: list[StudyPoint],
    table: pd.DataFrame,
    trend_rows: list[tuple[str, Trend, str, bool]],
    readings: pd.DataFrame,
    pairs: pd.DataFrame,
    wall_s: float,
    simulated_wall_s: float,
    runs_behind: dict[str, float],
) -> list[str]:
    n_runs = sum(len(p.cases) for p in points)
    agree = sum(1 for *_, same in trend_rows if same)
    lines = [
        "# Validation against the literature",
        "",
        "Written by `make validate` (demcal.validation) from runs of "
        f"`{case_path.name}`: {len(points)} settings × {seeds} seeds = {n_runs} runs "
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
                          for v, b, e in zip(part["value"], part["beta_mean"], _error(part),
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


def main() -> int:
    """``python -m demcal.validation [--jobs N] [--runs DIR] [--seeds N] [--docs DIR]``."""
    import argparse

    from demcal.executor import LocalExecutor
    from demcal.paths import package_data_dir
    from demcal.runner import run_case

    root = Path(__file__).resolve().parent.parent
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--case", type=Path, default=package_data_dir("cases") / "glass_spheres.yaml"
    )
    parser.add_argument("--zhou", type=Path, default=root / "tests" / "data" / "reference"
                        / "zhou2002_dem_parameters.csv")  # fmt: skip
    parser.add_argument("--docs", type=Path, default=root / "docs")
    parser.add_argument("--runs", type=Path, default=Path("runs"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()

    def progress(point: StudyPoint, result: dict[str, Any]) -> None:
        beta = result["beta"]
        shown = f"{beta:.2f}°" if beta is not None else result["status"]
        print(f"{point.key}={point.value} seed {result['seed']}: {shown}"
              f"{' (cached)' if result.get('cached') else ''}", flush=True)  # fmt: skip

    with LocalExecutor(lambda case: run_case(case, args.runs), args.jobs) as executor:
        path = validate(args.case, args.zhou, args.docs, executor, args.runs, args.seeds, progress)
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
