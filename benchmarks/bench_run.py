"""`make bench`: demcal's reference run beside a plain hand-written deck of the same scene.

Both run on this machine in one call, one after the other, each on the same number of
MPI ranks (``--ranks``, default 2) and from an empty cache:

- ``benchmarks/plain/<case name>.in``: the deck a user would write without demcal
  (0.2 Rayleigh times, grains rained from the whole box and never deleted, the run
  ended by the total kinetic energy), for the reference case ``thesis_spheres`` (the
  default) and ``glass_spheres``; demcal measures its final dump in the case's reading;
- ``demcal run`` of the reference case at its careful setting, demcal's defaults until
  2026-12 (0.2 T_R, rained bed, fixed settle, kinetic rest; ``--skip-careful`` leaves
  it out);
- ``demcal run`` of the reference case at demcal's defaults.

It prints the wall times, the β, the ratio plain / default (goal ≥ 8×) and demcal's
own overhead (wall time outside LIGGGHTS; goal < 2 %). One seed each: β of one heap
scatters by a degree or two (docs/fidelity_*.md have the means over seeds).
Options: --case, --seed, --ranks, --skip-plain, --skip-careful.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from demcal.case import load_case
from demcal.measure.measurement import measure_dump
from demcal.run.profile import load_profile
from demcal.run.runner import run_case
from demcal.scene.plan import plan_scene
from demcal.studies.fidelity import CAREFUL_SETTING

ROOT = Path(__file__).resolve().parent.parent
PLAIN = ROOT / "benchmarks" / "plain"
RATIO_GOAL = 8.0


def run_plain(deck: str, ranks: int, folder: Path) -> tuple[float, Path]:
    """Run the plain deck ``deck`` in ``folder``; its wall time and final dump."""
    shutil.copytree(PLAIN, folder)
    command = load_profile().command(deck, ranks)
    started = time.monotonic()
    with open(folder / "screen.txt", "w") as screen:
        done = subprocess.run(command, cwd=folder, stdout=screen, stderr=subprocess.STDOUT)
    wall = time.monotonic() - started
    if done.returncode != 0 or not (folder / "final.dump").exists():
        raise SystemExit(f"the plain deck failed (exit {done.returncode}); see {folder}")
    return wall, folder / "final.dump"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=Path, default=ROOT / "cases" / "thesis_spheres.yaml")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--skip-plain", action="store_true", help="leave out the plain deck")
    parser.add_argument("--skip-careful", action="store_true", help="leave out the careful run")
    args = parser.parse_args()
    case = load_case(args.case, [f"run.seed={args.seed}", f"mpi_ranks={args.ranks}"])
    deck = f"{args.case.stem}.in"
    if not args.skip_plain and not (PLAIN / deck).exists():
        raise SystemExit(f"no plain deck {PLAIN / deck} for {args.case}: use --skip-plain")
    with tempfile.TemporaryDirectory(prefix="demcal-bench-") as out:
        rows = []
        if not args.skip_plain:
            print(f"plain deck {deck} on {args.ranks} rank(s) ...", flush=True)
            plain_wall, dump = run_plain(deck, args.ranks, Path(out) / "plain")
            # the plain deck builds the case's scene; read it in the case's reading
            heap = measure_dump(dump, case, plan_scene(case)).heap
            rows.append(
                ("plain deck (0.2 T_R, whole-box rain, no deletion)", plain_wall, heap.beta)
            )
        if not args.skip_careful:
            print(f"demcal run {args.case.name}, careful setting ...", flush=True)
            careful = case.with_values(CAREFUL_SETTING, f"{case.name} careful")
            started = time.monotonic()
            slow = run_case(careful, Path(out) / "runs")
            name = "demcal careful (0.2 T_R, rain, fixed settle, kinetic)"
            rows.append((name, time.monotonic() - started, slow.beta))
        print(f"demcal run {args.case.name} on {args.ranks} rank(s) ...", flush=True)
        started = time.monotonic()
        result = run_case(case, Path(out) / "runs")
        demcal_wall = time.monotonic() - started
        rows.append((f"demcal {case.name} (defaults)", demcal_wall, result.beta))
    print()
    print(f"{args.ranks} MPI rank(s) each, seed {args.seed}, reading: {case.measure.method}")
    print(f"{'run':<52} {'wall s':>8} {'beta deg':>9}")
    for name, wall, beta in rows:
        shown = "—" if beta is None else f"{beta:.2f}"
        print(f"{name:<52} {wall:8.1f} {shown:>9}")
    overhead = (demcal_wall - result.liggghts_wall_s) / demcal_wall
    print(f"demcal status {result.status}; overhead {100 * overhead:.2f} % (goal < 2 %)")
    if not args.skip_careful:
        print(f"speed-up default / careful: {rows[-2][1] / demcal_wall:.1f}x")
    if not args.skip_plain:
        ratio = rows[0][1] / demcal_wall
        met = "met" if ratio >= RATIO_GOAL else "MISSED"
        print(f"ratio plain / demcal: {ratio:.1f}x (goal >= {RATIO_GOAL:g}x: {met})")
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
