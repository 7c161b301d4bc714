"""The ladder's decisions under seed noise, without LIGGGHTS: many seeded calibrations on a
model β surface (`model_surface.py`: the reference case's surface and its measured seed
noise, rising with β), the runs each needed, and whether what each states is true.

One LIGGGHTS benchmark of the ladder (`bench_calibrate.py`) is one draw of a noisy
process: the same method can take 8 runs or 14 to the same target. This replays the
ladder's own code (`demcal.calibrate.ladder.climb.Ladder`) on the model, where the truth at
every pair is known, and measures (`demcal.calibrate.surrogate.coverage`):

- per target, the runs of the answer, the share of answers whose true β lies within the
  stated 95 % interval (goal ≥ 95 %), within the tolerance, and the true miss from the
  target (mean, p90); beside it, the old statement "± one standard error of the answer's
  own seeds";
- for the valley: each check's true miss over its predicted sd (goal: within ±2 in ≥ 90 %
  of checks), and the same for the surrogate's proposals (aimed rungs, refinements).

Methods, on the same draws (the same β at the same pair and seed):

- ``ladder``: `demcal calibrate CASE --target 35,42,48.4` with
  ``calibration.local_answer: false``: the targets in order through one model cache,
  the surrogate's start and aimed rungs, 5 seeds to confirm, the valley checked after
  each target (probes of one seed across it while the runs do not span the plane, then
  2 points × 3 seeds);
- ``local``: the same, and an answer the surrogate's posterior over every run so far is
  as sure of as a confirmation's seeds needs no confirmation (`demcal.calibrate.ladder.answer`);
- ``oracle``: a blind ladder started on the model's answer at the case's μs (what the
  seeds and the confirmation alone cost).

    python benchmarks/bench_ladder_noise.py --draws 1000
    python benchmarks/bench_ladder_noise.py --draws 200 --methods ladder,local

Goals on the model (issue 31): one target ≤ 8 runs on average, a further one ≤ 6 in
≥ 80 % of draws, the three ≤ 24 on average, each with coverage ≥ 95 %. A model, not a
measurement: it tells which method costs fewer runs for the same noise and whether its
intervals hold on a smooth surface, not what a real calibration costs.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from model_surface import (
    BUDGET,
    MU_R_BOUNDS,
    MU_R_FIRST_STEP,
    MU_S_BOUNDS,
    SD_PER_DEG,
    SEED_SD_DEG,
    START,
    NoisyModel,
    model_beta,
    model_mu_r,
)

from demcal.calibrate.checks.valley_checks import pick_checks, probe_points
from demcal.calibrate.execution.local_model import posterior
from demcal.calibrate.ladder.climb import Ladder
from demcal.calibrate.ladder.rungs import Outcome, Point, betas_by_point
from demcal.calibrate.surrogate.coverage import Prediction, StatedAnswer, coverage, z_scores
from demcal.calibrate.surrogate.valley import (
    Surrogate,
    crossing_prediction,
    fit_surrogate,
    guess_start,
    spans_the_plane,
    valley,
)
from demcal.case import Calibration

ONE_TARGET_MEAN_RUNS, LATER_RUNS, LATER_SHARE, TOTAL_MEAN_RUNS = 8, 6, 0.8, 24
COVERAGE_GOAL, Z_GOAL = 0.95, 0.90
VALLEY_CHECKS, CHECK_SEEDS, PROBE_SEEDS = 2, 3, 1


@dataclass
class TargetResult:
    """One target of one draw: the answer's runs and what it stated, and the predictions."""

    runs: int
    answer: StatedAnswer | None  # None unless converged
    old: StatedAnswer | None  # the same answer stated as ± one standard error
    checks: list[Prediction] = field(default_factory=list)
    proposals: list[Prediction] = field(default_factory=list)


class Surfaces:
    """The surrogate over a model's runs so far, as `demcal calibrate` fits it."""

    def __init__(self, model: NoisyModel) -> None:
        self.model = model

    def fit(self) -> Surrogate | None:
        return fit_surrogate(self.model.samples(), MU_S_BOUNDS, MU_R_BOUNDS)

    def local(self, point: Point) -> tuple[float, float, int] | None:
        return posterior(self.model.samples(), MU_S_BOUNDS, MU_R_BOUNDS, point)


def chained(draw: int, targets: list[float], method: str) -> list[TargetResult]:
    """The targets in order through one model cache, as one calibration folder runs them."""
    model = NoisyModel(draw, budget=len(targets) * (BUDGET + 10))
    surfaces = Surfaces(model)
    prior: dict[Point, tuple[float, ...]] = {}
    out = []
    for target in targets:
        before = len(model.runs)
        guess = guess_start(model.samples(), MU_S_BOUNDS, MU_R_BOUNDS, target, START)
        start = START if guess is None else Point.of(guess.mu_s, guess.mu_r)
        proposals: list[Prediction] = []

        def propose(
            a: Point, b: Point, target: float = target, proposals: list[Prediction] = proposals
        ) -> float | None:
            found = crossing_prediction(model.samples(), MU_S_BOUNDS, MU_R_BOUNDS, target, a, b)
            if found is None:
                return None
            t, sd = found
            at = Point(a.mu_s + t * (b.mu_s - a.mu_s), a.mu_r + t * (b.mu_r - a.mu_r))
            proposals.append(Prediction(target, sd, model_beta(at)))
            return t

        ladder = _ladder(
            target,
            start,
            model,
            propose=propose,
            scatter_prior=dict(prior),
            local_model=surfaces.local if method == "local" else None,
        )
        outcome = ladder.run()
        runs = len(model.runs) - before
        prior.update(betas_by_point(ladder.rungs))
        answer, old = _stated(outcome, target)
        result = TargetResult(runs, answer, old, proposals=proposals)
        if answer is not None:
            result.checks = _valley_checks(model, surfaces, outcome, target)
        out.append(result)
    return out


def _stated(outcome: Outcome, target: float) -> tuple[StatedAnswer | None, StatedAnswer | None]:
    if outcome.status != "converged" or outcome.best is None or outcome.stated is None:
        return None, None
    stats, stated = outcome.best.stats, outcome.stated
    truth = model_beta(stats.point)
    answer = StatedAnswer(target, stated.beta, stated.half_width_deg, outcome.tolerance_deg, truth)
    one_sigma = stats.error.combined if math.isfinite(stats.error.combined) else 0.0
    old = StatedAnswer(target, stats.beta, one_sigma, outcome.tolerance_deg, truth)
    return answer, old


def _valley_checks(
    model: NoisyModel, surfaces: Surfaces, outcome: Outcome, target: float
) -> list[Prediction]:
    """The valley traced after the answer, and its checks' true misses (their runs go
    into the model cache, as a calibration's do); probes across the valley first, with
    one seed, while the runs do not span the plane (`run_valley`'s)."""
    if outcome.best is None:
        return []
    answer = outcome.best.stats.point
    for probe in probe_points(answer, Calibration(), MU_R_BOUNDS, MU_R_FIRST_STEP):
        if spans_the_plane(model.samples()):
            break
        model(probe, PROBE_SEEDS)
    surrogate = surfaces.fit()
    if surrogate is None:
        return []
    points = valley(surrogate, target)
    checks = pick_checks(points, outcome.best.stats.point, VALLEY_CHECKS)
    out = []
    for p in checks:
        point = Point.of(p.mu_s, p.mu_r)
        model(point, CHECK_SEEDS)
        out.append(Prediction(target, p.beta_sd, model_beta(point)))
    return out


def oracle(draw: int, target: float) -> TargetResult:
    """A blind ladder started on the model's own answer at the case's μs."""
    model = NoisyModel(draw)
    start = Point.of(START.mu_s, model_mu_r(target, START.mu_s))
    answer, old = _stated(_ladder(target, start, model).run(), target)
    return TargetResult(len(model.runs), answer, old)


def _ladder(target: float, start: Point, model: NoisyModel, **options: Any) -> Ladder:
    """The ladder of the reference case's settings on the model."""
    return Ladder(
        target=target,
        start=start,
        settings=Calibration(max_runs=BUDGET),
        mu_r_bounds=MU_R_BOUNDS,
        mu_r_first_step=MU_R_FIRST_STEP,
        evaluate=model,
        **options,
    )


def _row(target: str, method: str, results: list[TargetResult], limit: str) -> str:
    runs = np.array([r.runs for r in results])
    answers = [r.answer for r in results if r.answer is not None]
    olds = [r.old for r in results if r.old is not None]
    now, before = coverage(answers), coverage(olds)
    se = runs.std() / math.sqrt(len(runs))
    return (
        f"| {target} | {method} | {runs.mean():.2f} ± {se:.2f} | {np.median(runs):.0f} | "
        f"{limit} | {len(answers)}/{len(results)} | {now.within_stated:.1%} | "
        f"{before.within_stated:.1%} | {now.within_tolerance:.1%} | {now.miss_mean:.2f} | "
        f"{now.miss_p90:.2f} |"
    )


HEADER = (
    "| target (°) | method | runs (mean ± se) | median | goal | converged | "
    "truth in stated 95 % E | truth in ± 1 se (old) | truth within tolerance | "
    "true miss mean (°) | p90 (°) |\n" + "|---" * 11 + "|"
)


def _goal(i: int, runs: np.ndarray) -> str:
    if i == 0:
        met = "met" if runs.mean() <= ONE_TARGET_MEAN_RUNS else "missed"
        return f"mean ≤ {ONE_TARGET_MEAN_RUNS}: {met}"
    share = float(np.mean(runs <= LATER_RUNS))
    return f"≤ {LATER_RUNS} in {share:.0%} (goal {LATER_SHARE:.0%})"


def report(targets: list[float], draws: int, methods: list[str]) -> None:
    """The table of runs and coverage per target and method, then the predictions."""
    print(
        f"model surface (benchmarks/model_surface.py), seed sd {SEED_SD_DEG:g}° + "
        f"{SD_PER_DEG:g}°/° above 42°, {draws} draws a method, the same draws for each\n"
    )
    print(HEADER)
    chains = {m: [chained(d, targets, m) for d in range(draws)] for m in methods if m != "oracle"}
    for i, target in enumerate(targets):
        for method, chain in chains.items():
            results = [c[i] for c in chain]
            goal = _goal(i, np.array([r.runs for r in results]))
            print(_row(f"{target:g}", method, results, goal))
        if "oracle" in methods:
            print(_row(f"{target:g}", "oracle", [oracle(d, target) for d in range(draws)], "—"))
    print()
    for method, chain in chains.items():
        total = np.array([sum(r.runs for r in c) for c in chain])
        every = [r for c in chain for r in c]
        answers = coverage([r.answer for r in every if r.answer is not None])
        met = "met" if total.mean() <= TOTAL_MEAN_RUNS else "missed"
        se = total.std() / math.sqrt(len(total))
        print(
            f"{method}: the {len(targets)} targets {total.mean():.2f} ± {se:.2f} runs (goal "
            f"mean ≤ {TOTAL_MEAN_RUNS}: {met}); {answers.line()} (goal ≥ {COVERAGE_GOAL:.0%})"
        )
        checks = z_scores([p for r in every for p in r.checks])
        print(f"  valley checks: {checks.line()} (goal ≥ {Z_GOAL:.0%})")
        print(f"  proposals: {z_scores([p for r in every for p in r.proposals]).line()}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", default="35,42,48.4")
    parser.add_argument("--draws", type=int, default=1000, help="calibrations a method")
    parser.add_argument("--methods", default="ladder,local,oracle")
    args = parser.parse_args()
    targets = [float(t) for t in args.targets.split(",")]
    report(targets, args.draws, args.methods.split(","))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
