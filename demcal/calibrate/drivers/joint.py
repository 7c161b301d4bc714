"""A calibration to two targets, end to end: its folder and journal, the search
(`demcal.calibrate.joint.search`), and its outputs (`demcal.calibrate.outputs.joint_report`)."""

from __future__ import annotations

from pathlib import Path

from demcal.calibrate.drivers.session import calibration_session
from demcal.calibrate.execution.evaluator import RunPoint
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.request import CalibrationRequest, Progress
from demcal.calibrate.joint.model import MAX_JOINT_RUNS, SECOND_OBSERVABLES
from demcal.calibrate.joint.search import JointSearch
from demcal.calibrate.outputs.joint_report import write_outputs
from demcal.calibrate.record.journal import JournalHeader
from demcal.calibrate.record.summary import CalibrationSummary


def calibrate_joint(
    request: CalibrationRequest,
    out: Path,
    header: JournalHeader,
    on_progress: Progress | None = None,
    run_point: RunPoint | None = None,
) -> CalibrationSummary:
    """Run (or resume) a calibration to β and a second target in ``out`` (checked by the
    caller, `demcal.calibrate.drivers.calibration.calibrate`); the summary written."""
    assert request.second is not None
    friction = FrictionCase(request.case)
    settings = friction.base.calibration
    budget = min(settings.max_runs, MAX_JOINT_RUNS)
    capped = (
        f" (a two-number calibration's cap; max_runs asks {settings.max_runs})"
        if settings.max_runs > MAX_JOINT_RUNS
        else ""
    )
    second = request.second
    lab = request.target_uncertainty
    label = SECOND_OBSERVABLES[second.observable][0]

    def opening(slots: int) -> str:
        return (
            f"calibrating {friction.base.name} to β {request.target:g}° and {label} "
            f"{second.value:g} in {out}: μs and μr both unknown, at most {budget} "
            f"LIGGGHTS runs{capped}, {slots} at a time"
        )

    with calibration_session(
        request,
        out,
        header,
        max_runs=budget,
        budget=budget,
        opening=opening,
        on_progress=on_progress,
        run_point=run_point,
    ) as session:
        search = JointSearch(
            friction,
            session.evaluator,
            request.target,
            second,
            session.cache,
            session.say,
            session.progress.name_stage,
            lab.stderr_deg if lab is not None else 0.0,
            request.precision,
        )
        outcome = search.run()
        return write_outputs(session.folder, search, outcome, request, session.started)
