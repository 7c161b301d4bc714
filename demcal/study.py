"""Studies over many runs: one-factor sweeps, and the fidelity study (error against
run time). Every point goes through the run cache, so a point run before is free.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.case import Case, apply_override, case_from_dict
from demcal.errors import CaseError
from demcal.runner import run_case

RunCase = Callable[[Case], dict[str, Any]]
SWEEP_COLUMNS = [
    "key",
    "value",
    "beta_mean",
    "beta_stderr",
    "beta_sd",
    "n_seeds",
    "n_on_plate_mean",
    "wall_time_s",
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


def make_points(
    data: dict[str, Any], source: str, key: str, values: list[Any], seeds: int
) -> list[StudyPoint]:
    """Validate every value of ``key`` (and its seeds) before anything runs."""
    base = case_from_dict(data, source)
    points = []
    for value in values:
        cases = []
        for i in range(seeds):
            varied = apply_override(data, f"{key}={value}")
            varied = apply_override(varied, f"run.seed={base.run.seed + i}")
            cases.append(case_from_dict(varied, f"{source} with {key}={value}"))
        points.append(StudyPoint(key=key, value=_plain(value), cases=tuple(cases)))
    return points


def _plain(value: Any) -> Any:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return value
    return int(number) if number.is_integer() and "." not in str(value) else number


def run_points(
    points: list[StudyPoint],
    jobs: int,
    run: RunCase,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> list[list[dict[str, Any]]]:
    """Run every case of every point, ``jobs`` at a time; results in the same order."""
    tasks = [(p, c) for p in points for c in p.cases]
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [pool.submit(run, case) for _, case in tasks]
        results = []
        for (point, _), future in zip(tasks, futures, strict=True):
            result = future.result()
            if on_result is not None:
                on_result(point, result)
            results.append(result)
    grouped, i = [], 0
    for point in points:
        grouped.append(results[i : i + len(point.cases)])
        i += len(point.cases)
    return grouped


def summarise(point: StudyPoint, results: list[dict[str, Any]]) -> dict[str, Any]:
    """A sweep row: β mean, standard error and spread over the ok runs of one point."""
    betas = np.array([r["beta"] for r in results if r["status"] == "ok" and r["beta"] is not None])
    n = len(betas)
    sd = float(np.std(betas, ddof=1)) if n > 1 else math.nan
    plate = [r["n_on_plate"] for r in results if r["status"] == "ok" and r["n_on_plate"]]
    walls = [r["wall_time_s"] for r in results if not r.get("cached")] or [
        r["wall_time_s"] for r in results
    ]
    return {
        "key": point.key,
        "value": point.value,
        "beta_mean": float(betas.mean()) if n else math.nan,
        "beta_stderr": sd / math.sqrt(n) if n > 1 else math.nan,
        "beta_sd": sd,
        "n_seeds": n,
        "n_on_plate_mean": float(np.mean(plate)) if plate else math.nan,
        "wall_time_s": float(np.mean(walls)) if walls else math.nan,
        "statuses": json.dumps(dict(Counter(r["status"] for r in results)), sort_keys=True),
    }


def sweep(
    data: dict[str, Any],
    source: str,
    vary: list[tuple[str, list[Any]]],
    seeds: int,
    runs_dir: Path,
    jobs: int = 1,
    run: RunCase | None = None,
    on_result: Callable[[StudyPoint, dict[str, Any]], None] | None = None,
) -> pd.DataFrame:
    """One-factor sweeps of each ``(key, values)`` around the case; a row per value."""
    points = [p for key, values in vary for p in make_points(data, source, key, values, seeds)]
    grouped = run_points(points, jobs, run or (lambda case: run_case(case, runs_dir)), on_result)
    rows = [summarise(p, r) for p, r in zip(points, grouped, strict=True)]
    return pd.DataFrame(rows, columns=SWEEP_COLUMNS)


def plot_sweep(table: pd.DataFrame, path: Path) -> Path:
    """β against each varied key with standard-error bars, one panel per key."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(dict.fromkeys(table["key"]))
    fig, axes = plt.subplots(1, len(keys), figsize=(4.5 * len(keys), 3.6), dpi=110, squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        part = table[table["key"] == key]
        x = pd.to_numeric(part["value"], errors="coerce")
        ax.errorbar(x, part["beta_mean"], yerr=part["beta_stderr"].fillna(0), fmt="o-", capsize=3)
        ax.set_xlabel(key)
        ax.set_ylabel("β (°)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(path)
    return path
