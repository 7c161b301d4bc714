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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from demcal.calibrate.calibration import CalibrationRequest, calibrate, default_out_dir
from demcal.calibrate.folder import CalibrationDir
from demcal.calibrate.summary import CalibrationSummary
from demcal.case import Case, load_case
from demcal.core.atomic import write_text_atomic
from demcal.run.executor import RunFunction, make_executor
from demcal.run.result import RunResult
from demcal.studies.fidelity import CAREFUL_SETTING
from demcal.studies.published import (
    FORMA_CASES,
    FORMA_TARGETS,
    THESIS_BETA_DEG,
    ZHOU_BETA_DEG,
    ZHOU_SWEEPS,
    ZHOU_TIED_SWEEPS,
)
from demcal.studies.study import OnResult, StudyPoint, run_points, seeded_point
from demcal.studies.validation_report import ReportInputs, plot_validation, report_lines
from demcal.studies.validation_tables import (
    CHORD,
    FIT,
    Link,
    Magnitude,
    Measured,
    Step,
    chain,
    measured,
    zhou_ranges,
)

# η_r of epsd and epsd3: Ai et al. (2011) recommend 0.3 for the viscous rolling damping.
ROLLING_DAMPING = {"pp": 0.3, "pw": 0.3}
MODELS: dict[str, dict[str, Any]] = {
    "epsd2": {},
    "cdt": {},
    "epsd": {"viscous_damping": ROLLING_DAMPING},
    "epsd3": {"viscous_damping": ROLLING_DAMPING},  # stiffness 2.25: epsd's own
}
# What a chain's residual holds: the differences no LIGGGHTS run can switch off.
THESIS_RESIDUAL = (
    "not measurable in LIGGGHTS: EDEM RVD's torque direction (each grain's rotation, not the "
    "relative one) and EDEM's contact code, the thesis's screenshot chord"
)
ZHOU_RESIDUAL = (
    "not measurable here: his E = 2.16e6 Pa (below LIGGGHTS' floor), his rolling torque's "
    "direction and code, his reading"
)


@dataclass(frozen=True)
class ValidationRequest:
    zhou_csv: Path
    docs: Path = Path("docs")
    runs_dir: Path = Path("runs")
    jobs: int = 2
    seeds: int = 3
    forma_seeds: int = 2
    calibrate: bool = True
    calibration_dir: Path | None = None


@dataclass
class Plan:
    """Every point of the study by name, in the order they are run."""

    points: dict[str, StudyPoint] = field(default_factory=dict)

    def add(self, name: str, case: Case, seeds: int) -> None:
        self.points[name] = seeded_point(case, "validation", name, seeds)


def with_model(case: Case, model: str) -> Case:
    rolling = case.material.rolling_friction.model_dump(mode="json")
    rolling.update({"model": model, "viscous_damping": None, **MODELS[model]})
    return case.with_values({"material.rolling_friction": rolling}, f"{case.name} {model}")


def careful(case: Case) -> Case:
    """The case at the careful setting (demcal.studies.fidelity: the old, slower defaults)."""
    return case.with_values(dict(CAREFUL_SETTING), f"{case.name} careful")


# The parts of the validation, cheapest first: a call may run some of them (``--parts``)
# and its report names the rest as not run. Hours on 2 cores from an empty cache:
# spheres ≈ 1, zhou ≈ 1, shapes ≈ 8 (24 clump runs of 10–30 min), zhou_sweeps ≈ 4.
PARTS = ("spheres", "zhou", "shapes", "zhou_sweeps", "calibration")
# Snapshots of the runs that draw β over time (docs/beta_over_time.png), simulated s.
SNAPSHOT_INTERVAL_S = 0.25
WIDE_BOX = ZHOU_SWEEPS["w"][2]  # 24 d thick, 12 000 grains
TORSION = {"material.rolling_friction.torsion_torque": True}


def series(case: Case) -> Case:
    """The case at rest with snapshots every SNAPSHOT_INTERVAL_S (the same trajectory:
    a dump changes nothing of the run)."""
    return case.with_values({"run.snapshot_interval_s": SNAPSHOT_INTERVAL_S}, f"{case.name} series")


def thesis_protocol(case: Case) -> Case:
    """The case stopped at the thesis's end time (`run.protocol: thesis`)."""
    return case.with_values({"run.protocol": "thesis"}, f"{case.name} thesis protocol")


def plan(seeds: int, forma_seeds: int, parts: tuple[str, ...] = PARTS) -> Plan:
    thesis, zhou = load_case("thesis_spheres"), load_case("zhou2002")
    out = Plan()
    if "spheres" in parts:
        for model in MODELS:
            out.add(f"thesis {model}", with_model(thesis, model), seeds)
        out.add("glass_spheres", load_case("glass_spheres"), seeds)
        out.add("thesis cdt careful", careful(with_model(thesis, "cdt")), seeds)
        out.add("thesis_spheres series", series(thesis), seeds)
        out.add("thesis_spheres thesis", thesis_protocol(thesis), seeds)
    if "zhou" in parts:
        out.add("zhou", zhou, seeds)
        out.add("zhou torsion", zhou.with_values(TORSION), seeds)
        out.add("zhou cdt", with_model(zhou, "cdt"), seeds)
        out.add("zhou cdt careful", careful(with_model(zhou, "cdt")), seeds)
    if "shapes" in parts:
        for name in FORMA_CASES[1:]:
            out.add(f"{name} series", series(load_case(name)), forma_seeds)
            out.add(f"{name} thesis", thesis_protocol(load_case(name)), forma_seeds)
    if "zhou_sweeps" in parts:
        for prefix, sweeps in (("zhou", ZHOU_SWEEPS), ("zhou tied", ZHOU_TIED_SWEEPS)):
            for symbol, (_, low, high) in sweeps.items():
                for end, values in (("low", low), ("high", high)):
                    if values:
                        edited = zhou.with_values(values, f"zhou2002 {symbol}")
                        out.add(f"{prefix} {symbol} {end}", edited, seeds)
        out.add("zhou w high torsion", zhou.with_values({**WIDE_BOX, **TORSION}), seeds)
    return out


@dataclass(frozen=True)
class _Results:
    """The runs of every point of the plan, by name, read as a table asks."""

    runs: dict[str, list[RunResult]]

    def beta(self, name: str, reading: str) -> Measured:
        return measured(self.runs[name], reading)

    def zhou_end(self, symbol: str, which: str) -> Measured:
        name = f"zhou {symbol} {which}"
        return self.beta(name if name in self.runs else "zhou", FIT)


def _thesis_chain(results: _Results) -> tuple[list[Link], float]:
    """The thesis's 28.9° against demcal's, one measured change a row, and the residual."""
    beta = results.beta
    steps = [
        Step(
            "start",
            "glass_spheres: Zhou's lengths (LIGGGHTS 0.02 / 0.02), fit, epsd2",
            beta("glass_spheres", FIT),
        ),
        Step(
            "convention",
            "EDEM RVD coefficients 0.05 / 0.1 passed unchanged",
            beta("thesis epsd2", FIT),
        ),
        Step("reading", "fit → chord, the thesis's reading", beta("thesis epsd2", CHORD)),
        Step(
            "rolling model",
            "epsd2 → cdt, the LIGGGHTS model nearest EDEM RVD",
            beta("thesis cdt", CHORD),
        ),
        Step(
            "scene", "demcal's default run → the careful setting", beta("thesis cdt careful", CHORD)
        ),
    ]
    return chain(steps, THESIS_BETA_DEG)


def _zhou_chain(results: _Results) -> tuple[list[Link], float]:
    """Zhou's ≈ 28.1° against demcal's, one measured change a row, and the residual."""
    beta = results.beta
    steps = [
        Step("start", "zhou2002: his lengths, fit, epsd2", beta("zhou", FIT)),
        Step(
            "convention",
            "none: his lengths are his own convention",
            beta("zhou", FIT),
            changes=False,
        ),
        Step(
            "reading",
            "none: fit kept (his reading is not in the sources)",
            beta("zhou", FIT),
            changes=False,
        ),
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
    """Run (or reuse) every point, calibrate the thesis material to 28.9° (chord), and
    write docs/validation.md with its figure. ``run_point`` replaces LIGGGHTS for the
    report's own tests."""
    started = time.monotonic()
    zhou = zhou_ranges(request.zhou_csv)
    the_plan = plan(request.seeds, request.forma_seeds)
    with make_executor("local", request.runs_dir, request.jobs, None, run_point) as executor:
        grouped = run_points(list(the_plan.points.values()), executor, on_result)
    results = _Results(dict(zip(the_plan.points, grouped, strict=True)))
    beta = results.beta
    magnitudes = [
        Magnitude(zhou[s], results.zhou_end(s, "low"), results.zhou_end(s, "high"))
        for s in ZHOU_SWEEPS
    ]
    calibration = _calibrate_thesis(request) if request.calibrate else None
    inputs = ReportInputs(
        models={m: (beta(f"thesis {m}", CHORD), beta(f"thesis {m}", FIT)) for m in MODELS},
        forma={
            n: beta("thesis epsd2" if n == "thesis_spheres" else n, CHORD) for n in FORMA_TARGETS
        },
        magnitudes=magnitudes,
        chains={
            "thesis": (*_thesis_chain(results), THESIS_RESIDUAL),
            "zhou": (*_zhou_chain(results), ZHOU_RESIDUAL),
        },
        calibration=calibration,
        seeds=request.seeds,
        forma_seeds=request.forma_seeds,
        n_runs=sum(len(p.cases) for p in the_plan.points.values()),
        simulated_wall_s=sum(r.wall_time_s for g in grouped for r in g if not r.cached),
        behind_wall_s={r.run_dir: r.wall_time_s for g in grouped for r in g},
        wall_s=time.monotonic() - started,
    )
    return _write_docs(request, inputs, calibration)


def _write_docs(
    request: ValidationRequest, inputs: ReportInputs, calibration: CalibrationSummary | None
) -> Path:
    """docs/validation.md, its figure and the calibration's valley picture."""
    request.docs.mkdir(parents=True, exist_ok=True)
    plot_validation(inputs, request.docs / "validation.png")
    if calibration is not None:
        valley = CalibrationDir(Path(calibration.directory)).output("valley.png")
        if valley.exists():
            shutil.copyfile(valley, request.docs / "valley_thesis_spheres_28.9deg.png")
    path = request.docs / "validation.md"
    write_text_atomic(path, "\n".join(report_lines(inputs)) + "\n")
    return path


def _calibrate_thesis(request: ValidationRequest) -> CalibrationSummary:
    """`demcal calibrate thesis_spheres --target 28.9` through the same run cache."""
    case = load_case("thesis_spheres")
    out = request.calibration_dir or default_out_dir(case.name, THESIS_BETA_DEG)
    return calibrate(
        CalibrationRequest(
            case=case,
            target=THESIS_BETA_DEG,
            source="thesis_spheres",
            out_dir=out,
            runs_dir=request.runs_dir,
            jobs=request.jobs,
        )
    )
