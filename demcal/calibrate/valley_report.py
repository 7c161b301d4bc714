"""A calibration's valley, checked and shown: valley points run for real and marked
confirmed or refuted, ``valley.csv`` and ``valley.png`` (see `demcal.calibrate.valley`)."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.calibrate.cache_samples import cache_samples
from demcal.calibrate.evaluate import Evaluator, FrictionCase
from demcal.calibrate.journal import RunRecord, ValleyEntry, ValleyPointLine
from demcal.calibrate.rungs import BudgetExhausted, Outcome, Point, Stats, betas_by_point
from demcal.calibrate.valley import (
    Sample,
    Surrogate,
    ValleyPoint,
    spans_the_plane,
    valley,
)
from demcal.case import Calibration
from demcal.core.figures import pyplot, save_figure
from demcal.measure.uncertainty import seed_scatter
from demcal.run.result import RunResult

MIN_CHECK_DISTANCE_MU_S = 0.1  # …at least this far in μs from the answer and each other
# valley.png draws the predicted β only where the surrogate's sd is at most this (°): far
# from every run its plane is extrapolated (it has predicted angles over 90° there)
SHOWN_SD_DEG = 3.0


def shown_surface(mean: np.ndarray, sd: np.ndarray) -> np.ma.MaskedArray:
    """The predicted β valley.png draws: clipped to 0–90° (an angle of repose), and
    masked where the predicted sd exceeds SHOWN_SD_DEG."""
    return np.ma.masked_where(sd > SHOWN_SD_DEG, np.clip(mean, 0.0, 90.0))


@dataclass(frozen=True)
class ValleyRow:
    """A row of valley.csv: a predicted pair, and what real runs said of it."""

    mu_s_pp: float
    mu_r_pp: float
    mu_s_pw: float
    mu_r_pw: float
    predicted_beta_sd_deg: float
    mu_r_pp_low: float
    mu_r_pp_high: float
    role: str  # "answer" (the ladder's) or "valley"
    check: str  # "confirmed", "refuted", "no angle" (its runs failed) or "not run"
    measured_beta_deg: float | None = None
    measured_stderr_deg: float | None = None
    seeds: int = 0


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
) -> list[ValleyRow]:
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
    role: str,
    stats: Stats | None,
    target: float,
    tolerance: float,
    wall_values: Callable[[Point], tuple[float, float]],
) -> ValleyRow:
    mu_s_pw, mu_r_pw = wall_values(point)
    check, beta, stderr, n = "not run", None, None, 0
    if stats is not None and not stats.n:
        check = "no angle"  # run, but no run ended ok (not settled, failed)
    if stats is not None and stats.n:
        error = stats.error
        beta, n = error.mean, error.n
        stderr = error.scatter if math.isfinite(error.scatter) else None
        allowed = max(tolerance, 2.0 * (stderr or 0.0))
        check = "confirmed" if abs(beta - target) <= allowed else "refuted"
    return ValleyRow(
        point.mu_s, point.mu_r, mu_s_pw, mu_r_pw, sd, *band, role, check, beta, stderr, n
    )


def row_record(row: ValleyRow) -> dict[str, object]:
    """A row as strict JSON holds it (None where nothing was predicted)."""
    return {
        k: None if isinstance(v, float) and not math.isfinite(v) else v
        for k, v in asdict(row).items()
    }


def write_valley_csv(path: Path, rows: list[ValleyRow]) -> Path:
    from demcal.core.atomic import write_text_atomic

    frame = pd.DataFrame([asdict(r) for r in rows], columns=list(ValleyRow.__dataclass_fields__))
    write_text_atomic(path, frame.to_csv(index=False, float_format="%.6g"))
    return path


def plot_valley(
    path: Path,
    surrogate: Surrogate | None,
    samples: list[Sample],
    rows: list[ValleyRow],
    target: float,
) -> Path:
    """The predicted β over the friction plane, the target's line with its μr band, the
    runs it was fitted to, the answer, and the checked valley points."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
    if surrogate is not None:
        _draw_surface(fig, ax, surrogate)
    _draw_valley(ax, [r for r in rows if r.role == "valley"], target)
    ax.scatter(
        [p.mu_s for p in samples], [p.mu_r for p in samples], s=12, c="k", label="runs in the cache"
    )
    _draw_checks(ax, rows)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper right")
    ax.set_xlabel("μs particle–particle")
    ax.set_ylabel("μr particle–particle (case convention)")
    ax.set_title("one angle fixes a line: the pairs predicted to give the target", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def _draw_surface(fig: Any, ax: Any, surrogate: Surrogate) -> None:
    """The predicted β where the surrogate is sure enough; grey where it is not."""
    s = np.linspace(*surrogate.mu_s_bounds, 60)
    r = np.linspace(*surrogate.mu_r_bounds, 60)
    grid_s, grid_r = np.meshgrid(s, r)
    mean, sd = surrogate.predict(grid_s.ravel(), grid_r.ravel())
    surface = shown_surface(mean, sd).reshape(grid_s.shape)
    if surface.count():
        shown = ax.contourf(grid_s, grid_r, surface, levels=14, cmap="viridis", alpha=0.8)
        fig.colorbar(shown, ax=ax, label="predicted β (°)")
    ax.set_facecolor("0.85")  # what is left bare: too far from the runs to predict
    ax.text(
        0.01,
        0.99,
        f"grey: predicted sd over {SHOWN_SD_DEG:g}° (far from the runs)",
        transform=ax.transAxes,
        fontsize=7,
        va="top",
    )


def _draw_valley(ax: Any, valley: list[ValleyRow], target: float) -> None:
    """The pairs predicted to give the target, with the band of ±2 predicted sd."""
    if not valley:
        return
    mu_s = [r.mu_s_pp for r in valley]
    ax.plot(mu_s, [r.mu_r_pp for r in valley], "w-", lw=2, label=f"predicted β = {target:g}°")
    ax.fill_between(
        mu_s,
        [r.mu_r_pp_low for r in valley],
        [r.mu_r_pp_high for r in valley],
        color="w",
        alpha=0.25,
        label="±2 predicted sd",
    )


def _draw_checks(ax: Any, rows: list[ValleyRow]) -> None:
    """The answer and each checked valley point, marked by what its runs said."""
    marks = {"answer": ("*", "orange"), "confirmed": ("o", "lime"), "refuted": ("X", "red")}
    for r in rows:
        key = "answer" if r.role == "answer" else r.check
        if key in marks:
            shape, colour = marks[key]
            ax.scatter(
                [r.mu_s_pp],
                [r.mu_r_pp],
                marker=shape,
                s=120,
                c=colour,
                edgecolors="k",
                zorder=5,
                label=key,
            )


def material_samples(
    friction: FrictionCase, own: list[RunRecord], runs: list[RunResult], observable: str = "beta"
) -> list[Sample]:
    """The calibration's own runs (its journal) and every other run of the material in
    the run cache, as surrogate samples of β (or of another of the journaled numbers,
    ``observable``)."""
    ok = [r for r in own if r.ok and getattr(r, observable) is not None]
    seen = {r.run_dir for r in ok if r.run_dir}
    # the journal's pairs, quantised as the ladder made them (Point.of)
    samples = [Sample(r.mu_s, r.mu_r, float(getattr(r, observable))) for r in ok]
    others = [r for r in runs if r.run_dir not in seen]
    return samples + cache_samples(friction, others, observable)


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
    rows: list[ValleyRow]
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
        surrogate = Surrogate(
            samples, (settings.mu_s_min, settings.mu_s_max), friction.mu_r_bounds(), scatter
        )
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
        return [ValleyPoint(**p.model_dump()) for p in kept[0].points]
    lines = [ValleyPointLine(**{k: float(v) for k, v in asdict(p).items()}) for p in points]
    evaluator.journal.append(ValleyEntry(points=lines))
    return points
