"""The ladder's decisions under seed noise, without LIGGGHTS: many seeded calibrations on a
model β surface, the runs each needed and how far its answer truly lies from the target.

One LIGGGHTS benchmark of the ladder (`bench_calibrate.py`) is one draw of a noisy
process: the same method can take 8 runs or 14 to the same target. This replays the
ladder's own code (`demcal.calibrate.Ladder`, blind: no surrogate) a thousand times per
target on a model of the reference case, β = 20 + 74 √μr − 18 exp(−μs / 0.1) degrees
(fitted by eye to its runs at μs 0.05–1, μr 0–0.1), with Gaussian seed noise, and
compares the tolerance from the pooled seed scatter (the ladder's) with the one from each
pair's own seeds (the ladder before 2026-12-17). A model, not a measurement: it tells
which rule costs fewer runs for the same noise, not what a real calibration costs.

    python benchmarks/bench_ladder_noise.py --calibrations 1000 --sd 1.0
"""

from __future__ import annotations

import argparse
import math
import zlib

import numpy as np

from demcal.calibrate import Ladder
from demcal.case import Calibration
from demcal.rungs import BudgetExhausted, Point, Stats

START = Point(0.4, 0.05)  # the reference case's pair (EDEM RVD = LIGGGHTS coefficients)
BUDGET = 40


def model_beta(p: Point) -> float:
    return 20.0 + 74.0 * math.sqrt(p.mu_r) - 18.0 * math.exp(-p.mu_s / 0.1)


class NoisyModel:
    """β of seed s at a pair: the model plus noise drawn from (pair, seed, calibration)."""

    def __init__(self, calibration: int, sd: float) -> None:
        self.calibration, self.sd = calibration, sd
        self.runs: dict[tuple[str, int], float] = {}

    def __call__(self, point: Point, n: int) -> Stats:
        betas = []
        for seed in range(1, n + 1):
            key = (point.key(), seed)
            if key not in self.runs:
                if len(self.runs) >= BUDGET:
                    raise BudgetExhausted
                tag = f"{point.key()}/{seed}/{self.calibration}".encode()
                noise = np.random.default_rng(zlib.crc32(tag)).normal(0.0, self.sd)
                self.runs[key] = model_beta(point) + noise
            betas.append(self.runs[key])
        return Stats(point=point, betas=tuple(betas), seeds=tuple(range(1, n + 1)))


class OwnScatterLadder(Ladder):
    """The tolerance from each pair's own seeds, max(tolerance_deg, 2 sd/√n)."""

    def tolerance(self, stats: Stats) -> float:
        se = stats.stderr if math.isfinite(stats.stderr) else 0.0
        return max(self.settings.tolerance_deg, 2.0 * se)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", default="35,42,48.4")
    parser.add_argument("--calibrations", type=int, default=1000)
    parser.add_argument("--sd", type=float, default=1.0, help="seed scatter of β (°)")
    args = parser.parse_args()
    print(f"model surface, seed sd {args.sd:g}°, {args.calibrations} calibrations a row, "
          "blind ladder (no surrogate), the same noise for both rules")  # fmt: skip
    print(f"{'target':>6}  {'tolerance from':<16} {'runs (mean ± se)':>17} {'median':>6} "
          f"{'converged':>9}  {'|β − target| true: mean':>24} {'p90':>5}")  # fmt: skip
    for target in (float(t) for t in args.targets.split(",")):
        for name, cls in (("own seeds", OwnScatterLadder), ("pooled scatter", Ladder)):
            runs, misses = [], []
            for calibration in range(args.calibrations):
                model = NoisyModel(calibration, args.sd)
                outcome = cls(target=target, start=START, settings=Calibration(max_runs=BUDGET),
                              mu_r_bounds=(0.0, 0.4), mu_r_first_step=0.01,
                              evaluate=model).run()  # fmt: skip
                runs.append(len(model.runs))
                if outcome.status == "converged" and outcome.best is not None:
                    misses.append(abs(model_beta(outcome.best.stats.point) - target))
            se = np.std(runs) / math.sqrt(len(runs))
            print(f"{target:6g}  {name:<16} {np.mean(runs):9.2f} ± {se:.2f} "
                  f"{np.median(runs):6.0f} {len(misses):5d}/{len(runs):<5d} "
                  f"{np.mean(misses):24.2f} {np.percentile(misses, 90):5.2f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
