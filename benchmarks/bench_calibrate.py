"""Calibrate cases/glass_spheres.yaml to several targets; print runs, wall time, result.

Each target gets its own fresh run folder (no cache shared with anything), so the runs
and wall time are what one calibration costs from nothing. Goal (issue 4): each target
within tolerance in at most 30 LIGGGHTS runs and 30 minutes on a 2-core machine.

    python benchmarks/bench_calibrate.py --targets 35,42,48.4 --jobs 2 --keep DIR

``--set TARGET:key=value`` overrides a case value for one target (say, a taller bed:
demcal warns when a target's flanks would be too short to fit on the case's bed; see
`demcal.calibration.scene_warnings`).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from demcal.calibration import CalibrationRequest, calibrate
from demcal.case import load_case

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=Path, default=ROOT / "cases" / "glass_spheres.yaml")
    parser.add_argument("--targets", default="35,42,48.4")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--keep", type=Path, help="keep calibration folders under this folder")
    parser.add_argument("--set", action="append", default=[], dest="sets",
                        help="TARGET:key=value, a case override for one target")  # fmt: skip
    args = parser.parse_args()
    overrides: dict[float, list[str]] = {}
    for item in args.sets:
        target_text, _, assignment = item.partition(":")
        overrides.setdefault(float(target_text), []).append(assignment)
    keep = args.keep or Path(tempfile.mkdtemp(prefix="demcal-bench-cal-"))
    rows = []
    for target in (float(t) for t in args.targets.split(",")):
        out = keep / f"target_{target:g}"
        summary = calibrate(
            CalibrationRequest(
                case=load_case(args.case, overrides.get(target, [])),
                target=target,
                source=str(args.case),
                out_dir=out / "calibration",
                runs_dir=out / "runs",
                jobs=args.jobs,
                fresh=True,
            ),
            on_progress=lambda line: print("  " + line, flush=True),
        )
        rows.append(summary)
        print(
            f"target {target:g}: {summary['status']} β {summary['beta']} ± {summary['beta_stderr']}"
            f" runs {summary['runs']} wall {summary['wall_time_s']:.0f} s",
            flush=True,
        )
    print()
    print("| target | status | β ± se (°) | μs_pp | μr_pp | runs | wall (min) | goals met |")
    print("|---|---|---|---|---|---|---|---|")
    for s in rows:
        beta = "—" if s["beta"] is None else f"{s['beta']:.2f} ± {s['beta_stderr']:.2f}"
        met = s["status"] == "converged" and s["runs"] <= 30 and s["wall_time_s"] <= 1800
        print(
            f"| {s['target']:g} | {s['status']} | {beta} | {s['mu_s_pp']:g} | {s['mu_r_pp']:g} "
            f"| {s['runs']} | {s['wall_time_s'] / 60:.1f} | {'yes' if met else 'no'} |"
        )
    print(f"\ncalibration folders: {keep}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
