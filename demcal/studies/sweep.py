"""`demcal study sweep`: one-factor sweeps through the run cache, written to a study
folder (``sweep.csv``, ``sweep.png``, ``study.json``)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from demcal.case import Case
from demcal.core.atomic import write_text_atomic
from demcal.core.figures import pyplot, save_figure
from demcal.run.executor import Executor
from demcal.studies.study import (
    SUMMARY_COLUMNS,
    OnResult,
    StudyRequest,
    StudyRuns,
    make_points,
    run_points,
    study_folder,
    summarise,
    write_study_record,
)

# Axis label and scale of the keys a sweep figure knows; others are shown as they are.
SWEEP_AXES: dict[str, tuple[str, float]] = {
    "material.static_friction.pp": ("μs particle–particle", 1.0),
    "material.rolling_friction.pp": ("μr particle–particle (mm)", 1e3),
    "material.restitution.pp": ("restitution particle–particle", 1.0),
    "particles.density_kg_m3": ("density (kg/m³)", 1.0),
    "geometry.box_thickness_d": ("box thickness (grain diameters)", 1.0),
}


def sweep(
    case: Case,
    vary: list[tuple[str, list[Any]]],
    seeds: int,
    executor: Executor,
    on_result: OnResult | None = None,
) -> pd.DataFrame:
    """One-factor sweeps of each ``(key, values)`` around the case; a row per value.
    Every value is validated before anything runs."""
    points = [p for key, values in vary for p in make_points(case, key, values, seeds)]
    grouped = run_points(points, executor, on_result)
    rows = [summarise(p, r).columns() for p, r in zip(points, grouped, strict=True)]
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


def error_bars(part: pd.DataFrame) -> pd.Series:
    """E per setting, or the seed standard error where E is unknown (one seed: none)."""
    return part["beta_error"].fillna(part["beta_stderr"])


def plot_sweep(table: pd.DataFrame, path: Path) -> Path:
    """β against each varied key with error bars (`error_bars`), a panel per key, the
    axis in the key's unit (SWEEP_AXES)."""
    plt = pyplot()
    keys = list(dict.fromkeys(table["key"]))
    fig, axes = plt.subplots(1, len(keys), figsize=(3.6 * len(keys), 3.2), dpi=110, squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        part = table[table["key"] == key]
        label, scale = SWEEP_AXES.get(key, (key, 1.0))
        x = pd.to_numeric(part["value"], errors="coerce") * scale
        ax.errorbar(x, part["beta_mean"], yerr=error_bars(part).fillna(0), fmt="o-", capsize=3)
        ax.set_xlabel(label, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("β (°)")
    fig.tight_layout()
    return save_figure(fig, path)


@dataclass(frozen=True, kw_only=True)
class SweepRequest(StudyRequest):
    """What `demcal study sweep` was asked for: the keys and their values."""

    vary: tuple[tuple[str, tuple[Any, ...]], ...]


@dataclass(frozen=True)
class SweepOutcome:
    table: pd.DataFrame
    folder: Path


def run_sweep(
    request: SweepRequest, on_progress: Callable[[str], None] | None = None
) -> SweepOutcome:
    """Run (or reuse) every point of the sweep and write its study folder."""
    folder = request.folder("sweep")
    runs = StudyRuns(on_progress)
    vary = [(key, list(values)) for key, values in request.vary]
    with request.executor_pool() as pool:
        table = sweep(request.case, vary, request.seeds, pool, on_result=runs)
    with study_folder(folder):
        write_text_atomic(folder / "sweep.csv", table.to_csv(index=False, float_format="%.6g"))
        plot_sweep(table, folder / "sweep.png")
        write_study_record(folder, "sweep", request.case, runs.rows)
    return SweepOutcome(table=table, folder=folder)
