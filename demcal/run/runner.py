"""Run one flow-box case with LIGGGHTS in its own run directory.

Three verbs over one directory (after ASE's calculators): write the input
(`rundir.RunDir.prepare`), execute it under the launch profile (`launch.execute`),
read the results (`status.decide_status`, the measurement, the checks) into a frozen
`RunResult`. A finished run is reused instead of rerun (`demcal.run.reuse`).
"""

from __future__ import annotations

import time
from pathlib import Path

from demcal.case import Case
from demcal.core.errors import DumpError, Failure, MeasureError
from demcal.core.output_paths import output_dir
from demcal.measure.measurement import bodies, frame_of, measure_dump, spheres
from demcal.run.drain import flow_of
from demcal.run.launch import Execution, Progress, RunProgress, execute
from demcal.run.planned import PlannedRun, refuse_failing_checks, run_identity
from demcal.run.profile import Profile, load_profile
from demcal.run.result import RunResult
from demcal.run.reuse import as_read_by, measured_fields, reusable_for
from demcal.run.rundir import RunDir, file_sha256, run_key
from demcal.run.shear_runner import plan_shear_run
from demcal.run.status import Finding, decide_status, failed_checks, peak_ke_per_atom
from demcal.scene.checks import post_run_checks, pre_run_checks
from demcal.scene.deck import DECK_NAME, render_run
from demcal.scene.plan import Scene, plan_scene


def run_case(
    case: Case,
    out_dir: str | Path = "runs",
    profile: Profile | None = None,
    on_progress: Progress | None = None,
) -> RunResult:
    """Run (or reuse) one case, in its scene (the flow box, or the shear cell).

    Raises DemcalError only when nothing could be run (bad setup, unwritable output);
    a run that fails has status ``failed``, ``unstable`` or ``not_settled`` and no angle.
    """
    started = time.monotonic()
    output_dir(out_dir)  # a file, an empty name or a system tree: refused before planning
    planned = plan_shear_run(case) if case.scene == "shear_cell" else plan_flow_box_run(case)
    rendered = planned.rendered
    key = run_key(rendered)
    folder = RunDir.of(rendered, out_dir)
    if folder.path.is_dir():  # a finished run needs no LIGGGHTS (its result is written whole)
        cached, _ = folder.cached(key)
        reused = None if cached is None else planned.reuse(cached)
        if reused is not None:
            return reused.model_copy(update={"cached": True})
    # the launch profile is checked before anything is made: no folder, no lock
    command = (profile or load_profile()).command(DECK_NAME, planned.mpi_ranks)
    folder.create()

    def waiting(note: str) -> None:  # another demcal holds the run: say whom, how long
        if on_progress is not None:
            on_progress(RunProgress("waiting", 0.0, None, time.monotonic() - started, note))

    with folder.lock(wait_s=case.run.wall_clock_limit_s, on_wait=waiting):
        cached, rejected = folder.cached(key)
        if cached is not None:
            reused = planned.reuse(cached)
            if reused is not None:
                return reused.model_copy(update={"cached": True})
            rejected = "its failure was judged in another reading or by older measurement rules"
        folder.prepare(rendered)
        execution = execute(
            command,
            folder.path,
            case.run.wall_clock_limit_s,
            on_progress,
            time_step_s=planned.time_step_s,
            grains_per_atom=planned.spheres_per_grain,
        )
        result = planned.read(folder, execution)
        result = result.model_copy(
            update={
                "run_key": key,
                "files": tuple(sorted(rendered.files)),
                "rerun_because": rejected,
                "wall_time_s": time.monotonic() - started,
            }
        )
        return folder.write(result)


def plan_flow_box_run(case: Case) -> PlannedRun:
    """A flow-box run: its scene checked (`refuse_failing_checks`), its deck, how its
    results are read and when a cached one answers the case (read again in its reading)."""
    scene = plan_scene(case)
    refuse_failing_checks(case, pre_run_checks(scene, case.bed_volume_m3))

    def reuse(cached: RunResult) -> RunResult | None:
        return as_read_by(cached, case, scene) if reusable_for(cached, case) else None

    return PlannedRun(
        rendered=render_run(scene),
        mpi_ranks=scene.mpi_ranks,
        time_step_s=scene.time_step_s,
        spheres_per_grain=scene.grain.n_spheres,
        read=lambda folder, execution: read_results(case, scene, folder, execution),
        reuse=reuse,
    )


def read_results(case: Case, scene: Scene, folder: RunDir, execution: Execution) -> RunResult:
    """The status from the log, then for a run that ended ``ok`` the heap measured in
    its final dump and the checks of that final state (a failing check: ``unstable``)."""
    finding = decide_status(execution, scene)
    failure: Failure | None = "simulation" if finding.status == "failed" else None
    scan = execution.scan
    n_on_plate = scan.checks[-1].on_plate // scene.grain.n_spheres if scan.checks else None
    fields: dict[str, object] = {}
    if finding.status == "ok":
        try:
            measured = measure_dump(folder.final_dump, case, scene, folder.settled_dump)
        except (MeasureError, DumpError) as err:
            finding = Finding("failed", f"measurement: {err}")
            failure = err.reason if isinstance(err, MeasureError) else "measurement"
        else:
            before = pre_run_checks(scene, case.bed_volume_m3)
            after = post_run_checks(
                scene,
                *spheres(measured.snapshot),
                peak_ke_per_atom(scan),
                scan.escaped,
                body=bodies(measured.snapshot, scene),
            )
            fields = {"checks_before": tuple(before), "checks": tuple(after)}
            finding = failed_checks(before + after) or finding
            if finding.status == "ok":
                fields |= measured_fields(measured)
                n_on_plate = measured.heap.n_on_plate
    ok = finding.status == "ok"
    fields["flow"] = flow_of(scan, scene)
    identity = run_identity(case, scene, folder, execution)
    kept = ok or bool(identity["reproducible"])  # the final state of a run that went to its end
    return RunResult(
        status=finding.status,
        message=finding.message,
        failure=failure if finding.status == "failed" else None,
        n_on_plate=n_on_plate,
        simulated_time_s=scan.end_time_s,
        frame=frame_of(scene),
        final_dump_sha256=file_sha256(folder.final_dump) if kept else None,
        settled_dump_sha256=file_sha256(folder.settled_dump) if ok else None,
        **identity,
        **fields,
    )
