"""`demcal calibrate`: the friction ladder to a target angle, resumable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from demcal.cli.calibrate_output import print_summary, print_targets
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
    progress_say,
    user_errors,
)
from demcal.cli.options import ViewOption, number_option
from demcal.core.numbers import count_parser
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
    number_option("Tolerance floor (°); the tolerance is max(this, 2 standard errors).", 0, 45),
]
ReplicatesOption = Annotated[
    int | None,
    typer.Option(help="Seeds per rung, 1 to 50 (default 3).", parser=count_parser(1, 50)),
]
MaxRunsOption = Annotated[
    int | None,
    typer.Option(help="Budget of LIGGGHTS runs, 1 to 10000 (30).", parser=count_parser(1, 10_000)),
]
CalibrationOutOption = Annotated[
    Path | None,
    typer.Option("--out", help="Calibration folder (default calibrations/NAME_TARGETdeg)."),
]
BulkDensityOption = Annotated[
    float | None,
    number_option(
        "Also match the settled bed's bulk density (kg/m³): μs and μr both unknown.",
        name="--bulk-density",
    ),
]
PorosityOption = Annotated[
    float | None, number_option("Also match the settled bed's porosity, in (0.26, 0.9).")
]
RetainedOption = Annotated[
    float | None, number_option("Also match the mass fraction left on the plate, in (0, 1).")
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
    view: ViewOption = None,
    as_json: JsonOption = False,
) -> None:
    """Find μs and μr whose β matches TARGET: the friction ladder, resumable. With a
    second target (--bulk-density, --porosity or --retained) both frictions are
    unknowns, and the answer says whether the two targets pin them."""
    from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate, check_inputs
    from demcal.calibrate.drivers.many import calibrate_targets
    from demcal.calibrate.inputs.targets import resolve_targets
    from demcal.calibrate.joint.model import second_target
    from demcal.run.executor import executor_kind

    say = progress_say()
    with user_errors():
        second = second_target(bulk_density, porosity, retained, target, target_from)
        settings = {
            "calibration.tolerance_deg": tolerance,
            "calibration.replicates": replicates,
            "calibration.max_runs": max_runs,
            "measure.view": view,
        }
        path = case_source(case_path)
        case = cli_case(path, sets, settings)
        jobs = default_jobs(jobs, case.mpi_ranks, executor)  # the cores, unless told
        check_inputs(case, out_dir, runs_dir, jobs)  # before a --target-from case runs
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
            print_targets(total, as_json)
            return
        summary = calibrate(request, on_progress=say)
    print_summary(summary, as_json)
