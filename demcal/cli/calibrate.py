"""`demcal calibrate`: the friction ladder to a target angle, resumable."""

from __future__ import annotations

from pathlib import Path

from demcal.cli.calibrate_options import (
    BulkDensityOption,
    CalibrationOutOption,
    FreshOption,
    MaxRunsOption,
    OversubscribeOption,
    PlateEndsOption,
    PorosityOption,
    ReplicatesOption,
    RetainedOption,
    TargetFromOption,
    TargetNOption,
    TargetOption,
    TargetPhotoOption,
    TargetPhotosOption,
    TargetSdOption,
    ToleranceOption,
)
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
from demcal.cli.options import PrecisionOption, ViewOption
from demcal.core.errors import UsageError
from demcal.run.profile import default_jobs


def calibrate_command(
    target: TargetOption = None,
    target_from: TargetFromOption = None,
    target_photo: TargetPhotoOption = None,
    plate_ends: PlateEndsOption = None,
    target_photos: TargetPhotosOption = None,
    target_sd: TargetSdOption = None,
    target_n: TargetNOption = None,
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
    precision: PrecisionOption = None,
    as_json: JsonOption = False,
) -> None:
    """Find μs and μr whose β matches TARGET: the friction ladder, resumable. With a
    second target (--bulk-density, --porosity or --retained) both frictions are
    unknowns, and the answer says whether the two targets pin them."""
    from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate, check_inputs
    from demcal.calibrate.drivers.many import calibrate_targets
    from demcal.calibrate.inputs.lab_targets import resolve_lab_target
    from demcal.calibrate.inputs.targets import resolve_targets
    from demcal.calibrate.joint.model import second_target
    from demcal.run.executor import executor_kind

    say = progress_say()
    with user_errors():
        second = second_target(bulk_density, porosity, retained, target, target_from)
        if precision is not None and second is None:
            raise UsageError("--precision goes with a second target (--bulk-density, ...)")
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
        lab = resolve_lab_target(
            case, target_photo or [], plate_ends, target_photos, target_sd, target_n
        )
        if lab.from_photos:  # its runs are read as the photos were: in the outline view
            case = case.with_values({"measure.view": "outline"}, str(path))
            say(f"target {lab.beta_deg:g}° from {lab.source}; the runs read in the outline view")
        targets, source = resolve_targets(
            target, target_from, case, runs_dir, jobs, say, lab.beta_deg, lab.source
        )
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
            target_uncertainty=lab.uncertainty,
            precision=None if precision is None else precision.pair,
        )
        if len(targets) > 1:
            total = calibrate_targets(request, targets, on_progress=say)
            print_targets(total, as_json)
            return
        summary = calibrate(request, on_progress=say)
    print_summary(summary, as_json)
