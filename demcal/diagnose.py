"""`demcal check`: the soundness checks of a case, and of its run if it has run."""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path

from demcal.case import Case
from demcal.checks import Check, post_run_checks, pre_run_checks
from demcal.dump import read_final_snapshot
from demcal.errors import DumpError
from demcal.logscan import scan_log
from demcal.runner import FINAL_DUMP, RESULT_NAME, SCREEN_NAME, peak_ke_per_atom, run_dir_of
from demcal.scene import plan_scene


@dataclass(frozen=True)
class Diagnosis:
    """Checks before the run, and after it when its run directory holds a final state."""

    before: list[Check]
    after: list[Check] | None
    run_dir: Path
    status: str | None


def diagnose(case: Case, out_dir: str | Path = "runs") -> Diagnosis:
    """Pre-run checks of ``case``; post-run checks of its run under ``out_dir`` if any."""
    scene = plan_scene(case)
    before = pre_run_checks(scene, case.bed_volume_m3)
    run_dir = run_dir_of(case, out_dir)
    status = None
    with contextlib.suppress(OSError, ValueError, AttributeError):
        status = json.loads((run_dir / RESULT_NAME).read_text()).get("status")
    try:
        snapshot = read_final_snapshot(run_dir / FINAL_DUMP)
        scan = scan_log((run_dir / SCREEN_NAME).read_text(errors="replace"))
    except (DumpError, OSError):
        return Diagnosis(before, None, run_dir, status)
    after = post_run_checks(
        scene,
        snapshot.column("x"),
        snapshot.column("y"),
        snapshot.column("z"),
        snapshot.column("radius"),
        peak_ke_per_atom(scan),
        scan.escaped,
        body=snapshot.column("mol") if scene.grain.multisphere else None,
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
