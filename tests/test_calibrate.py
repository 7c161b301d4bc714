"""The friction ladder against deterministic fake measurements (no LIGGGHTS)."""

import math
import zlib

import numpy as np
import pytest

from demcal.calibrate.ladder.climb import Ladder
from demcal.calibrate.ladder.rungs import BudgetExhausted, Point, Stats
from demcal.case import Calibration


class FakeBench:
    """β(μs, μr) plus seeded noise, counting 'runs' like the real evaluator."""

    def __init__(self, beta, noise_sd=0.0, max_runs=30, seed=0):
        self.beta = beta
        self.noise_sd = noise_sd
        self.max_runs = max_runs
        self.seed = seed
        self.runs: dict[tuple[str, int], float] = {}

    def __call__(self, point: Point, n: int) -> Stats:
        betas = []
        for s in range(1, n + 1):
            key = (point.key(), s)
            if key not in self.runs:
                if len(self.runs) >= self.max_runs:
                    raise BudgetExhausted
                # crc32, not hash(): str hashes change from one process to the next
                rng = np.random.default_rng(zlib.crc32(f"{point.key()}/{s}/{self.seed}".encode()))
                self.runs[key] = self.beta(point) + rng.normal(0, self.noise_sd)
            betas.append(self.runs[key])
        return Stats(point=point, betas=tuple(betas), seeds=tuple(range(1, n + 1)))


START = Point(0.4, 0.05e-3)


def ladder(bench, target, start=START, **settings):
    if "max_runs" not in settings:
        settings["max_runs"] = bench.max_runs
    return Ladder(
        target=target,
        start=start,
        settings=Calibration(**settings),
        mu_r_bounds=(0.0, 1.0e-3),
        mu_r_first_step=0.025e-3,
        evaluate=bench,
    )


def monotone(p: Point) -> float:
    return 20.0 + 12.0 * math.tanh(p.mu_s / 0.6) + 15000.0 * p.mu_r


def thesis_like(p: Point) -> float:
    # static friction saturates, and falls past 0.9, as in the thesis rungs 1–4;
    # rolling friction keeps raising β
    s = min(p.mu_s, 0.9) - 0.5 * max(p.mu_s - 0.9, 0.0)
    return 22.0 + 12.0 * s + 12000.0 * p.mu_r


def test_monotone_converges_on_the_static_ladder():
    bench = FakeBench(monotone)
    outcome = ladder(bench, 30.0).run()
    assert outcome.status == "converged"
    assert abs(outcome.best.stats.beta - 30.0) <= 0.5
    assert outcome.best.stats.n == 5  # confirmed with 5 seeds
    assert outcome.best.role == "confirm"
    assert len(bench.runs) <= 30


def test_a_fall_raises_rolling_friction_at_that_rung():
    bench = FakeBench(thesis_like)
    run = ladder(bench, 38.0, mu_s_max=1.35)
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    roles = [(r.role, r.stats.point) for r in run.rungs]
    # μs climbs 0.4 → 0.6 → 0.9 → 1.35; at 1.35 β falls, so μr is doubled there
    mu_s = [p.mu_s for role, p in roles if role == "ladder"]
    assert mu_s[:3] == [0.6, 0.9, 1.35]
    falls = [i for i, (role, _) in enumerate(roles) if role == "raise"]
    assert falls, "the fall at μs 1.35 must raise μr at that rung"
    raised = roles[falls[0]][1]
    assert raised.mu_s == 1.35 and raised.mu_r == pytest.approx(0.1e-3)
    accepted = [r.stats.beta for r in run.rungs if r.accepted and r.role != "confirm"]
    assert accepted == sorted(accepted)  # the ladder climbs: β(n−1) < β(n)


def test_rolling_first_mirror():
    bench = FakeBench(monotone)
    run = ladder(bench, 32.0, first="rolling")
    outcome = run.run()
    assert outcome.status == "converged"
    first_move = next(r.stats.point for r in run.rungs if r.role == "ladder")
    assert first_move.mu_s == 0.4 and first_move.mu_r == pytest.approx(0.1e-3)


def test_noisy_measurements_converge_within_noise_aware_tolerance():
    bench = FakeBench(monotone, noise_sd=1.2, seed=7)
    run = ladder(bench, 29.0)
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    best = outcome.best.stats
    # σ pooled over every pair at its largest measurement (a confirmation holds its
    # rung's seeds, so they count once)
    largest = {}
    for r in run.rungs:
        if r.stats.n >= len(largest.get(r.stats.point, ())):
            largest[r.stats.point] = r.stats.betas
    groups = [np.asarray(b) for b in largest.values() if len(b) > 1]
    dof = sum(len(g) - 1 for g in groups)
    sigma = math.sqrt(sum(((g - g.mean()) ** 2).sum() for g in groups) / dof)
    assert outcome.tolerance_deg == pytest.approx(max(0.5, 2 * sigma / math.sqrt(best.n)))
    assert abs(best.beta - 29.0) <= outcome.tolerance_deg


def _spread(mean: float, n: int) -> tuple[float, ...]:
    """n seeds' β about ``mean`` with an sd of 1° at three seeds."""
    return tuple(mean + d for d in (-1.0, 0.0, 1.0, -1.0, 1.0, 0.0, 0.0)[:n])


def test_a_confirmation_whose_seeds_agree_closely_is_held_to_the_pooled_scatter():
    # beyond the start every pair reads 44.3° with an sd of 0.1° (seeds that happen to
    # agree), 0.7° from 45°; the start and an earlier target's pair near 45° say σ is
    # about 0.9°.
    # Its own standard error would hold the confirmation to the 0.5° floor; the pooled
    # σ to 2σ/√5 = 0.8°, which it meets
    def evaluate(point: Point, n: int) -> Stats:
        if point == START:
            betas = _spread(42.0, n)
        else:
            betas = tuple(44.3 + d for d in (-0.1, 0.0, 0.1, -0.1, 0.1)[:n])
        return Stats(point=point, betas=betas, seeds=tuple(range(1, n + 1)))

    run = ladder(evaluate, 45.0, max_runs=30)
    run.scatter_prior = {Point(0.9, 0.0): (45.0, 47.0) * 5}
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    assert outcome.best.stats.beta == pytest.approx(44.3)
    assert outcome.best.stats.stderr < 0.1
    # squares and dof of the prior, the start, and the rung's 5 confirmed seeds (its first
    # 3 among them, counted once)
    sigma = math.sqrt((10.0 + 2.0 + 0.04) / (9 + 2 + 4))
    assert run.seed_sd == pytest.approx(sigma)
    assert outcome.tolerance_deg == pytest.approx(2 * run.seed_sd / math.sqrt(5))


def test_the_seed_scatter_pools_every_pair_and_the_other_targets():
    def evaluate(point: Point, n: int) -> Stats:
        return Stats(point=point, betas=_spread(30.0, n), seeds=tuple(range(1, n + 1)))

    run = ladder(evaluate, 45.0, max_runs=30)
    assert run.seed_sd == 1.0  # nothing measured: the default
    run._measure(START, "start")
    assert run.seed_sd == pytest.approx(1.0)
    # an earlier target's pair with an sd of 3°, 2 dof: (2·1 + 2·9) / 4
    run.scatter_prior = {Point(0.9, 0.0): (27.0, 30.0, 33.0)}
    assert run.seed_sd == pytest.approx(math.sqrt(5.0))
    # the start's own confirmation replaces its 3 seeds, not adds to them: squares 4 over
    # 4 dof and 18 over 2
    run._measure(START, "confirm", 5)
    assert run.seed_sd == pytest.approx(math.sqrt((4.0 + 18.0) / 6.0))


def test_a_steep_target_is_judged_with_the_scatter_near_it():
    # heaps near 30° scatter by 0.5°, near 48° by 2°: a 48° target's tolerance takes
    # the 2° (pooled over every pair it would be 1.1°)
    run = ladder(lambda p, n: Stats(p, (), ()), 48.0, max_runs=30)
    run.scatter_prior = {Point(0.3, i * 1e-5): (29.5, 30.0, 30.5) for i in range(5)}
    run.scatter_prior |= {
        Point(0.9, 1e-4): (45.0, 47.0, 49.0),
        Point(1.0, 1e-4): (46.0, 48.0, 50.0),
    }
    assert run.seed_sd == pytest.approx(2.0)


def test_small_noisy_dip_is_not_a_fall():
    # A dip smaller than the noise must not switch the variable.
    def flat_then_rising(p: Point) -> float:
        return 25.0 + (0.3 if p.mu_s == 0.6 else 0.0) + 20000.0 * p.mu_r + 3 * p.mu_s

    bench = FakeBench(flat_then_rising, noise_sd=1.0, seed=3)
    run = ladder(bench, 33.0)
    run.run()
    assert run.rungs[1].role == "ladder"
    # every rung, not the first three: without noise awareness the raise comes at the
    # fourth (checked below with the noise switched off)
    assert all(r.role != "raise" for r in run.rungs)
    deaf = ladder(FakeBench(flat_then_rising, noise_sd=1.0, seed=3), 33.0)
    deaf.noise_z = 0.0
    deaf.run()
    assert any(r.role == "raise" for r in deaf.rungs)


def test_a_rung_goes_to_its_confirmation_only_within_two_standard_errors():
    # the start reads 41.5° over 3 seeds with an sd of 1°: 1.5° off the target, beyond
    # 2σ/√3 = 1.15°, so the ladder climbs on instead of confirming it
    def evaluate(point: Point, n: int) -> Stats:
        mean = 41.5 if point == START else 41.5 + 100.0 * (point.mu_s - START.mu_s)
        return Stats(point=point, betas=_spread(mean, n), seeds=tuple(range(1, n + 1)))

    run = ladder(evaluate, 43.0, max_runs=30)
    outcome = run.run()
    assert run.rungs[1].role == "ladder", [r.role for r in run.rungs]
    assert outcome.status == "converged", outcome.message


def test_a_static_rung_that_raises_nothing_hands_the_ladder_to_rolling_friction():
    # β does not depend on μs at all: the first μs rung raises nothing, so μs has
    # saturated there and μr leads from it, instead of climbing μs to its bound first
    bench = FakeBench(lambda p: 25.0 + 20000.0 * p.mu_r)
    run = ladder(bench, 30.0)
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    moves = [r.stats.point for r in run.rungs if r.role == "ladder"]
    assert moves[0] == Point(0.6, START.mu_r)
    assert all(p.mu_s == 0.6 for p in moves[1:]) and moves[1].mu_r > START.mu_r
    assert max(r.stats.point.mu_s for r in run.rungs) == 0.6


def test_after_a_fall_rolling_friction_leads_the_ladder():
    # β falls 3° once μs passes 0.5 and rises with μr: μr is raised at the fallen rung,
    # and the ladder goes on in μr from there instead of trying μs 0.9 next
    bench = FakeBench(lambda p: 25.0 - (3.0 if p.mu_s > 0.5 else 0.0) + 20000.0 * p.mu_r)
    run = ladder(bench, 31.0)
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    roles = [(r.role, r.stats.point) for r in run.rungs]
    assert roles[1] == ("ladder", Point(0.6, START.mu_r))
    assert roles[2][0] == "raise" and roles[2][1].mu_s == 0.6
    assert all(p.mu_s == 0.6 for _, p in roles[3:])  # μs stays where it saturated


def test_unreachable_names_the_bound():
    bench = FakeBench(lambda p: 20.0 + 5.0 * p.mu_s + 2000.0 * p.mu_r, max_runs=200)
    outcome = ladder(bench, 60.0).run()
    assert outcome.status == "unreachable"
    assert "upper bounds (μs_max 1, μr_max 0.001) bind" in outcome.message
    assert "reached there: rung" in outcome.message and "the thesis also moved" in outcome.message
    assert outcome.best.stats.point == Point(1.0, 1.0e-3)  # friction ≤ 1 by default


def test_budget_ends_the_calibration():
    bench = FakeBench(monotone, max_runs=7)
    outcome = ladder(bench, 40.0, max_runs=7).run()
    assert outcome.status == "budget_exhausted"
    assert len(bench.runs) == 7
    assert outcome.best is not None


def test_target_below_the_start_descends():
    bench = FakeBench(monotone)
    outcome = ladder(bench, 24.0).run()
    assert outcome.status == "converged", outcome.message
    assert outcome.best.stats.point.mu_s < 0.4


def test_start_already_on_target_is_confirmed():
    bench = FakeBench(monotone)
    start = Point(0.4, 0.05e-3)
    outcome = ladder(bench, monotone(start)).run()
    assert outcome.status == "converged"
    assert outcome.best.stats.point == start
    assert len(bench.runs) == 5


def glass_like(p: Point) -> float:
    # fitted to the reference ladders of cases/glass_spheres.yaml: μs saturates near
    # 30°, rolling friction adds about 3.5° per 0.1 mm
    return 30.5 - 10.2 * math.exp(-(p.mu_s - 0.4) / 0.38) + 3.5e4 * (p.mu_r - 5e-05)


@pytest.mark.parametrize("seed", range(5))
def test_scouting_reaches_a_steep_target_in_fewer_runs(seed):
    runs = {}
    for scout_seeds in (1, 3):
        bench = FakeBench(glass_like, noise_sd=1.0, max_runs=60, seed=seed)
        outcome = ladder(bench, 48.4, scout_seeds=scout_seeds, max_runs=60).run()
        assert outcome.status == "converged", outcome.message
        assert abs(outcome.best.stats.beta - 48.4) <= outcome.tolerance_deg
        runs[scout_seeds] = len(bench.runs)
    assert runs[1] < runs[3]
    assert runs[1] <= 30


def test_scouted_rungs_are_topped_up_near_the_target():
    bench = FakeBench(glass_like, noise_sd=1.0, max_runs=60, seed=3)
    lad = ladder(bench, 35.0, max_runs=60)
    outcome = lad.run()
    assert outcome.status == "converged"
    for rung in lad.rungs:
        near = abs(rung.stats.beta - 35.0) <= lad.scout_margin()
        if rung.role in ("ladder", "raise") and near:
            assert rung.stats.n == 3, rung  # topped up
    assert any(r.stats.n == 1 for r in lad.rungs)  # and far rungs were scouted


def test_the_ladder_places_a_rung_where_the_proposer_predicts_the_target():
    # a proposer interpolating the true surface between a and b: the first rung whose step
    # would pass 31° is placed on the target, and is then within tolerance
    def exact(a: Point, b: Point) -> float | None:
        fa, fb = monotone(a) - 31.0, monotone(b) - 31.0
        return fa / (fa - fb) if fa * fb < 0 else None

    bench = FakeBench(monotone)
    run = ladder(bench, 31.0)
    run.propose = exact
    outcome = run.run()
    assert outcome.status == "converged", outcome.message
    aimed = [r for r in run.rungs if r.surrogate]
    assert len(aimed) == 1 and aimed[0].role == "ladder"
    assert monotone(aimed[0].stats.point) == pytest.approx(31.0, abs=0.5)  # the tolerance
    assert [r.role for r in run.rungs][-1] == "confirm" and run.rungs[-1].stats.point == (
        aimed[0].stats.point
    )
    blind = FakeBench(monotone)
    ladder(blind, 31.0).run()
    assert len(bench.runs) < len(blind.runs)  # the aimed rung saved the bracket's refinement


def test_an_aimed_rung_goes_at_least_part_of_the_way_and_refinements_follow_the_proposer():
    calls = []

    def near(a: Point, b: Point) -> float:
        calls.append((a, b))
        return 0.01  # "the target is right here": still AIM_MIN of the way

    bench = FakeBench(monotone)
    run = ladder(bench, 31.5)
    run.propose = near
    run.run()
    first = run.rungs[1]
    assert first.surrogate and first.stats.point.mu_s == pytest.approx(0.4 + 0.35 * 0.2)
    refined = [r for r in run.rungs if r.role == "refine"]
    assert all(r.surrogate for r in refined)  # placed by the proposer (t clamped to 0.1)
    assert (START, Point.of(0.6, START.mu_r)) == calls[0]  # asked about the first step
