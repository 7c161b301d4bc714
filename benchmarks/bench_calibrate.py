"""Calibrate the reference case to several targets in one folder; print, per target, the
runs, wall time, friction pair and binding bound, and the multi-target total.

The targets run one after the other through one run cache that starts empty, as
`demcal calibrate CASE --target 35,42,48.4` runs them: the first target is what one
calibration costs from nothing, each later one what a further target costs from the
cache of the ones before (its surrogate start and aimed rungs). Goals (issue 15, on a
2-core machine): one target ≤ 12 runs and ≤ 10 min from an empty cache, a further one
≤ 6 runs, all three ≤ 30 runs. "Runs" counts the runs that find the answer; each
target's valley checks (2 points × replicates, plus a probe when the ladder moved one
friction) are shown beside them.

    python benchmarks/bench_calibrate.py --targets 35,42,48.4 --jobs 2 --keep DIR

``--separate`` calibrates each target from its own empty cache instead. Each converged
answer's stated 95 % interval is then checked: its pair runs at seeds 101–105, which no
calibration uses (``--check-seeds``, 0 to skip), through the same cache; the check's mean
is the truth's best estimate, and the answer holds when the two differ by no more than
their intervals combined, √(E² + E_check²).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from demcal.calibrate.drivers.calibration import CalibrationRequest
from demcal.calibrate.drivers.many import calibrate_targets
from demcal.case import Case, load_case
from demcal.core.formatting import cell

ROOT = Path(__file__).resolve().parent.parent
FIRST_RUNS, FIRST_WALL_S, LATER_RUNS, TOTAL_RUNS = 12, 600.0, 6, 30
CHECK_FIRST_SEED = 101


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=Path, default=ROOT / "cases" / "thesis_spheres.yaml")
    parser.add_argument("--targets", default="35,42,48.4")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--separate", action="store_true",
                        help="each target from its own empty cache")  # fmt: skip
    parser.add_argument("--keep", type=Path, help="keep the calibration folders here")
    parser.add_argument("--check-seeds", type=int, default=5, help="seeds checking each answer")
    args = parser.parse_args()
    targets = [float(t) for t in args.targets.split(",")]
    keep = args.keep or Path(tempfile.mkdtemp(prefix="demcal-bench-cal-"))
    case = load_case(args.case)
    groups = [[t] for t in targets] if args.separate else [targets]
    rows: list[dict[str, Any]] = []
    for group in groups:
        out = keep / ("targets_" + "_".join(f"{t:g}" for t in group))
        request = CalibrationRequest(case=case, target=group[0], source=str(args.case),
                                     out_dir=out / "calibration", runs_dir=out / "runs",
                                     jobs=args.jobs, fresh=True)  # fmt: skip
        total = calibrate_targets(request, group, lambda line: print("  " + line, flush=True))
        answers = [a.stored() for a in total.answers]
        rows += answers
        if args.check_seeds:
            check_answers(case, answers, out / "runs", args.jobs, args.check_seeds)
    print_table(rows, case, args.separate, args.jobs)
    print(f"calibration folders: {keep}")
    return 0


def check_answers(
    case: Case, rows: list[dict[str, Any]], runs_dir: Path, jobs: int, seeds: int
) -> None:
    """Run each converged answer's pair at seeds no calibration uses; print whether the
    stated interval holds the check's mean (within both intervals combined)."""
    from demcal.calibrate.inputs.friction_case import FrictionCase
    from demcal.calibrate.inputs.point import Point
    from demcal.measure.uncertainty import beta_error, interval_half_width
    from demcal.run.executor import make_executor

    friction = FrictionCase(case)
    answers = [r for r in rows if r["status"] == "converged" and r["beta_interval_deg"] is not None]
    with make_executor("local", runs_dir, jobs, None, None) as executor:
        submitted = [
            [
                executor.submit(friction.case_at(Point.of(r["mu_s_pp"], r["mu_r_pp"]), seed))
                for seed in range(CHECK_FIRST_SEED, CHECK_FIRST_SEED + seeds)
            ]
            for r in answers
        ]
        for r, futures in zip(answers, submitted, strict=True):
            check = beta_error([b for f in futures if (b := f.result().beta) is not None])
            check_e = interval_half_width(check.sd, check.n, check.n - 1)
            stated = r["beta_interval_deg"]
            holds = abs(check.mean - r["beta"]) <= math.hypot(stated, check_e)
            print(
                f"check of {r['target']:g}°: stated {r['beta']:.2f} ± {stated:.2f}° "
                f"({r['beta_basis']}); seeds {CHECK_FIRST_SEED}–{CHECK_FIRST_SEED + seeds - 1}: "
                f"{check.mean:.2f} ± {check_e:.2f}° ({check.n} runs); "
                f"{'holds' if holds else 'does not hold'}",
                flush=True,
            )


def print_table(rows: list[dict[str, Any]], case: Case, separate: bool, jobs: int) -> None:
    """The benchmark's table: a row per target, then the total."""
    rolling = case.material.rolling_friction
    cache = "each target from an empty cache" if separate else "one cache, in order"
    print(
        f"\n{case.name} ({rolling.convention}, {rolling.model}, β by {case.measure.method}); "
        f"{cache}; --jobs {jobs}, load average at the end {os.getloadavg()[0]:.2f}\n"
    )
    print(
        "| target (°) | status | β ± E (°, 95 %), basis | μs_pp | μr_pp | μs_pw | μr_pw "
        "| runs (answer) | valley runs | wall (min) | bound | goal |\n" + "|---" * 12 + "|"
    )
    for i, r in enumerate(rows):
        first = i == 0 or separate
        if first:
            goal = r["ladder_runs"] <= FIRST_RUNS and r["wall_time_s"] <= FIRST_WALL_S
            limit = f"≤ {FIRST_RUNS} runs, ≤ 10 min"
        else:
            goal, limit = r["ladder_runs"] <= LATER_RUNS, f"≤ {LATER_RUNS} runs"
        pairs = " | ".join(f"{r[k]:.4g}" for k in ("mu_s_pp", "mu_r_pp", "mu_s_pw", "mu_r_pw"))
        print(
            f"| {r['target']:g} | {r['status']} | {cell(r['beta'])} ± "
            f"{cell(r['beta_interval_deg'])}, {r['beta_basis']} | {pairs} | {r['ladder_runs']} "
            f"| {r['valley_runs']} | {r['wall_time_s'] / 60:.1f} | {r['bound'] or '—'} | "
            f"{limit}: {'met' if goal else 'missed'} |"
        )
    answer = sum(r["ladder_runs"] for r in rows)
    every = sum(r["runs"] for r in rows)
    wall = sum(r["wall_time_s"] for r in rows) / 60
    met = "met" if answer <= TOTAL_RUNS else "missed"
    print(
        f"\ntotal: {answer} runs for the answers (goal ≤ {TOTAL_RUNS}: {met}), {every} with "
        f"the valleys, {wall:.1f} min"
    )


if __name__ == "__main__":
    sys.exit(main())
