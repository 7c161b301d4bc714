"""The ladder's decisions under seed noise, without LIGGGHTS: many seeded calibrations on a
model β surface, the runs each needed and how far its answer truly lies from the target.

One LIGGGHTS benchmark of the ladder (`bench_calibrate.py`) is one draw of a noisy
process: the same method can take 8 runs or 14 to the same target. This replays the
ladder's own code (`demcal.calibrate.ladder.Ladder`, blind: no surrogate) a thousand times per
target on a model of the reference case, β = 20 + 74 √μr − 18 exp(−μs / 0.1) degrees
(fitted by eye to its runs at μs 0.05–1, μr 0–0.1), with Gaussian seed noise, and
compares the tolerance from the pooled seed scatter (the ladder's) with the one from each
pair's own seeds (the ladder before 2026-12-17). A model, not a measurement: it tells
which rule costs fewer runs for the same noise, not what a real calibration costs.

``--goals`` measures the issue-15 goals on the same model instead: the targets in order
through one model cache with the surrogate as `demcal calibrate CASE --target 35,42,48.4`
uses it (`demcal.calibrate.valley`: the start from the cache, aimed rungs and refinements, the
scatter pooled over the targets), the share of draws within each goal (first target
≤ 12 runs, a further one ≤ 6, all ≤ 30); and an oracle's floor: a ladder started on the
model's own answer, whose runs are only what the seeds and the 5-seed confirmation cost.

    python benchmarks/bench_ladder_noise.py --calibrations 1000 --sd 1.0
    python benchmarks/bench_ladder_noise.py --goals --calibrations 200 --sd 0.9 --sd-per-deg 0.15

``--sd-per-deg`` lets the seed sd rise with β above 42°, as the reference case's does
(measured by chord: 0.8–0.9° at 35–37°, 1.0–1.1° at 43–45°, 1.6–2.4° at 47–49°).
"""

from __future__ import annotations

import argparse
import math
import zlib

import numpy as np
from bench_calibrate import FIRST_RUNS, LATER_RUNS, TOTAL_RUNS  # the goals, one place

from demcal.calibrate.ladder import Ladder
from demcal.calibrate.rungs import BudgetExhausted, Outcome, Point, Stats, betas_by_point
from demcal.calibrate.valley import Sample, crossing, guess_start
from demcal.case import Calibration

START = Point(0.4, 0.05)  # the reference case's pair (EDEM RVD = LIGGGHTS coefficients)
BUDGET = 40
MU_R_BOUNDS = (0.0, 0.4)
MU_R_FIRST_STEP = 0.01
BASE_DEG, ROLLING_DEG, STATIC_DEG, STATIC_SCALE = 20.0, 74.0, 18.0, 0.1


def model_beta(p: Point) -> float:
    return (
        BASE_DEG + ROLLING_DEG * math.sqrt(p.mu_r) - STATIC_DEG * math.exp(-p.mu_s / STATIC_SCALE)
    )


def model_mu_r(target: float, mu_s: float) -> float:
    """The μr at which the model gives ``target`` at ``mu_s`` (model_beta solved for μr)."""
    return ((target - BASE_DEG + STATIC_DEG * math.exp(-mu_s / STATIC_SCALE)) / ROLLING_DEG) ** 2


class NoisyModel:
    """β of seed s at a pair: the model plus noise drawn from (pair, seed, calibration)."""

    def __init__(
        self, calibration: int, sd: float, budget: int = BUDGET, sd_per_deg: float = 0.0
    ) -> None:
        self.calibration, self.sd, self.budget = calibration, sd, budget
        self.sd_per_deg = sd_per_deg
        self.runs: dict[tuple[Point, int], float] = {}

    def __call__(self, point: Point, n: int) -> Stats:
        betas = []
        for seed in range(1, n + 1):
            key = (point, seed)
            if key not in self.runs:
                if len(self.runs) >= self.budget:
                    raise BudgetExhausted
                tag = f"{point.key()}/{seed}/{self.calibration}".encode()
                beta = model_beta(point)
                # steeper heaps scatter more: sd + sd_per_deg · (β − 42°) above 42°
                sd = self.sd + self.sd_per_deg * max(0.0, beta - 42.0)
                self.runs[key] = beta + np.random.default_rng(zlib.crc32(tag)).normal(0.0, sd)
            betas.append(self.runs[key])
        return Stats(point=point, betas=tuple(betas), seeds=tuple(range(1, n + 1)))

    def samples(self) -> list[Sample]:
        """Every run so far, as the surrogate reads the run cache."""
        return [Sample(p.mu_s, p.mu_r, beta) for (p, _seed), beta in self.runs.items()]


class OwnScatterLadder(Ladder):
    """The tolerance from each pair's own seeds, max(tolerance_deg, 2 sd/√n)."""

    def tolerance(self, stats: Stats) -> float:
        se = stats.stderr if math.isfinite(stats.stderr) else 0.0
        return max(self.settings.tolerance_deg, 2.0 * se)


def chained(
    calibration: int, targets: list[float], sd: float, sd_per_deg: float = 0.0
) -> list[tuple[int, float]]:
    """The targets in order through one model cache with the surrogate: (runs, true miss
    of the answer, nan unless converged) per target."""
    model = NoisyModel(calibration, sd, len(targets) * BUDGET, sd_per_deg)
    settings = Calibration(max_runs=BUDGET)
    mu_s_bounds = (settings.mu_s_min, settings.mu_s_max)
    prior: dict[Point, tuple[float, ...]] = {}
    out = []
    for target in targets:
        before = len(model.runs)
        guess = guess_start(model.samples(), mu_s_bounds, MU_R_BOUNDS, target, START)
        start = START if guess is None else Point.of(guess.mu_s, guess.mu_r)

        def propose(a: Point, b: Point, target: float = target) -> float | None:
            return crossing(model.samples(), mu_s_bounds, MU_R_BOUNDS, target, a, b)

        ladder = Ladder(target=target, start=start, settings=settings, mu_r_bounds=MU_R_BOUNDS,
                        mu_r_first_step=MU_R_FIRST_STEP, evaluate=model, propose=propose,
                        scatter_prior=dict(prior))  # fmt: skip
        miss = _miss(ladder.run(), target)
        out.append((len(model.runs) - before, miss))
        prior.update(betas_by_point(ladder.rungs))
    return out


def oracle(calibration: int, target: float, sd: float, sd_per_deg: float) -> tuple[int, float]:
    """A blind ladder started on the model's own answer at the case's μs."""
    mu_r = model_mu_r(target, START.mu_s)
    model = NoisyModel(calibration, sd, sd_per_deg=sd_per_deg)
    ladder = Ladder(target=target, start=Point.of(START.mu_s, mu_r),
                    settings=Calibration(max_runs=BUDGET), mu_r_bounds=MU_R_BOUNDS,
                    mu_r_first_step=MU_R_FIRST_STEP, evaluate=model)  # fmt: skip
    miss = _miss(ladder.run(), target)
    return len(model.runs), miss


def _miss(outcome: Outcome, target: float) -> float:
    """How far the answer's true β lies from the target; nan unless converged."""
    if outcome.status != "converged" or outcome.best is None:
        return math.nan
    return abs(model_beta(outcome.best.stats.point) - target)


def goals(targets: list[float], calibrations: int, sd: float, sd_per_deg: float) -> None:
    """The share of draws within each goal, chained with the surrogate, and the oracle."""
    print(f"model surface, seed sd {sd:g}° + {sd_per_deg:g}°/° above 42°, {calibrations} "
          "draws; targets in order through "
          "one model cache, with the surrogate; oracle: started on the model's answer")  # fmt: skip
    print(f"{'target':>6}  {'ladder':<9} {'runs (mean ± se)':>17} {'median':>6} "
          f"{'within goal':>11}  {'miss mean':>9} {'p90':>5}")  # fmt: skip
    draws = [chained(c, targets, sd, sd_per_deg) for c in range(calibrations)]
    for i, target in enumerate(targets):
        limit = FIRST_RUNS if i == 0 else LATER_RUNS
        _row(target, "chained", [d[i] for d in draws], limit)
        _row(
            target,
            "oracle",
            [oracle(c, target, sd, sd_per_deg) for c in range(calibrations)],
            limit,
        )
    total = np.array([sum(runs for runs, _ in d) for d in draws])
    print(f"total (chained): {total.mean():.2f} ± {total.std() / math.sqrt(len(total)):.2f} "
          f"runs, median {np.median(total):.0f}, within {TOTAL_RUNS}: "
          f"{np.mean(total <= TOTAL_RUNS):.0%}")  # fmt: skip


def _row(target: float, name: str, results: list[tuple[int, float]], limit: int) -> None:
    runs = np.array([r for r, _ in results])
    misses = np.array([m for _, m in results])
    print(f"{target:6g}  {name:<9} {runs.mean():9.2f} ± {runs.std() / math.sqrt(len(runs)):.2f} "
          f"{np.median(runs):6.0f} {f'≤ {limit}: {np.mean(runs <= limit):.0%}':>11}  "
          f"{np.nanmean(misses):9.2f} {np.nanpercentile(misses, 90):5.2f}")  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", default="35,42,48.4")
    parser.add_argument("--calibrations", type=int, default=1000)
    parser.add_argument("--sd", type=float, default=1.0, help="seed scatter of β (°)")
    parser.add_argument("--goals", action="store_true", help="the issue-15 goals, chained")
    parser.add_argument("--sd-per-deg", type=float, default=0.0,
                        help="sd rise per degree of β above 42° (measured ~0.15)")  # fmt: skip
    args = parser.parse_args()
    if args.goals:
        targets = [float(t) for t in args.targets.split(",")]
        goals(targets, args.calibrations, args.sd, args.sd_per_deg)
        return 0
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
                              mu_r_bounds=MU_R_BOUNDS, mu_r_first_step=MU_R_FIRST_STEP,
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
