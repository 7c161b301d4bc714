"""`demcal calibrate`: the friction ladder to a target angle, resumable."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from demcal.calibrate.request import SecondTarget
from demcal.calibrate.summary import CalibrationSummary
from demcal.cli.common import (
    CasePath,
    ExecutorOption,
    JobsOption,
    JsonOption,
    RunsOption,
    SchedulerOption,
    SetOption,
    case_source,
    cli_case,
    out,
    progress_say,
    user_errors,
)
from demcal.run.profile import default_jobs

TargetOption = Annotated[
    str | None,
    typer.Option(help="Angle(s) of repose to match (°): 35, or 35,42,48.4 in one folder."),
]
TargetFromOption = Annotated[
    str | None,
    typer.Option(
        help="Take the target from a finished run (RUN_DIR) or run a case "
        "first (CASE, with the calibration's seeds) and take its mean β."
    ),
]
ToleranceOption = Annotated[
    float | None,
    typer.Option(help="Tolerance floor (°); the tolerance is max(this, 2 standard errors)."),
]
ReplicatesOption = Annotated[int | None, typer.Option(help="Seeds per rung (default 3).")]
MaxRunsOption = Annotated[int | None, typer.Option(help="Budget of LIGGGHTS runs (30).")]
CalibrationOutOption = Annotated[
    Path | None,
    typer.Option("--out", help="Calibration folder (default calibrations/NAME_TARGETdeg)."),
]
BulkDensityOption = Annotated[
    float | None,
    typer.Option(
        "--bulk-density",
        help="Also match the settled bed's bulk density (kg/m³): μs and μr both unknown.",
    ),
]
PorosityOption = Annotated[
    float | None,
    typer.Option(help="Also match the settled bed's porosity, in (0.26, 0.9)."),
]
RetainedOption = Annotated[
    float | None,
    typer.Option(help="Also match the mass fraction left on the plate, in (0, 1)."),
]
FreshOption = Annotated[bool, typer.Option(metavar="", help="Start over instead of resuming.")]
OversubscribeOption = Annotated[
    bool, typer.Option(metavar="", help="Allow jobs × MPI ranks above the core count.")
]


def calibrate_command(
    target: TargetOption = None,
    target_from: TargetFromOption = None,
    case_path: CasePath = None,
    bulk_density: BulkDensityOption = None,
    porosity: PorosityOption = None,
    retained: RetainedOption = None,
    tolerance: ToleranceOption = None,
    replicates: ReplicatesOption = None,
    max_runs: MaxRunsOption = None,
    jobs: JobsOption = None,
    out_dir: CalibrationOutOption = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    fresh: FreshOption = False,
    oversubscribe: OversubscribeOption = False,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """Find μs and μr whose β matches TARGET: the friction ladder, resumable. With a
    second target (--bulk-density, --porosity or --retained) both frictions are
    unknowns, and the answer says whether the two targets pin them."""
    from demcal.calibrate.calibration import CalibrationRequest, calibrate, check_inputs
    from demcal.calibrate.joint import check_second
    from demcal.calibrate.many import calibrate_targets
    from demcal.calibrate.targets import resolve_targets
    from demcal.run.executor import executor_kind

    say = progress_say()
    with user_errors():
        second = _second_target(bulk_density, porosity, retained, target, target_from)
        settings = {
            "calibration.tolerance_deg": tolerance,
            "calibration.replicates": replicates,
            "calibration.max_runs": max_runs,
        }
        path = case_source(case_path)
        case = cli_case(path, sets, settings)
        jobs = default_jobs(jobs, case.mpi_ranks, executor)  # the cores, unless told
        check_inputs(case, out_dir, runs_dir, jobs)  # before a --target-from case runs
        if second is not None:
            check_second(case, second)
        targets, source = resolve_targets(target, target_from, case, runs_dir, jobs, say)
        request = CalibrationRequest(
            case=case,
            target=targets[0],
            source=str(path),
            out_dir=out_dir,
            runs_dir=runs_dir,
            jobs=jobs,
            fresh=fresh,
            oversubscribe=oversubscribe,
            executor=executor_kind(executor),
            scheduler=scheduler,
            target_source=source,
            second=second,
        )
        if len(targets) > 1:
            total = calibrate_targets(request, targets, on_progress=say)
            _print_targets(total, as_json)
            return
        summary = calibrate(request, on_progress=say)
    _print_summary(summary, as_json)


def _second_target(
    bulk_density: float | None,
    porosity: float | None,
    retained: float | None,
    target: str | None,
    target_from: str | None,
) -> SecondTarget | None:
    """The second target, if one was given (UsageError for two, or for one beside
    --target-from or several angles)."""
    from demcal.core.errors import UsageError

    given = {
        name: value
        for name, value in (
            ("bed_bulk_density_kg_m3", bulk_density),
            ("bed_porosity", porosity),
            ("retained_fraction", retained),
        )
        if value is not None
    }
    if not given:
        return None
    if len(given) > 1:
        raise UsageError("give one of --bulk-density, --porosity and --retained, not several")
    if target_from is not None:
        raise UsageError("a second target goes with --target, not with --target-from")
    if target is not None and "," in target:
        raise UsageError("a second target goes with one --target angle, not several")
    ((name, value),) = given.items()
    return SecondTarget(name, value)


def _print_summary(summary: CalibrationSummary, as_json: bool) -> None:
    """The answer on stdout (JSON, or four lines); exit code 1 unless it converged."""
    if as_json:
        sys.stdout.write(json.dumps(summary.stored(), indent=2) + "\n")
    else:
        out.print(f"[bold]{summary.status}[/]: {summary.message}")
        out.print(
            f"  μs_pp {summary.mu_s_pp:g}  μr_pp {summary.mu_r_pp:g}  "
            f"μs_pw {summary.mu_s_pw:g}  μr_pw {summary.mu_r_pw:g}"
            f"  ({summary.rolling_friction_convention})"
        )
        out.print(
            f"  runs {summary.runs} · wall time {summary.wall_time_s:.0f} s · "
            f"case {summary.calibrated_case}",
            markup=False,
        )
        for t in summary.targets:
            unit = f" {t.unit}" if t.unit else ""
            measured = "—" if t.measured is None else f"{t.measured:.4g} ± {t.stderr or 0:.2g}"
            out.print(f"  {t.label}: target {t.target:g}{unit}, measured {measured}", markup=False)
        for warning in summary.warnings:
            out.print(f"  warning: {warning}", markup=False)
    if summary.status != "converged":
        raise typer.Exit(1)


def _print_targets(total: dict, as_json: bool) -> None:
    if as_json:
        sys.stdout.write(json.dumps(total, indent=2) + "\n")
        return
    for r in total["rows"]:
        out.print(
            f"{r['target']:g}°: [bold]{r['status']}[/] μs_pp {r['mu_s_pp']:g} "
            f"μr_pp {r['mu_r_pp']:g} · {r['runs']} runs"
        )
    out.print(f"  {total['runs']} runs together · folder {total['directory']}", markup=False)
    if any(r["status"] != "converged" for r in total["rows"]):
        raise typer.Exit(1)
