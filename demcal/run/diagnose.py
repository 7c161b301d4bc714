"""`demcal check`: the soundness checks of a case, and of its run if it has run."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

from demcal.case import Case
from demcal.core.errors import DumpError, ReadError
from demcal.core.inputs import MAX_LOG_BYTES, read_bytes
from demcal.measure.dump import read_final_snapshot
from demcal.measure.measurement import bodies, spheres
from demcal.run.logscan import scan_log
from demcal.run.rundir import RunDir
from demcal.run.status import peak_ke_per_atom
from demcal.scene.checks import Check, post_run_checks
from demcal.scene.plan import plan_scene
from demcal.scene.scenes import case_pre_run_checks


@dataclass(frozen=True)
class Diagnosis:
    """Checks before the run, and after it when its run directory holds a final state."""

    before: list[Check]
    after: list[Check] | None
    run_dir: Path
    status: str | None


def diagnose(case: Case, out_dir: str | Path = "runs") -> Diagnosis:
    """Pre-run checks of ``case``; post-run checks of its run under ``out_dir`` if any
    (a shear cell's: the checks its result holds)."""
    before = case_pre_run_checks(case)
    folder = RunDir.of_case(case, out_dir)
    run_dir = folder.path
    status, stored = None, None
    with contextlib.suppress(ReadError):
        result = folder.load()
        status, stored = result.status, result.checks
    if not case.in_flow_box:
        return Diagnosis(before, None if stored is None else list(stored), run_dir, status)
    scene = plan_scene(case)
    try:
        snapshot = read_final_snapshot(folder.final_dump)
        screen = read_bytes(folder.screen, "screen log", MAX_LOG_BYTES)
        scan = scan_log(screen.decode("utf-8", errors="replace"))
    except (DumpError, ReadError, OSError):
        return Diagnosis(before, None, run_dir, status)
    after = post_run_checks(
        scene,
        *spheres(snapshot),
        peak_ke_per_atom(scan),
        scan.escaped,
        body=bodies(snapshot, scene),
    )
    if scan.end == "not_settled":
        after.append(
            Check(
                "heap at rest",
                1.0,
                0.0,
                0.0,
                "fail",
                f"the rest rule never held before run.max_time_s ({case.run.max_time_s:g} s)",
            )
        )
    return Diagnosis(before, after, run_dir, status)
