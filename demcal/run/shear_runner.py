"""A shear-cell run planned, and its results read (docs/shear_cell.md).

`runner.run_case` runs it as it runs the flow box — the same folder, key, lock, launch
and cache — and this module says what differs: the plan and deck, the checks, and the
reading of the log's samples into `ShearNumbers`.
"""

from __future__ import annotations

import dataclasses

from demcal.case import Case
from demcal.case.shear_cell import SHEAR_BAND_D
from demcal.core.errors import DumpError, Failure, MeasureError
from demcal.measure.bodies import body_ids
from demcal.measure.dump import read_final_snapshot
from demcal.measure.measurement import spheres
from demcal.measure.shear import ShearTest, shear_numbers
from demcal.run.launch import Execution
from demcal.run.planned import PlannedRun, refuse_failing_checks, run_identity
from demcal.run.result import RunResult
from demcal.run.reuse import rolling_values
from demcal.run.rundir import RunDir, file_sha256
from demcal.run.status import Finding, failed_checks, first_finding
from demcal.scene.checks import Check, max_overlap, overlap_check
from demcal.scene.shear_checks import inertial_check, shear_pre_run_checks
from demcal.scene.shear_deck import render_shear_run
from demcal.scene.shear_plan import ShearScene, plan_shear_scene


def plan_shear_run(case: Case) -> PlannedRun:
    """A shear-cell run: its plan checked, its deck, its reader; a cached result answers
    the case whenever its run went to its end (there is only one way to read it)."""
    scene = plan_shear_scene(case)
    refuse_failing_checks(case, shear_pre_run_checks(scene))

    def reuse(cached: RunResult) -> RunResult | None:
        # a failure of its measurement is run again: a later demcal may read it
        if not (cached.ok or (cached.reproducible and cached.failure != "measurement")):
            return None
        own = {"case": case, "rolling_friction": rolling_values(case, scene.contact)}
        return cached.model_copy(update=own)

    return PlannedRun(
        rendered=render_shear_run(scene),
        mpi_ranks=scene.mpi_ranks,
        time_step_s=scene.time_step_s,
        spheres_per_grain=scene.grain.n_spheres,
        read=lambda folder, execution: read_shear_results(case, scene, folder, execution),
        reuse=reuse,
    )


def shear_test(case: Case, scene: ShearScene) -> ShearTest:
    """What the run's samples are read against."""
    c = scene.cell
    return ShearTest(
        area_m2=c.area_m2,
        travel_m=c.travel_m,
        window=case.shear.steady_window,
        target_normal_stress_pa=scene.normal_stress_pa,
        shear_speed_m_s=scene.stages.shear_speed_m_s,
        diameter_m=scene.diameter_m,
        density_kg_m3=scene.density_kg_m3,
        band_d=SHEAR_BAND_D,
    )


def final_overlap_check(scene: ShearScene, folder: RunDir) -> Check:
    """The largest overlap of two grains of the bed in its final state, over the radius."""
    snapshot = read_final_snapshot(folder.final_dump)
    per_body = scene.grain.n_spheres if scene.grain.multisphere else 1
    if scene.grain.multisphere:  # the base's spheres belong to no clump (mol 0)
        atoms = snapshot.atoms
        snapshot = dataclasses.replace(snapshot, atoms=atoms[atoms["mol"] > 0])
    x, y, z, radius = spheres(snapshot)
    overlap = max_overlap(x, y, z, radius, body_ids(snapshot, per_body, "final dump"))
    return overlap_check(overlap, scene.radius_m, "of the sheared bed under the lid")


def read_shear_results(
    case: Case, scene: ShearScene, folder: RunDir, execution: Execution
) -> RunResult:
    """The status from the log, then for a run that ended its shear the numbers of its
    samples and the checks of the shear (a failing check: ``unstable``)."""
    scan = execution.scan
    finding = first_finding(execution, scene) or Finding(
        "ok", f"sheared {scene.cell.travel_m * 1e3:.3g} mm in {len(scan.shear)} samples"
    )
    failure: Failure | None = "simulation" if finding.status == "failed" else None
    fields: dict[str, object] = {}
    if finding.status == "ok":
        try:
            numbers = shear_numbers(scan.shear, shear_test(case, scene))
            overlap = final_overlap_check(scene, folder)
        except (MeasureError, DumpError) as err:
            finding, failure = Finding("failed", f"measurement: {err}"), "measurement"
        else:
            before = shear_pre_run_checks(scene)
            after = [
                inertial_check(numbers.inertial_number, numbers.normal_stress_pa, "the measured"),
                overlap,
            ]
            fields = {"checks_before": tuple(before), "checks": tuple(after)}
            finding = failed_checks(before + after) or finding
            if finding.status == "ok":
                fields["shear"] = numbers
    identity = run_identity(case, scene, folder, execution)
    kept = finding.status == "ok" or bool(identity["reproducible"])
    return RunResult(
        status=finding.status,
        message=finding.message,
        failure=failure if finding.status == "failed" else None,
        n_on_plate=None,
        simulated_time_s=None,
        frame=None,
        final_dump_sha256=file_sha256(folder.final_dump) if kept else None,
        **identity,
        **fields,
    )
