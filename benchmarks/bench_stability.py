"""Run every full-size case of cases/stability/ and print its status and reason.

Run by hand (`make bench-stability`); the tests run tiny versions of the same cases.
Each case is loaded (a refusal is its result), checked before running, and run through
the run cache (`--runs`, default runs/), so a second call re-simulates nothing. The
table shows what `demcal check` and `demcal run` say of each: a sound angle, or a
status with its reason, never an angle from a broken run.

Options: --runs DIR, --jobs N, --only NAME[,NAME]
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from demcal.case import load_case
from demcal.core.errors import CaseError
from demcal.run.diagnose import diagnose
from demcal.run.runner import run_case
from demcal.scene.checks import worst

STABILITY = Path(__file__).resolve().parent.parent / "cases" / "stability"


def one_case(path: Path, runs: Path) -> dict[str, Any]:
    try:
        case = load_case(path)
    except CaseError as err:
        return {"case": path.stem, "status": "refused", "beta": None, "wall": 0.0, "why": str(err)}
    before = worst(diagnose(case, runs).before)
    result = run_case(case, runs)
    return {
        "case": path.stem,
        "status": result.status,
        "check": before,
        "beta": result.beta,
        "wall": result.wall_time_s,
        "why": result.message,
        "cached": result.cached,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("runs"))
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--only", default="")
    args = parser.parse_args()
    only = set(filter(None, args.only.split(",")))
    paths = [p for p in sorted(STABILITY.glob("*.yaml")) if not only or p.stem in only]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(lambda p: one_case(p, args.runs), paths))
    print("| case | pre-run checks | status | β (°) | wall (s) | reason |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        beta = "—" if r["beta"] is None else f"{r['beta']:.2f}"
        wall = f"{r['wall']:.0f}" + (" (cached)" if r.get("cached") else "")
        print(f"| {r['case']} | {r.get('check', '—')} | {r['status']} | {beta} | {wall} | "
              f"{r['why']} |")  # fmt: skip
    broken = [r for r in rows if r["status"] != "ok" and r["beta"] is not None]
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
