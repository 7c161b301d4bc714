"""The validation's runs through its committed records (demcal.studies.run_records):
what is recorded is read, never run again; what is missing runs, within a budget of
minutes if one is given, and is recorded as it lands; what the budget leaves is named
on the page, row by row, with the runs it waits for."""

from __future__ import annotations

import concurrent.futures
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from demcal.case import Case
from demcal.run.executor import Executor
from demcal.run.result import RunResult
from demcal.studies.run_records import RunRecords, SeriesRecord, case_key
from demcal.studies.study import OnResult
from demcal.studies.validation.plan import Plan
from demcal.studies.validation.series import Series, beta_over_time


@dataclass
class RecordedRuns:
    """Every point's results (recorded, then run now), what still waits, what is stale."""

    runs: dict[str, list[RunResult]]
    waiting: dict[str, tuple[int, int]] = field(default_factory=dict)  # name: (have, asked)
    stale: list[str] = field(default_factory=list)  # "name seed N"


def run_with_records(
    the_plan: Plan,
    records: RunRecords,
    executor: Executor,
    budget_s: float | None = None,
    on_result: OnResult | None = None,
    in_cache: Callable[[Case], bool] = lambda _case: False,
) -> RecordedRuns:
    """Results for every point of ``the_plan``: from ``records`` where they hold the
    deck the case renders now, else run on ``executor`` (in plan order, no new run
    started past ``budget_s``, but one ``in_cache`` finished already is fetched whatever
    the budget) and recorded. A run is recorded when it went to its end
    (ok, or a reproducible failure: the same deck fails the same way); a crash is not."""
    found: dict[str, list[RunResult]] = {name: [] for name in the_plan.points}
    missing: list[tuple[str, Case, bool]] = []  # name, case, finished in the cache
    out = RecordedRuns(found)
    for name, point in the_plan.points.items():
        for case in point.cases:
            key = case_key(case)
            recorded = records.result(key)
            if recorded is not None:
                found[name].append(recorded)
                continue
            if records.stale(name, case.run.seed, key):
                out.stale.append(f"{name} seed {case.run.seed}")
            missing.append((name, case, in_cache(case)))
    started = time.monotonic()
    in_budget: Callable[[], bool] = (
        (lambda: True) if budget_s is None else (lambda: time.monotonic() - started < budget_s)
    )
    queue = sorted(missing, key=lambda m: not m[2])  # the cached first, else in plan order
    flight: dict[concurrent.futures.Future[RunResult], str] = {}
    while queue or flight:
        while queue and len(flight) < executor.slots and (queue[0][2] or in_budget()):
            name, case, _ = queue.pop(0)
            flight[executor.submit(case)] = name
        if not flight:
            break
        done, _ = concurrent.futures.wait(flight, return_when=concurrent.futures.FIRST_COMPLETED)
        for future in done:
            name = flight.pop(future)
            result = future.result()
            if result.run_key and (result.ok or result.reproducible):  # a LIGGGHTS run
                records.append(the_plan.parts[name], name, result, _series_of(name, result))
            found[name].append(result)
            if on_result is not None:
                on_result(the_plan.points[name], result)
    for name, point in the_plan.points.items():
        if len(found[name]) < len(point.cases):
            out.waiting[name] = (len(found[name]), len(point.cases))
    return out


def _series_of(name: str, result: RunResult) -> SeriesRecord | None:
    """β over time, measured from the run's snapshots while its dumps are at hand."""
    if not name.endswith(" series") or not result.ok:
        return None
    drawn = beta_over_time(result)
    if not math.isfinite(drawn.gates_at_s):
        return None
    return SeriesRecord(
        gates_s=drawn.gates_at_s, times_s=list(drawn.times_s), betas=list(drawn.betas)
    )


def series_of(records: RunRecords, result: RunResult) -> Series:
    """β over time of a run: from its record where it has one, else from its dumps."""
    kept = records.series(result)
    if kept is None:
        return beta_over_time(result)
    return Series(
        result.case.name, result.seed, kept.gates_s, tuple(kept.times_s), tuple(kept.betas)
    )
