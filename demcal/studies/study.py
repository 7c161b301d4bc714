"""What every study over many runs shares: its points (a setting and its seeds), running
them through an executor and the run cache (a point run before is free), the row
that summarises a point, and the study folder's ``study.json``.

The studies themselves are `demcal.studies.sweep`, `demcal.studies.fidelity` and
`demcal.studies.validation.study`.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from demcal.case import Case
from demcal.core.errors import SetupError, UsageError
from demcal.core.folders import make_folder
from demcal.core.numbers import MAX_SEEDS, check_count
from demcal.core.output_paths import output_dir
from demcal.core.record_fields import finite_or_none
from demcal.core.record_file import write_record
from demcal.measure.bed import OBSERVABLES, observable_columns
from demcal.measure.flow import FLOW_OBSERVABLES, flow_columns
from demcal.measure.uncertainty import BETA_COLUMNS, BetaError, beta_error
from demcal.run.executor import Executor, ExecutorKind, make_executor
from demcal.run.result import RunResult
from demcal.studies.record import (
    STUDY_NAME,
    STUDY_SCHEMA_VERSION,
    StudyRecord,
    StudyReference,
    StudyRun,
)

SUMMARY_COLUMNS = [
    "key",
    "value",
    *BETA_COLUMNS,
    *(
        f"{name}_{part}"
        for name in (*OBSERVABLES, *FLOW_OBSERVABLES)
        for part in ("mean", "stderr")
    ),
    "n_on_plate_mean",
    "wall_time_s",
    "simulated_time_s",
    "steps",
    "statuses",
]


@dataclass(frozen=True, kw_only=True)
class StudyRequest:
    """What every study command is asked for: the case, seeds, and where runs go."""

    case: Case
    seeds: int = 3
    out_dir: Path | None = None
    runs_dir: Path = Path("runs")
    jobs: int = 1
    executor: ExecutorKind = "local"
    scheduler: str | None = None

    def folder(self, kind: str) -> Path:
        """The study folder: ``out_dir``, or studies/NAME_KIND; it and the runs folder
        are checked (UsageError) before any run starts."""
        output_dir(self.runs_dir)
        return output_dir(self.out_dir or Path("studies") / f"{self.case.name}_{kind}")

    def executor_pool(self) -> Executor:
        return make_executor(self.executor, self.runs_dir, self.jobs, self.scheduler)


@dataclass(frozen=True)
class StudyPoint:
    """One setting of a study: a label (key and value) and its cases, one per seed."""

    key: str
    value: Any
    cases: tuple[Case, ...]


OnResult = Callable[[StudyPoint, RunResult], None]


def seeded_point(case: Case, key: str, value: Any, seeds: int) -> StudyPoint:
    """A study point: ``case`` at ``seeds`` consecutive seeds from its own (at most
    MAX_SEEDS: each is a run, and a count past it is refused before anything is built)."""
    try:
        check_count("seeds", seeds, 1, MAX_SEEDS)
    except ValueError as error:
        raise UsageError(str(error)) from None
    first = case.run.seed
    cases = tuple(case.with_values({"run.seed": first + i}) for i in range(seeds))
    return StudyPoint(key=key, value=value, cases=cases)


def make_points(case: Case, key: str, values: list[Any], seeds: int) -> list[StudyPoint]:
    """A point per value of ``key``; every value (and seed) is validated before anything
    runs (CaseError names the key and the value)."""
    return [
        seeded_point(case.with_values({key: v}, f"{case.name} with {key} {v!r}"), key, v, seeds)
        for v in values
    ]


def run_points(
    points: list[StudyPoint], executor: Executor, on_result: OnResult | None = None
) -> list[list[RunResult]]:
    """Run every case of every point on the executor; results grouped by point."""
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


@dataclass(frozen=True)
class PointSummary:
    """One study point over its runs: β's error over the ok runs (mean, standard error,
    sd, the flank fits' error and the two combined; demcal.measure.uncertainty), the
    run's other numbers' means and standard errors (demcal.measure.bed), the grains on
    the plate, the cost (wall time, simulated time, steps) and the runs' statuses."""

    key: str
    value: Any
    beta: BetaError
    observables: dict[str, float]  # <name>_mean and <name>_stderr of each observable
    n_on_plate_mean: float
    wall_time_s: float
    simulated_time_s: float
    steps: float
    statuses: dict[str, int]

    def columns(self) -> dict[str, Any]:
        """The point as a table row (SUMMARY_COLUMNS, and the observables')."""
        return {
            "key": self.key,
            "value": self.value,
            **self.beta.columns(),
            **self.observables,
            "n_on_plate_mean": self.n_on_plate_mean,
            "wall_time_s": self.wall_time_s,
            "simulated_time_s": self.simulated_time_s,
            "steps": self.steps,
            "statuses": json.dumps(self.statuses, sort_keys=True),
        }


def summarise(point: StudyPoint, results: list[RunResult]) -> PointSummary:
    """A point's summary over its runs (`PointSummary`)."""
    ok = [r for r in results if r.ok and r.beta is not None]
    error = beta_error([r.beta for r in ok if r.beta is not None], [r.beta_fit_stderr for r in ok])
    plate = [r.n_on_plate for r in ok if r.n_on_plate]
    walls = [r.wall_time_s for r in results if not r.cached] or [r.wall_time_s for r in results]
    # steps are the cost a noisy machine cannot blur: wall time varies run to run
    timed = [r for r in results if r.simulated_time_s and r.time_step_s]
    return PointSummary(
        key=point.key,
        value=point.value,
        beta=error,
        observables=observable_columns([r.bed for r in ok if r.bed is not None])
        | flow_columns([r.flow for r in results if r.flow is not None]),
        n_on_plate_mean=_mean(plate),
        wall_time_s=_mean(walls),
        simulated_time_s=_mean([r.simulated_time_s or 0.0 for r in timed]),
        steps=_mean([(r.simulated_time_s or 0.0) / r.time_step_s for r in timed]),
        statuses=dict(Counter(r.status for r in results)),
    )


def _mean(values: list[float] | list[int]) -> float:
    return float(np.mean(values)) if values else math.nan


def run_row(point: StudyPoint, result: RunResult) -> StudyRun:
    """One run of a study, as study.json lists it."""
    value = point.value
    return StudyRun(
        key=point.key,
        value=list(value) if isinstance(value, tuple) else value,
        seed=result.seed,
        status=result.status,
        beta=finite_or_none(result.beta),
        wall_time_s=finite_or_none(result.wall_time_s),
        cached=result.cached,
        run_dir=result.run_dir,
        shear_friction=None if result.shear is None else result.shear.steady_friction,
    )


class StudyRuns:
    """Collects every run of a study for study.json, and tells each as it finishes."""

    def __init__(self, on_progress: Callable[[str], None] | None = None) -> None:
        self.rows: list[StudyRun] = []
        self.on_progress = on_progress

    def __call__(self, point: StudyPoint, result: RunResult) -> None:
        if self.on_progress is not None:
            shown = (
                f"{result.beta:.2f}°"
                if result.beta is not None
                else f"μ_eff {result.shear.steady_friction:.3f}"
                if result.shear is not None
                else result.status
            )
            cached = " (cached)" if result.cached else ""
            self.on_progress(f"{point.key}={point.value} seed {result.seed}: {shown}{cached}")
        self.rows.append(run_row(point, result))


@contextmanager
def study_folder(folder: Path) -> Iterator[Path]:
    """Create a study folder and turn a failed write into one SetupError."""
    try:
        make_folder(folder, "study folder")
        yield folder
    except OSError as error:
        raise SetupError(f"{folder}: cannot write the study ({error.strerror})") from None


def write_study_record(
    folder: Path,
    kind: str,
    case: Case,
    runs: list[StudyRun],
    reference: Mapping[str, Any] | None = None,
    conclusion: str | None = None,
) -> None:
    """study.json: the case, every run and its directory, for `demcal report`; typed on
    the way out and sealed, as `demcal report` will read it back."""
    record = StudyRecord(
        case_name=case.name,
        case=case.model_dump(mode="json", exclude_defaults=True),
        reference=StudyReference.model_validate(finite(dict(reference))) if reference else None,
        conclusion=conclusion,
        runs=runs,
        run_dirs=[r.run_dir for r in runs if r.run_dir],
    )
    write_record(folder / STUDY_NAME, kind, STUDY_SCHEMA_VERSION, record)


def finite(value: Any) -> Any:
    """NaN and infinity as null, so that a table is strict JSON."""
    if isinstance(value, float):
        return finite_or_none(value)
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite(v) for v in value]
    return value
