"""Benchmark `demcal run` on the reference case: serial against 2 MPI ranks, and overhead.

Run by hand or with `make bench`. Both runs go to a fresh temporary folder (no cache),
one after the other on the same machine, and the script prints the ratios it measured
in this one session:

- wall time of cases/glass_spheres.yaml, serial and with 2 ranks (goal: < 90 s);
- demcal's overhead: (demcal wall time − LIGGGHTS process time) / demcal wall time
  (goal: < 2 %).

Options: --case PATH, --seed N, --ranks 1,2
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from demcal.case import load_case
from demcal.runner import run_case

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=Path, default=ROOT / "cases" / "glass_spheres.yaml")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--ranks", default="1,2")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="demcal-bench-") as out:
        for ranks in (int(r) for r in args.ranks.split(",")):
            case = load_case(args.case, [f"run.seed={args.seed}", f"mpi_ranks={ranks}"])
            started = time.monotonic()
            result = run_case(case, out)
            outer = time.monotonic() - started
            overhead = (outer - result.liggghts_wall_s) / outer
            rows.append((ranks, result, outer, overhead))
            beta = "—" if result.beta is None else f"{result.beta:.2f}"
            print(
                f"ranks {ranks}: status {result.status}, beta {beta} deg, "
                f"simulated {result.simulated_time_s or 0:.2f} s, wall {outer:.1f} s, "
                f"LIGGGHTS {result.liggghts_wall_s:.1f} s, overhead {100 * overhead:.2f} %",
                flush=True,
            )
    serial = next((r for r in rows if r[0] == 1), None)
    print()
    print(f"case {args.case.name}, seed {args.seed}")
    for ranks, _result, outer, overhead in rows:
        met = "met" if outer < 90 else "MISSED"
        line = f"  {ranks} rank(s): {outer:7.1f} s  (goal < 90 s: {met})"
        if serial is not None and ranks != 1:
            line += f"  speed-up vs serial {serial[2] / outer:.2f}x"
        met = "met" if overhead < 0.02 else "MISSED"
        line += f"  overhead {100 * overhead:.2f} % (goal < 2 %: {met})"
        print(line)
    return 0 if all(r[1].ok for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
