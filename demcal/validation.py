"""`demcal study validate` (`make validate`): demcal against the literature, written
to docs/validation.md.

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
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.atomic import write_text_atomic
from demcal.case import Case
from demcal.executor import Executor
from demcal.result import RunResult
from demcal.rundir import finished_runs
from demcal.study import OnResult, StudyPoint, make_points, run_points, seeded_point, summarise
from demcal.sweep import error_bars, plot_sweep
from demcal.uncertainty import beta_error
from demcal.validation_report import TREND_Z, ReportInputs, plot_iso_beta, report_lines

# The sweeps: case key → values (the reference value among them), and the row of
# zhou2002_dem_parameters.csv that gives Zhou's trend for it.
SWEEPS: dict[str, tuple[list[float], str]] = {
    "material.static_friction.pp": ([0.2, 0.4, 0.6], "mu_s_pp"),
    "material.rolling_friction.pp": ([0.0, 0.05e-3, 0.1e-3], "mu_r_pp"),
    "material.restitution.pp": ([0.2, 0.5, 0.8], "e"),
    "particles.density_kg_m3": ([500.0, 2500.0, 5000.0], "rho"),
}
THICKNESS_KEY = "geometry.box_thickness_d"
THICKNESSES_D = [4, 8, 16, 24]
CONVENTIONS = {
    "length_m (Zhou: 0.05 mm, 0.1 mm)": {"convention": "length_m", "pp": 0.05e-3, "pw": 0.1e-3},
    "edem (coefficient 0.05, 0.1)": {"convention": "edem", "pp": 0.05, "pw": 0.1},
}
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


def thickness_points(case: Case, seeds: int) -> list[StudyPoint]:
    """Box thickness 4 d … 24 d, the count scaled with it (the bed keeps its height)."""
    points = []
    for thickness in THICKNESSES_D:
        count = round(case.particles.count * thickness / case.geometry.box_thickness_d)
        scaled = case.with_values({THICKNESS_KEY: thickness, "particles.count": count})
        points.append(seeded_point(scaled, THICKNESS_KEY, thickness, seeds))
    return points


def convention_points(case: Case, seeds: int) -> list[StudyPoint]:
    """The case's material under each rolling-friction convention of CONVENTIONS."""
    return [
        seeded_point(
            case.with_values({"material.rolling_friction": rolling}), "convention", label, seeds
        )
        for label, rolling in CONVENTIONS.items()
    ]


def readings_table(results: list[RunResult]) -> pd.DataFrame:
    """β under each reading on the same heaps: mean, seed sd and n per reading."""
    names = list(dict.fromkeys(n for r in results for n in (r.readings or {})))
    rows = []
    for name in names:
        betas = [
            angles.beta
            for r in results
            if (angles := (r.readings or {}).get(name)) is not None and angles.beta is not None
        ]
        error = beta_error(betas)
        rows.append({"reading": name, "beta": error.mean, "sd": error.sd, "n": error.n})
    return pd.DataFrame(rows, columns=["reading", "beta", "sd", "n"])


def _without_friction(case: Case) -> dict[str, Any]:
    data = case.model_dump(mode="json", exclude={"name", "calibration"})
    for key in ("static_friction", "rolling_friction"):
        data["material"].pop(key)
    data["material"]["rolling_friction_convention"] = case.material.rolling_friction.convention
    data["run"].pop("seed")
    return data


def friction_pairs(runs: list[RunResult], reference: Case) -> pd.DataFrame:
    """Every ok run of the reference case but for its friction pair (its
    rolling-friction convention the same): mean β per (μs_pp, μr_pp), with its seed
    count and standard error."""
    wanted = _without_friction(reference)
    rows = [
        {"mu_s_pp": m.static_friction.pp, "mu_r_pp": m.rolling_friction.pp, "beta": r.beta}
        for r in runs
        if r.beta is not None
        and _without_friction(r.case) == wanted
        and (m := r.case.material) is not None
    ]
    if not rows:
        return pd.DataFrame(columns=["mu_s_pp", "mu_r_pp", "beta", "n", "stderr"])
    frame = pd.DataFrame(rows)
    grouped = frame.groupby(["mu_s_pp", "mu_r_pp"])["beta"]
    table = grouped.agg(beta="mean", n="count", sd="std").reset_index()
    table["stderr"] = table["sd"] / np.sqrt(table["n"])
    return table.drop(columns="sd")


def validate(
    case: Case,
    zhou_csv: Path,
    docs: Path,
    executor: Executor,
    runs_dir: Path,
    seeds: int = 3,
    on_result: OnResult | None = None,
    source: str = "",
) -> Path:
    """Run (or reuse) every point and write docs/validation.md and its figures."""
    started = time.monotonic()
    sweep_points = [
        p for key, (values, _) in SWEEPS.items() for p in make_points(case, key, values, seeds)
    ]
    points = [*sweep_points, *thickness_points(case, seeds), *convention_points(case, seeds)]
    grouped = run_points(points, executor, on_result)
    table = pd.DataFrame([summarise(p, r) for p, r in zip(points, grouped, strict=True)])
    sweeps = table[table["key"] != "convention"]
    zhou = zhou_trends(zhou_csv)
    symbols = {key: symbol for key, (_, symbol) in SWEEPS.items()} | {THICKNESS_KEY: "w"}
    trend_rows = []
    for key, part in sweeps.groupby("key", sort=False):
        values = list(pd.to_numeric(part["value"]))
        trend = trend_of(values, list(part["beta_mean"]), list(error_bars(part)))
        theirs = zhou.get(symbols[key], "?")
        trend_rows.append((key, trend, theirs, trend.sign == theirs))
    reference_results = grouped[next(i for i, p in enumerate(points) if p.key == "convention")]
    readings = readings_table(reference_results)
    pairs = friction_pairs(finished_runs(runs_dir.resolve()), case)
    docs.mkdir(parents=True, exist_ok=True)
    plot_sweep(sweeps, docs / "validation_sweeps.png")
    plot_iso_beta(pairs, docs / "validation_iso_beta.png")
    simulated = sum(r.wall_time_s for results in grouped for r in results if not r.cached)
    # every distinct run behind the report, cached or not: the cost of an empty cache
    behind = {r.run_dir: r.wall_time_s for results in grouped for r in results}
    lines = report_lines(
        ReportInputs(source or case.name, seeds, points, table, trend_rows, readings, pairs,
                     time.monotonic() - started, simulated, behind)
    )  # fmt: skip
    path = docs / "validation.md"
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path
