"""A calibration's valley checked with real runs: the surrogate fitted to every run of the
material, the valley traced (`demcal.calibrate.surrogate.valley`), a probe run where the
runs do not yet span the plane, and up to ``calibration.valley_checks`` valley points run
and marked confirmed or refuted. Drawn by `demcal.calibrate.outputs.valley_plot`."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from demcal.calibrate.execution.evaluator import Evaluator
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.ladder.rungs import BudgetExhausted, Outcome, Point, Stats, betas_by_point
from demcal.calibrate.record.journal import RunRecord, ValleyEntry
from demcal.calibrate.record.samples import material_samples
from demcal.calibrate.record.summary import ValleyCheck, ValleyRecord, ValleyRole
from demcal.calibrate.surrogate.valley import (
    Sample,
    Surrogate,
    ValleyPoint,
    spans_the_plane,
    valley,
)
from demcal.case import Calibration
from demcal.core.record_fields import finite_or_none
from demcal.measure.uncertainty import seed_scatter
from demcal.run.result import RunResult

MIN_CHECK_DISTANCE_MU_S = 0.1  # …at least this far in μs from the answer and each other


def pick_checks(
    points: list[ValleyPoint], answer: Point | None, how_many: int = 2
) -> list[ValleyPoint]:
    """Up to ``how_many`` valley points spread along μs away from the answer: each the
    one farthest from the answer and the points already taken (farthest-point
    sampling), at least MIN_CHECK_DISTANCE_MU_S from all of them."""
    taken: list[float] = [answer.mu_s] if answer is not None else []
    chosen: list[ValleyPoint] = []
    for _ in range(how_many):
        left = [p for p in points if p not in chosen]
        if not left:
            break
        far = max(left, key=lambda p: min((abs(p.mu_s - t) for t in taken), default=1.0))
        if taken and min(abs(far.mu_s - t) for t in taken) < MIN_CHECK_DISTANCE_MU_S:
            break
        chosen.append(far)
        taken.append(far.mu_s)
    return chosen


def check_valley(
    points: list[ValleyPoint],
    answer: Stats | None,
    target: float,
    tolerance: float,
    evaluate: Callable[[Point, int], Stats],
    wall_values: Callable[[Point], tuple[float, float]],
    seeds: int,
    how_many: int = 2,
) -> list[ValleyRecord]:
    """The answer and the valley as rows; the picked points run with ``seeds`` seeds and
    marked confirmed when β is within max(tolerance, 2 standard errors) of the target."""
    answer_point = answer.point if answer is not None else None
    checks = {id(p) for p in pick_checks(points, answer_point, how_many)}
    rows = []
    if answer is not None:
        rows.append(
            _row(
                answer.point,
                math.nan,
                (math.nan, math.nan),
                "answer",
                answer,
                target,
                tolerance,
                wall_values,
            )
        )
    for p in points:
        stats = None
        point = Point.of(p.mu_s, p.mu_r)
        if id(p) in checks:
            try:
                stats = evaluate(point, seeds)
            except BudgetExhausted:
                stats = None
        rows.append(
            _row(
                point,
                p.beta_sd,
                (p.mu_r_low, p.mu_r_high),
                "valley",
                stats,
                target,
                tolerance,
                wall_values,
            )
        )
    return rows


def _row(
    point: Point,
    sd: float,
    band: tuple[float, float],
    role: ValleyRole,
    stats: Stats | None,
    target: float,
    tolerance: float,
    wall_values: Callable[[Point], tuple[float, float]],
) -> ValleyRecord:
    mu_s_pw, mu_r_pw = wall_values(point)
    check: ValleyCheck = "not run"
    beta, stderr, n = None, None, 0
    if stats is not None and not stats.n:
        check = "no angle"  # run, but no run ended ok (not settled, failed)
    if stats is not None and stats.n:
        error = stats.error
        beta, n = error.mean, error.n
        stderr = error.scatter if math.isfinite(error.scatter) else None
        allowed = max(tolerance, 2.0 * (stderr or 0.0))
        check = "confirmed" if abs(beta - target) <= allowed else "refuted"
    return ValleyRecord(
        mu_s_pp=point.mu_s,
        mu_r_pp=point.mu_r,
        mu_s_pw=mu_s_pw,
        mu_r_pw=mu_r_pw,
        predicted_beta_sd_deg=finite_or_none(sd),
        mu_r_pp_low=finite_or_none(band[0]),
        mu_r_pp_high=finite_or_none(band[1]),
        role=role,
        check=check,
        measured_beta_deg=beta,
        measured_stderr_deg=stderr,
        seeds=n,
    )


def _probes(answer: Point, friction: FrictionCase) -> list[Point]:
    return probe_points(
        answer, friction.base.calibration, friction.mu_r_bounds(), friction.mu_r_first_step()
    )


def probe_points(
    answer: Point,
    s: Calibration,
    mu_r_bounds: tuple[float, float],
    mu_r_first_step: float,
) -> list[Point]:
    """Points across the valley from the answer, within the bounds: μs one ladder step
    down with μr one step up (from its first step when it is zero), then μs one step up
    with μr one step down (a calibration that ended at its start has only the answer)."""
    lo, hi = mu_r_bounds
    mu_r_up = answer.mu_r * s.mu_r_factor if answer.mu_r > 0 else mu_r_first_step
    across = Point.of(max(answer.mu_s / s.mu_s_factor, s.mu_s_min), min(max(mu_r_up, lo), hi))
    mu_r_down = max(answer.mu_r / s.mu_r_factor, lo)
    back = Point.of(min(answer.mu_s * s.mu_s_factor, s.mu_s_max), mu_r_down)
    return [p for p in (across, back) if p != answer]


@dataclass(frozen=True)
class ValleyOutcome:
    rows: list[ValleyRecord]
    surrogate: Surrogate | None
    samples: list[Sample]
    runs: int = 0  # LIGGGHTS runs executed for the valley (its probe and checks)


def valley_budget(settings: Calibration) -> int:
    """The runs the valley may take beyond the ladder's budget: its checks at the
    calibration's replicates, a probe at replicates and one at the scout's seeds. Said
    with the budget from the start, so that the budget a user reads never grows."""
    return (settings.valley_checks + 1) * settings.replicates + settings.scout_seeds


def run_valley(
    friction: FrictionCase,
    outcome: Outcome,
    runs: list[RunResult],
    evaluator: Evaluator,
    target: float,
    shared: Sequence[RunRecord] = (),
) -> ValleyOutcome:
    """Fit the surrogate to the calibration's own runs (its journal) and every other run
    of the material in the cache, trace the valley, and run ``calibration.valley_checks``
    of its points with the calibration's replicates (beyond the ladder's budget)."""
    settings = friction.base.calibration
    executed_before = evaluator.executed
    best = outcome.best.stats if outcome.best is not None else None
    # real runs beyond the ladder's budget only for an answer worth checking: a spent
    # budget stays spent (the valley is then predicted, not run)
    # a jammed answer too: the valley's checks may find a pair that flows
    checked = (
        outcome.status in ("converged", "unreachable", "jammed") and settings.valley_checks > 0
    )
    if checked:  # the checks, and up to two probes
        evaluator.max_runs += valley_budget(settings)
    probes = _probes(best.point, friction) if checked and best is not None else []
    samples = _probed_samples(friction, evaluator, shared, runs, probes)
    tolerance = outcome.tolerance_deg
    if not math.isfinite(tolerance):
        tolerance = settings.tolerance_deg
    surrogate = None
    points: list[ValleyPoint] = []
    if spans_the_plane(samples):
        scatter = seed_scatter(list(betas_by_point(outcome.rungs).values()))
        surrogate = Surrogate(samples, friction.bounds.mu_s, friction.bounds.mu_r, scatter)
        points = valley(surrogate, target)
    points = _kept_valley(evaluator, points)
    # unchecked (a spent budget), every point is a row marked "not run"
    rows = check_valley(
        points,
        best,
        target,
        tolerance,
        evaluator,
        friction.wall_values,
        settings.replicates,
        settings.valley_checks if checked else 0,
    )
    return ValleyOutcome(rows, surrogate, samples, evaluator.executed - executed_before)


def _probed_samples(
    friction: FrictionCase,
    evaluator: Evaluator,
    shared: Sequence[RunRecord],
    runs: list[RunResult],
    probes: list[Point],
) -> list[Sample]:
    """The material's samples, with probes run until they span the plane: a ladder that
    moved one variable only says nothing of the other, so probes across the valley run
    with the scouts' seeds (they feed the surrogate; they claim nothing)."""
    samples = material_samples(friction, evaluator.journal.runs() + list(shared), runs)
    for probe in probes:
        if spans_the_plane(samples):
            break
        with contextlib.suppress(BudgetExhausted):  # then the valley is left empty
            evaluator(probe, friction.base.calibration.scout_seeds)
        samples = material_samples(friction, evaluator.journal.runs() + list(shared), runs)
    return samples


def _kept_valley(evaluator: Evaluator, points: list[ValleyPoint]) -> list[ValleyPoint]:
    """The valley as first traced, kept in the journal: a rerun, whose surrogate also
    sees the checks' runs, checks the same points and so repeats no run."""
    kept = evaluator.journal.of_kind(ValleyEntry)
    if kept:
        return list(kept[0].points)
    evaluator.journal.append(ValleyEntry(points=points))
    return points
