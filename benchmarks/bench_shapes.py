"""β of each particle kind at full size, side by side: spheres, Forma 2–4, cohesive spheres.

Run by hand (`make bench-shapes`). Each case runs with seeds 1–3 through the run cache
(`--runs`, default runs/), so finished runs are reused and keep the wall time they
were measured with. It prints, per case: β mean ± sd over the seeds, each seed's β,
the mean wall time of a run, the grains on the plate and the statuses. Multisphere
runs are serial in this LIGGGHTS build (about 20 minutes each here).

Options: --runs DIR, --jobs N, --seeds N, --cases a,b,...
"""

from __future__ import annotations

import argparse
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from demcal.case import load_case
from demcal.run.result import RunResult
from demcal.run.runner import run_case

CASES = Path(__file__).resolve().parent.parent / "cases"
DEFAULT = "glass_spheres,forma2,forma3,forma4,glass_spheres_jkr"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("runs"))
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--cases", default=DEFAULT)
    args = parser.parse_args()
    tasks = [(name, seed) for name in args.cases.split(",") for seed in range(1, args.seeds + 1)]

    def one(task: tuple[str, int]) -> tuple[str, RunResult]:
        name, seed = task
        result = run_case(load_case(CASES / f"{name}.yaml", [f"run.seed={seed}"]), args.runs)
        beta = "—" if result.beta is None else f"{result.beta:.2f}°"
        cached = " (cached)" if result.cached else ""
        print(f"{name} seed {seed}: {result.status} {beta}{cached}", flush=True)
        return name, result

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(one, tasks))
    print()
    print("| case | shape | grains | β mean ± sd (°) | seeds' β | wall s | on plate | statuses |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.cases.split(","):
        rows = [r for n, r in results if n == name]
        betas = [r.beta for r in rows if r.ok and r.beta is not None]
        spread = f" ± {statistics.stdev(betas):.2f}" if len(betas) > 1 else ""
        mean = f"{statistics.mean(betas):.2f}{spread}" if betas else "—"
        each = ", ".join(f"{b:.2f}" for b in betas)
        wall = statistics.mean(r.wall_time_s for r in rows)
        plate = ", ".join(str(r.n_on_plate) for r in rows)
        statuses = ", ".join(sorted({r.status for r in rows}))
        print(f"| {name} | {rows[0].shape} | {rows[0].n_requested} | {mean} | {each} | "
              f"{wall:.0f} | {plate} | {statuses} |")  # fmt: skip
    return 0 if all(r.ok for _, r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
