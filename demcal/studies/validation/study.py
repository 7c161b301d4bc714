"""`demcal study validate` (`make validate`): demcal against the thesis (Santos 2013)
and Zhou et al. (2002), each compared in its own reading and with its coefficients
converted by its own model's definition, written to docs/validation.md.

All runs go through the run cache (a second call re-simulates nothing):

- the thesis material (`cases/thesis_spheres.yaml`, EDEM RVD coefficients) under each
  LIGGGHTS rolling model, read by chord and by fit, against 28.9° ± 1.49 and 602 of
  2000 spheres retained;
- Forma 1–4 under the thesis's conditions, by chord, against 28.9 / 48.4 / 46.2 /
  51.3°: the order and the spread;
- Zhou's trends in magnitude: β at both ends of each of his parameter ranges on
  `cases/zhou2002.yaml`, the change against his, as a ratio;
- the chains "why the numbers differ" for the thesis's 28.9° and Zhou's ≈ 28.1°;
- the thesis in LIGGGHTS terms: `cases/thesis_spheres.yaml` calibrated to 28.9° (chord).
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from demcal.calibrate.drivers.calibration import (
    CalibrationRequest,
    calibrate,
    default_out_dir,
    preflight,
)
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.case import load_case
from demcal.core.atomic import write_text_atomic, write_through_temporary
from demcal.core.folders import make_folder
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.output_paths import output_folder_files
from demcal.run.executor import RunFunction, make_executor
from demcal.run.result import RunResult
from demcal.run.rundir import RunDir
from demcal.studies.run_records import RunRecords
from demcal.studies.study import OnResult
from demcal.studies.validation.like import compared_reading
from demcal.studies.validation.plan import MODELS, NO_EFFECT_SEEDS, PARTS, plan
from demcal.studies.validation.published import (
    FORMA_CASES,
    FORMA_TARGETS,
    THESIS_BETA_DEG,
    THESIS_SHAPE_RUNS,
    ZHOU_BETA_DEG,
    ZHOU_SWEEPS,
    ZHOU_TIED_SWEEPS,
)
from demcal.studies.validation.readme import readme_markers, write_readme_table
from demcal.studies.validation.records import run_with_records, series_of
from demcal.studies.validation.report import ReportInputs, plot_validation, report_lines
from demcal.studies.validation.series import plot_beta_over_time
from demcal.studies.validation.tables import (
    CHORD,
    FIT,
    HALF_PLATE,
    Link,
    Magnitude,
    Measured,
    Step,
    chain,
    measured,
    zhou_ranges,
)

# What a chain's residual holds: the differences no LIGGGHTS run can switch off.
THESIS_RESIDUAL = (
    "not measurable in LIGGGHTS: EDEM RVD's torque direction (each grain's rotation, not the "
    "relative one) and EDEM's contact code, the thesis's screenshot chord"
)
ZHOU_RESIDUAL = (
    "not measurable here: his rolling torque's direction and code, his reading (his E is "
    "his own since 2026-12-20: `soft_particles yes`)"
)
FORMA_RESIDUAL = (
    "not measurable in LIGGGHTS: EDEM RVD's torque direction and contact code, the clump "
    "(the thesis gives no sphere centres), the thesis's screenshot reading"
)


RECORDS = Path("docs/records/validation")
# what `validate` writes into --docs, checked before it runs
DOC_FILES = (
    "validation.md",
    "validation.png",
    "beta_over_time.png",
    "valley_thesis_spheres_28.9deg.png",
)


@dataclass(frozen=True)
class ValidationRequest:
    zhou_csv: Path
    docs: Path = Path("docs")
    runs_dir: Path = Path("runs")
    jobs: int = 2
    seeds: int = 3
    forma_seeds: int = 3
    no_effect_seeds: int = NO_EFFECT_SEEDS  # his E against the floor, torsion at 4 d
    calibrate: bool = True
    calibration_dir: Path | None = None
    parts: tuple[str, ...] = PARTS
    # the committed run records read first and appended to (demcal.studies.run_records),
    # and the minutes within which missing runs are started (None: all of them)
    records: Path = RECORDS
    budget_min: float | None = None
    readme: Path | None = None  # its comparing table is made again from the runs


@dataclass(frozen=True)
class _Results:
    """The runs of every point of the plan, by name, read as a table asks."""

    runs: dict[str, list[RunResult]]

    def beta(self, name: str, reading: str) -> Measured:
        """β of a point in a reading (a point not run: no runs, asked 0)."""
        return measured(self.runs.get(name, []), reading)

    def zhou_end(self, sweeps: dict, symbol: str, which: str, prefix: str) -> Measured:
        """β at one end of one of Zhou's ranges: the base case where the range's end is
        the base, else that end's runs (none when it was not run)."""
        values = sweeps[symbol][1 if which == "low" else 2]
        return self.beta(f"{prefix} {symbol} {which}" if values else "zhou", FIT)


def _thesis_chain(results: _Results) -> tuple[list[Link], float]:
    """The thesis's 28.9° against demcal's, one measured change a row, and the residual."""
    beta, read = results.beta, HALF_PLATE  # the thesis's own reading for its spheres
    steps = [
        Step(
            "start",
            "glass_spheres: Zhou's lengths (LIGGGHTS 0.02 / 0.02), fit, epsd2, at rest",
            beta("glass_spheres", FIT),
        ),
        Step(
            "convention",
            "EDEM RVD coefficients 0.05 / 0.1 passed unchanged",
            beta("thesis epsd2", FIT),
        ),
        Step("reading", "fit → half-plate chord, the thesis's eq. 4.3", beta("thesis epsd2", read)),
        Step(
            "rolling model",
            "epsd2 → cdt, the LIGGGHTS model nearest EDEM RVD",
            beta("thesis cdt", read),
        ),
        Step(
            "scene", "demcal's default run → the careful setting", beta("thesis cdt careful", read)
        ),
        Step(
            "stopping time",
            "at rest → the thesis's 7 s (`run.protocol: thesis`)",
            beta("thesis cdt careful thesis", read),
        ),
    ]
    return chain(steps, THESIS_BETA_DEG)


def _forma_chain(results: _Results, name: str) -> tuple[list[Link], float]:
    """A thesis clump's angle against demcal's: the reading, then the stopping time."""
    reading = compared_reading(results.runs, name)
    steps = [
        Step(
            "start",
            f"{name}: Table 4.13's conditions, fit, epsd2, at rest",
            results.beta(f"{name} series", FIT),
        ),
        Step("reading", f"fit → {reading}", results.beta(f"{name} series", reading)),
        Step(
            "stopping time",
            f"at rest → the thesis's {THESIS_SHAPE_RUNS[name].end_time_s:g} s",
            results.beta(f"{name} thesis", reading),
        ),
    ]
    return chain(steps, THESIS_SHAPE_RUNS[name].beta)


def _zhou_chain(results: _Results) -> tuple[list[Link], float]:
    """Zhou's ≈ 28.1° against demcal's, one measured change a row, and the residual."""
    beta = results.beta
    steps = [
        Step("start", "zhou2002: his E 2.16e6 Pa, his lengths, fit, epsd2", beta("zhou", FIT)),
        Step(
            "rolling model",
            "epsd2 → cdt, the constant directional torque nearest his",
            beta("zhou cdt", FIT),
        ),
        Step("scene", "demcal's default run → the careful setting", beta("zhou cdt careful", FIT)),
    ]
    return chain(steps, ZHOU_BETA_DEG)


def validate(
    request: ValidationRequest,
    on_result: OnResult | None = None,
    run_point: RunFunction | None = None,
) -> Path:
    """Run (or reuse) every point of the parts asked for, calibrate the thesis material
    to 28.9° (chord) if asked, and write docs/validation.md with its figures; what a
    part not run would show is named as not run. ``run_point`` replaces LIGGGHTS for the
    report's own tests."""
    started = time.monotonic()
    # every input and output is checked before the first run
    zhou = zhou_ranges(request.zhou_csv, [*ZHOU_SWEEPS, *ZHOU_TIED_SWEEPS])
    output_folder_files(request.docs, DOC_FILES, "validation page file")
    if request.readme is not None:
        readme_markers(request.readme)
    # the calibration's folder matters only if the calibration may run now
    recorded_calibration = CalibrationDir(request.records / "calibration").summary_path.exists()
    may_calibrate = request.budget_min is None or request.budget_min > 0
    asked = request.calibrate and "calibration" in request.parts
    if asked and may_calibrate and not recorded_calibration:
        preflight(_thesis_request(request))
    the_plan = plan(request.seeds, request.forma_seeds, request.parts, request.no_effect_seeds)
    records = RunRecords.read(request.records)
    budget_s = None if request.budget_min is None else 60.0 * request.budget_min
    with make_executor("local", request.runs_dir, request.jobs, None, run_point) as executor:
        recorded = run_with_records(
            the_plan,
            records,
            executor,
            budget_s,
            on_result,
            lambda case: RunDir.of_case(case, request.runs_dir).result_path.is_file(),
        )
    results = _Results(recorded.runs)
    grouped = list(recorded.runs.values())
    magnitudes = {
        prefix: [
            Magnitude(
                zhou[s],
                results.zhou_end(sweeps, s, "low", prefix),
                results.zhou_end(sweeps, s, "high", prefix),
            )
            for s in sweeps
        ]
        for prefix, sweeps in (("zhou", ZHOU_SWEEPS), ("zhou tied", ZHOU_TIED_SWEEPS))
    }
    calibration = None
    if asked:
        calibration = _recorded_calibration(request, started, budget_s)
        if calibration is None:
            recorded.waiting["the thesis calibrated to 28.9° (chord)"] = (0, 1)
    chains = {
        "thesis": (*_thesis_chain(results), THESIS_RESIDUAL),
        **{
            n: (*_forma_chain(results, n), FORMA_RESIDUAL)
            for n in FORMA_TARGETS
            if n != "thesis_spheres"
        },
        "zhou": (*_zhou_chain(results), ZHOU_RESIDUAL),
    }
    inputs = ReportInputs(
        models={
            m: (results.beta(f"thesis {m}", CHORD), results.beta(f"thesis {m}", FIT))
            for m in MODELS
        },
        forma={
            n: results.beta(f"{n} thesis", compared_reading(results.runs, n)) for n in FORMA_TARGETS
        },
        forma_readings={
            n: {r: results.beta(f"{n} thesis", r) for r in (HALF_PLATE, CHORD)}
            for n in FORMA_TARGETS
        },
        magnitudes=magnitudes["zhou"],
        tied=magnitudes["zhou tied"],
        chains=chains,
        calibration=calibration,
        seeds=request.seeds,
        forma_seeds=request.forma_seeds,
        n_runs=sum(len(p.cases) for p in the_plan.points.values()),
        simulated_wall_s=sum(r.wall_time_s for g in grouped for r in g if not r.cached),
        behind_wall_s={r.run_key or r.run_dir: r.wall_time_s for g in grouped for r in g},
        wall_s=time.monotonic() - started,
        runs=results.runs,
        parts=request.parts,
        waiting=recorded.waiting,
        stale=recorded.stale,
        records=f"{request.records.parent.name}/{request.records.name}/",
    )
    page = _write_docs(request, inputs, calibration, records)
    if request.readme is not None:
        write_readme_table(request.readme, results.runs)
    return page


def _write_docs(
    request: ValidationRequest,
    inputs: ReportInputs,
    calibration: CalibrationSummary | None,
    records: RunRecords,
) -> Path:
    """docs/validation.md, its figure and the calibration's valley picture."""
    make_folder(request.docs, "docs folder")
    page, picture, over_time, valley_copy = (request.docs / name for name in DOC_FILES)
    plot_validation(inputs, picture)
    series = [
        drawn
        for n in FORMA_CASES
        if (runs := [r for r in inputs.runs.get(f"{n} series", []) if r.ok])
        and (drawn := series_of(records, runs[0])).times_s
    ]
    if series:
        chosen = {
            n: compared_reading(inputs.runs, n if n in THESIS_SHAPE_RUNS else "forma4")
            for n in FORMA_CASES
        }
        ends = {
            n: THESIS_SHAPE_RUNS.get(n, THESIS_SHAPE_RUNS["forma4"]).end_time_s for n in FORMA_CASES
        }
        plot_beta_over_time(series, ends, chosen, over_time)
    if calibration is not None:
        valley = CalibrationDir(Path(calibration.directory)).output("valley.png")
        if valley.exists():
            write_through_temporary(valley_copy, lambda tmp: shutil.copyfile(valley, tmp))
    write_text_atomic(page, "\n".join(report_lines(inputs)) + "\n")
    return page


def _thesis_request(request: ValidationRequest) -> CalibrationRequest:
    """`demcal calibrate thesis_spheres --target 28.9` through the same run cache."""
    case = load_case("thesis_spheres")
    return CalibrationRequest(
        case=case,
        target=THESIS_BETA_DEG,
        source="thesis_spheres",
        out_dir=request.calibration_dir or default_out_dir(case.name, THESIS_BETA_DEG),
        runs_dir=request.runs_dir,
        jobs=request.jobs,
    )


def _recorded_calibration(
    request: ValidationRequest, started: float, budget_s: float | None
) -> CalibrationSummary | None:
    """The thesis calibrated to 28.9°: its recorded summary (a copy of its sealed
    calibration.json under the records, read back typed), else run now if the budget
    has time left, and recorded; None if it waits."""
    kept = CalibrationDir(request.records / "calibration")
    if kept.summary_path.exists():
        return kept.read_summary()
    if budget_s is not None and time.monotonic() - started >= budget_s:
        return None
    summary = calibrate(_thesis_request(request))
    folder = CalibrationDir(Path(summary.directory))
    make_folder(kept.path, "run records folder")
    text = read_text(folder.summary_path, "calibration summary", MAX_TABLE_BYTES)
    write_text_atomic(kept.summary_path, text)
    return summary
