"""The search of a calibration to two targets (`demcal.calibrate.joint.model` says how), in
its calibration folder: design, proposals, the verdict, the summary."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from demcal.calibrate.execution.evaluator import BudgetExhausted, Evaluator
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.point import Point
from demcal.calibrate.inputs.request import SecondTarget
from demcal.calibrate.joint.model import (
    ANSWER_SEEDS,
    DESIGN_SEEDS,
    MAX_PROPOSALS,
    MAX_SEEDS,
    SCOUT_SEEDS,
    SECOND_OBSERVABLES,
    TOP_UP_SEEDS,
    Measured,
    Model,
    Verdict,
    design,
    enough_samples,
    fit_model,
    judge,
    measured_at,
    measured_region,
    observed,
    propose,
)
from demcal.calibrate.record.samples import material_samples
from demcal.calibrate.record.summary import (
    CalibrationStatus,
    IdentifiabilityRecord,
    TargetRecord,
)
from demcal.calibrate.surrogate.valley import MIN_SAMPLES, sample_points
from demcal.core.record_fields import finite_or_none
from demcal.measure.uncertainty import interval_half_width
from demcal.run.result import RunResult

Say = Callable[[str], None]
# Beyond this misfit (in seed sds squared, summed over both) the targets lie outside
# what the bounds reach: no pair to run.
UNREACHABLE_MISFIT = 2 * 3.0**2


@dataclass
class JointOutcome:
    """Where a joint search ended: its status and message, the answer (or the last
    proposal), what was measured there, the verdict, the models and every pair run."""

    status: CalibrationStatus = "budget_exhausted"
    message: str = ""
    point: Point | None = None
    beta: Measured | None = None
    other: Measured | None = None
    verdict: Verdict | None = None
    models: tuple[Model, Model] | None = None
    pairs: list[tuple[Point, str]] = field(default_factory=list)  # pair, role


@dataclass
class JointSearch:
    """One search over an evaluator (its journal holds every run)."""

    friction: FrictionCase
    evaluator: Evaluator
    target: float
    second: SecondTarget
    cache: list[RunResult]
    say: Say
    stage: Say = lambda _name: None  # names what the next runs are for (progress lines)
    beta_target_se: float = 0.0  # the standard error of β's target (lab heaps), °
    precision: tuple[float, float] | None = None  # the half-widths a pin needs (None: default)

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return self.friction.bounds.mu_s, self.friction.bounds.mu_r

    def models(self) -> tuple[Model, Model]:
        """Both surrogates over the calibration's runs and the cache's."""
        own = self.evaluator.journal.runs()
        samples = {
            name: material_samples(self.friction, own, self.cache, name)
            for name in ("beta", self.second.observable)
        }
        targets = {"beta": self.target, self.second.observable: self.second.value}
        beta, other = (fit_model(n, samples[n], targets[n], self.bounds()) for n in samples)
        return beta, other

    def run(self) -> JointOutcome:
        outcome = JointOutcome()
        try:
            self._design(outcome)
            for _ in range(MAX_PROPOSALS):
                if self._propose_and_check(outcome):
                    return outcome
            outcome.message = (
                f"no pair within both tolerances after {MAX_PROPOSALS} proposals "
                f"({self.evaluator.executed} runs)"
            )
        except BudgetExhausted:
            outcome.message = f"the budget of {self.evaluator.max_runs} runs ran out"
            if outcome.verdict is None:
                self._verdict_so_far(outcome)
        return outcome

    def _verdict_so_far(self, outcome: JointOutcome) -> None:
        """Where the runs made so far put the targets, and whether the two pin a pair
        there: said even when the budget ran out before a proposal could be run."""
        own = self.evaluator.journal.runs()
        samples = material_samples(self.friction, own, self.cache, self.second.observable)
        if len(sample_points(samples)) < MIN_SAMPLES:
            return
        beta, other = outcome.models = self.models()
        outcome.point, _ = propose(beta, other)
        outcome.verdict = judge(beta, other, outcome.point, self.beta_target_se, self.precision)
        outcome.message += (
            f"; where the runs so far put both targets (μs {outcome.point.mu_s:g}, μr "
            f"{outcome.point.mu_r:g}) their iso-lines cross at {outcome.verdict.angle_deg:.1f}°"
            " (axes normalised by the bounds)"
        )

    def _design(self, outcome: JointOutcome) -> None:
        own = self.evaluator.journal.runs()
        known = material_samples(self.friction, own, self.cache, self.second.observable)
        if enough_samples(known, self.bounds()):
            self.say(f"the run cache knows this material at {len(known)} runs: no design runs")
            return
        points = design(self.friction)
        self.say(f"design: {len(points)} pairs at {DESIGN_SEEDS} seeds each")
        self.stage("design")
        for point in points:
            self.evaluator(point, DESIGN_SEEDS)
            outcome.pairs.append((point, "design"))
        self._bracket(outcome, points)

    def _bracket(self, outcome: JointOutcome, points: list[Point]) -> None:
        """A target outside the range the design measured is said, and the design is
        extended by the bound corner a plane through the design's means puts nearest
        each such target (once): a proposal then interpolates instead of guessing."""
        own = self.evaluator.journal.runs()
        targets = (
            ("beta", "β", self.target),
            (
                self.second.observable,
                SECOND_OBSERVABLES[self.second.observable][0],
                self.second.value,
            ),
        )
        corners = [Point.of(s, r) for s in self.bounds()[0] for r in self.bounds()[1]]
        for name, label, target in targets:
            means = [(p, observed([r for r in own if r.point == p.key()], name)) for p in points]
            known = [(p, sum(v) / len(v)) for p, v in means if v]
            if len(known) < 3:
                continue
            values = [m for _, m in known]
            if min(values) <= target <= max(values):
                continue
            self.say(
                f"target outside what the design reached: {label} {target:g} against "
                f"{min(values):.4g} to {max(values):.4g}; extending it to a corner of the bounds"
            )
            corner = nearest_corner(known, corners, target)
            if corner is not None and corner not in points:
                self.evaluator(corner, DESIGN_SEEDS)
                outcome.pairs.append((corner, "design"))
                points = [*points, corner]

    def _propose_and_check(self, outcome: JointOutcome) -> bool:
        """One proposal; True when the search has ended (an answer or a verdict)."""
        beta, other = outcome.models = self.models()
        point, misfit = propose(beta, other)
        outcome.point = point
        if misfit > UNREACHABLE_MISFIT:
            outcome.status = "unreachable"
            outcome.message = (
                f"within the bounds the surrogates reach the two targets no closer than "
                f"{math.sqrt(misfit / 2):.1f} seed sd each (best μs {point.mu_s:g}, "
                f"μr {point.mu_r:g})"
            )
            return True
        verdict = outcome.verdict = judge(beta, other, point, self.beta_target_se, self.precision)
        if not verdict.pinned:
            outcome.status = "not_identifiable"
            outcome.message = _not_identifiable(verdict)
            return True
        self.say(
            f"proposal μs {point.mu_s:g}, μr {point.mu_r:g}: iso-lines cross at "
            f"{verdict.angle_deg:.0f}°, scouted at {SCOUT_SEEDS} seeds"
        )
        outcome.pairs.append((point, "proposal"))
        self.stage("proposal")
        # a pair proposed again gets more seeds: the same seeds would only say the same
        known = len({r.seed for r in self.evaluator.journal.runs() if r.point == point.key()})
        first = SCOUT_SEEDS if known == 0 else min(known + TOP_UP_SEEDS, MAX_SEEDS)
        for seeds in sorted({first, max(first, ANSWER_SEEDS)}):
            within = self._within(outcome, point, seeds, beta, other)
            assert outcome.beta is not None and outcome.other is not None
            region = measured_region(beta, other, point, (outcome.beta, outcome.other))
            outcome.verdict = dataclasses.replace(verdict, region=region)
            if not within:
                return False
        return self._converged(outcome)

    def _within(
        self, outcome: JointOutcome, point: Point, seeds: int, beta: Model, other: Model
    ) -> bool:
        """Run ``point`` at ``seeds`` seeds; whether both observables are within."""
        self.evaluator(point, seeds)
        records = [r for r in self.evaluator.journal.runs() if r.point == point.key()]
        records = [r for r in records if r.seed < self.evaluator.first_seed + seeds]
        floor = self.friction.base.calibration.tolerance_deg
        outcome.beta = measured_at(records, "beta", beta, floor)
        outcome.other = measured_at(records, self.second.observable, other, 0.0)
        return outcome.beta.within(self.target) and outcome.other.within(self.second.value)

    def _converged(self, outcome: JointOutcome) -> bool:
        """The answer: both observables within their tolerances at ANSWER_SEEDS seeds."""
        b, o = outcome.beta, outcome.other
        assert b is not None and o is not None and outcome.models is not None
        # each stated as a 95 % interval from its pooled seed sd (demcal.calibrate.ladder.answer)
        e_b, e_o = (interval_half_width(m.seed_sd, b.n, m.dof) for m in outcome.models)
        outcome.status = "converged"
        outcome.message = (
            f"β = {b.mean:.2f} ± {e_b:.2f}° and {self.second.observable} = "
            f"{o.mean:.4g} ± {e_o:.2g} ({b.n} seeds, 95 %), each within its tolerance "
            f"({b.tolerance:.2f}°, {o.tolerance:.3g})"
        )
        return True


def _not_identifiable(verdict: Verdict) -> str:
    region = verdict.region
    width = (
        f"the region consistent with both spans ± {region.half_width_mu_s:.3g} in μs and "
        f"± {region.half_width_mu_r:.3g} in μr"
        if region is not None
        else "the iso-lines are parallel"
    )
    ends = (
        f"; the valley is consistent with both from μs {verdict.segment[0][0]:.3g}, μr "
        f"{verdict.segment[0][1]:.3g} to μs {verdict.segment[-1][0]:.3g}, μr "
        f"{verdict.segment[-1][1]:.3g}"
        if verdict.segment
        else ""
    )
    return (
        f"{verdict.failing} does not separate μs from μr here: its iso-lines cross β's at "
        f"{verdict.angle_deg:.1f}° (axes normalised by the bounds), and {width}{ends}"
    )


# the 95 % half-widths of μs_pp and μr_pp (None: not pinned)
HalfWidths = tuple[float | None, float | None]


def answer_records(
    search: JointSearch, outcome: JointOutcome
) -> tuple[
    list[TargetRecord], IdentifiabilityRecord | None, tuple[float | None, float | None] | None
]:
    """What only a joint search has for its summary: each target with what the answer
    measured, the verdict on identifiability, and (a converged, pinned answer) the 95 %
    half-widths of μs_pp and μr_pp from the region of pairs consistent with both."""
    label, unit, _, _ = SECOND_OBSERVABLES[search.second.observable]
    beta_model, other_model = outcome.models or (None, None)
    targets = [
        _target("beta", "β", "°", search.target, outcome.beta, beta_model),
        _target(
            search.second.observable, label, unit, search.second.value, outcome.other, other_model
        ),
    ]
    v = outcome.verdict
    if v is None:
        return targets, None, None
    r = v.region
    ident = IdentifiabilityRecord(
        crossing_angle_deg=finite_or_none(v.angle_deg),
        mu_s_pp=r.mu_s if r else v.point.mu_s,
        mu_r_pp=r.mu_r if r else v.point.mu_r,
        half_width_mu_s=r.half_width_mu_s if r else None,
        half_width_mu_r=r.half_width_mu_r if r else None,
        covariance=[x for row in r.covariance for x in row] if r else None,
        level=r.level if r else None,
        pinned=v.pinned,
        failing=v.failing,
        segment=[list(pair) for pair in v.segment],
    )
    pinned = outcome.status == "converged" and v.pinned
    intervals = (ident.half_width_mu_s, ident.half_width_mu_r) if pinned else None
    return targets, ident, intervals


def _target(
    observable: str, label: str, unit: str, target: float, m: Measured | None, model: Model | None
) -> TargetRecord:
    return TargetRecord(
        observable=observable,
        label=label,
        unit=unit,
        target=target,
        measured=finite_or_none(m.mean) if m else None,
        stderr=finite_or_none(m.stderr) if m else None,
        tolerance=finite_or_none(m.tolerance) if m else None,
        seed_sd=finite_or_none(model.seed_sd) if model else None,
    )


def nearest_corner(
    known: list[tuple[Point, float]], corners: list[Point], target: float
) -> Point | None:
    """The corner where a least-squares plane through ``known`` (pair, mean) comes
    nearest ``target`` (None if the plane cannot be fitted)."""
    a = np.array([[1.0, p.mu_s, p.mu_r] for p, _ in known])
    y = np.array([m for _, m in known])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    if not np.all(np.isfinite(coef)):
        return None
    return min(corners, key=lambda c: abs(coef[0] + coef[1] * c.mu_s + coef[2] * c.mu_r - target))
