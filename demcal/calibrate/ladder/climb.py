"""The friction ladder: find μs and μr whose measured β matches a target angle.

The method of the reference thesis (Santos 2013, ch. 4), made noise-aware. Rungs of
rising static friction μs at the current rolling friction; a μs rung that raises β by
no more than the noise tells that μs has saturated (the thesis raised μs until the
angle stopped growing), and μr leads the ladder from there; where β even fell, μr is
first raised at that rung (×2, as the thesis did) until the ladder climbs again. When
μs reaches its bound, μr carries the ladder on. Once the target lies between two rungs,
the pair is interpolated between them (regula falsi, Illinois variant) until a
measurement lies within the tolerance, which is then confirmed with more seeds.
``first: rolling`` swaps the roles; a target below the start descends the same way.

Each rung's β is a mean over R seeds. The seed scatter σ (the sd of one seed's β) is
pooled over the pairs measured with two seeds or more — the ladder's own and the other
targets' of the same calibration folder — since a pair's own few seeds tell it poorly
(the sd of 5 seeds is uncertain by about a third); over those within 5° of the target
when they hold 4 degrees of freedom, as steeper heaps scatter more
(`demcal.measure.uncertainty.near_target`). The tolerance is max(tolerance_deg, 2σ/√n); a
rung within it is confirmed with confirm_seeds seeds, and the answer states β with its
95 % interval (`demcal.calibrate.ladder.answer`). A rung whose predecessor lies further than
the scout margin (3σ, at least 2°) from the target is first scouted with fewer seeds
(one by default), and topped up to R seeds once it lands within the margin.

With a ``propose`` function (a surrogate of every run so far, `demcal.calibrate.surrogate.valley`),
a rung whose step would pass the predicted target is placed where the surrogate
predicts it, and a refinement goes where it predicts the target between the bracketing
rungs; where it cannot say, the blind moves stay. With a ``local_model`` (the same
surrogate's posterior), an answer it is as sure of as a confirmation needs no more seeds.

The logic is pure: it calls ``evaluate(point, n_seeds)`` and knows nothing of how runs go.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from demcal.calibrate.ladder.answer import (
    accept_local,
    converged_message,
    stated_by_seeds,
    wide_tolerance,
)
from demcal.calibrate.ladder.ends import LadderEnds
from demcal.calibrate.ladder.rungs import (
    BudgetExhausted,
    Evaluate,
    LocalModel,
    Outcome,
    Point,
    Proposer,
    Rung,
    StatedBeta,
    Stats,
    betas_by_point,
    largest_by_point,
)
from demcal.case import Calibration
from demcal.measure.uncertainty import near_target, scatter_dof, seed_scatter

Variable = Literal["static", "rolling"]

# The least distance from the target at which ladder rungs are scouted (degrees).
MIN_SCOUT_MARGIN_DEG = 2.0
# An aimed rung lies between these fractions of the way to the ladder's own step.
AIM_MIN, AIM_MAX = 0.35, 0.95


@dataclass
class Ladder(LadderEnds):
    """The friction ladder towards ``target`` from ``start``."""

    target: float
    start: Point
    settings: Calibration
    mu_r_bounds: tuple[float, float]
    mu_r_first_step: float
    evaluate: Evaluate
    noise_z: float = 1.0
    propose: Proposer | None = None
    # β over the seeds of each pair measured before this ladder (the other targets of
    # the folder), pooled into the seed scatter
    scatter_prior: dict[Point, tuple[float, ...]] = field(default_factory=dict)
    # β at a pair from every run so far; an answer it is as sure of as a confirmation's
    # seeds would be needs no confirmation (`demcal.calibrate.ladder.answer`)
    local_model: LocalModel | None = None
    rungs: list[Rung] = field(default_factory=list)
    jammed: set[Point] = field(default_factory=set)  # pairs where some packings jam

    # --- measuring -----------------------------------------------------------------

    def _measure(
        self, point: Point, role: str, seeds: int | None = None, surrogate: bool = False
    ) -> Rung:
        # Points already measured cost no run, so the budget alone cannot end a loop
        # over them: cap the number of rungs too.
        if len(self.rungs) >= 3 * self.settings.max_runs + 10:
            raise BudgetExhausted
        stats = self.evaluate(point, seeds or self.settings.replicates)
        rung = Rung(len(self.rungs) + 1, stats, role, surrogate=surrogate)  # type: ignore[arg-type]
        self.rungs.append(rung)
        return rung

    def _seed_groups(self) -> list[Sequence[float]]:
        """β over the seeds of each pair near the target (`near_target`), this ladder's
        and ``scatter_prior``'s, each pair once at its largest measurement."""
        groups = {**self.scatter_prior}
        for point, betas in betas_by_point(self.rungs).items():
            if len(betas) >= len(groups.get(point, ())):
                groups[point] = betas
        return near_target(list(groups.values()), self.target)

    @property
    def seed_sd(self) -> float:
        """σ, the scatter of one seed's β pooled over those pairs with two seeds or more
        (`demcal.measure.uncertainty.seed_scatter`; 1° until one is known)."""
        return seed_scatter(self._seed_groups())

    def scout_margin(self) -> float:
        margin = self.settings.scout_margin_deg
        return margin if margin is not None else max(MIN_SCOUT_MARGIN_DEG, 3.0 * self.seed_sd)

    def _stderr(self, stats: Stats) -> float:
        """A rung's standard error; with one seed, the start's scatter σ/√n."""
        if math.isfinite(stats.stderr):
            return stats.stderr
        return self.seed_sd / math.sqrt(stats.n) if stats.n else 0.0

    def _ladder_rung(self, point: Point, role: str, good: Rung, aimed: bool = False) -> Rung:
        """A ladder rung: scouted with few seeds while the last accepted rung is far
        from the target, topped up to the full replicates when it lands near it."""
        scout = abs(good.stats.beta - self.target) > self.scout_margin()
        if not scout or self.settings.scout_seeds >= self.settings.replicates:
            return self._measure(point, role, surrogate=aimed)
        rung = self._measure(point, role, self.settings.scout_seeds, aimed)
        if abs(rung.stats.beta - self.target) <= self.scout_margin() or rung.stats.n == 0:
            self.rungs.pop()  # measured again with every seed (the scout seed reused)
            rung = self._measure(point, role, surrogate=aimed)
        return rung

    def _proposed(self, a: Point, b: Point) -> float | None:
        return self.propose(a, b) if self.propose is not None else None

    def _aimed(self, here: Point, step: Point) -> tuple[Point, bool]:
        """The next rung on the way from ``here`` to the ladder's ``step``: where the
        surrogate predicts the target when that lies on the way (a rung that lands on
        the target instead of overshooting it), else the step itself. Never less than
        AIM_MIN of the way, so that the ladder still climbs geometrically."""
        t = self._proposed(here, step)
        if t is None or t >= AIM_MAX:
            return step, False
        t = max(t, AIM_MIN)
        return Point.of(
            here.mu_s + t * (step.mu_s - here.mu_s), here.mu_r + t * (step.mu_r - here.mu_r)
        ), True

    def tolerance(self, stats: Stats, n: int | None = None) -> float:
        """max(tolerance_deg, 2σ/√n) over the rung's n seeds (or ``n``), σ pooled."""
        n = stats.n if n is None else n
        return max(self.settings.tolerance_deg, 2.0 * self.seed_sd / math.sqrt(n) if n else 0.0)

    def _noise(self, a: Stats, b: Stats) -> float:
        return self.noise_z * math.hypot(self._stderr(a), self._stderr(b))

    def _within(self, stats: Stats) -> bool:
        """Within the tolerance, at a pair not known to jam (`LadderEnds._jammed`)."""
        near = stats.n > 0 and abs(stats.beta - self.target) <= self.tolerance(stats)
        return near and stats.point not in self.jammed

    # --- moves ---------------------------------------------------------------------

    def step(self, point: Point, variable: Variable, direction: int) -> Point | None:
        """The next value of one variable up (direction +1) or down (−1); None past a bound."""
        s = self.settings
        if variable == "static":
            lo, hi, factor, value = s.mu_s_min, s.mu_s_max, s.mu_s_factor, point.mu_s
            first_step = lo
        else:
            (lo, hi), factor, value = self.mu_r_bounds, s.mu_r_factor, point.mu_r
            first_step = self.mu_r_first_step
        if direction > 0:
            new = value * factor if value > 0 else first_step
            if value >= hi * (1 - 1e-9):
                return None
            new = min(new, hi)
        else:
            if value <= lo * (1 + 1e-9) or value == 0.0:
                return None
            new = value / factor
            new = 0.0 if variable == "rolling" and new < self.mu_r_first_step / 2 else new
            new = max(new, lo)
        if variable == "static":
            return Point.of(new, point.mu_r)
        return Point.of(point.mu_s, new)

    # --- the calibration -------------------------------------------------------------

    def run(self) -> Outcome:
        """Climb, bracket, refine, confirm; never more than the evaluator's budget."""
        try:
            return self._run()
        except BudgetExhausted:
            best = self.closest()
            return Outcome(
                "budget_exhausted",
                best,
                self.rungs,
                f"run budget of {self.settings.max_runs} LIGGGHTS runs spent; closest: "
                + (self._describe(best) if best else "nothing measured"),
            )

    def _run(self) -> Outcome:
        good = self._measure(self.start, "start")
        good.accepted = True
        if good.stats.n == 0:
            return Outcome("failed", None, self.rungs, "the start case gave no successful run")
        return self._climb(good)

    def _climb(self, good: Rung) -> Outcome:
        """Rungs from an accepted one until two of them bracket the target."""
        if self._within(good.stats):
            return self._confirm(good)
        direction = 1 if good.stats.beta < self.target else -1
        primary: Variable = self.settings.first
        secondary: Variable = "rolling" if primary == "static" else "static"
        while True:
            if direction * (good.stats.beta - self.target) >= 0:
                break  # bracketed between the previous accepted rung and this one
            candidate = self.step(good.stats.point, primary, direction)
            if candidate is None:
                # the primary variable is at its bound: the other one carries the ladder
                primary, secondary = secondary, primary
                candidate = self.step(good.stats.point, primary, direction)
                if candidate is None:
                    return self._unreachable(direction)
            point, aimed = self._aimed(good.stats.point, candidate)
            rung = stepped = self._ladder_rung(point, "ladder", good, aimed)
            while not self._climbs(good, rung, direction):
                # a fall larger than the noise: the primary has saturated here, so move
                # the secondary at this rung (the thesis doubled μr) and measure again
                raised = self.step(rung.stats.point, secondary, direction)
                if raised is None:
                    break
                rung = self._ladder_rung(raised, "raise", good)
            if not self._climbs(good, rung, direction):
                # the secondary is at its bound too, here: carry on with it as the primary
                primary, secondary = secondary, primary
                candidate = self.step(good.stats.point, primary, direction)
                if candidate is None:
                    return self._unreachable(direction)
                continue
            if not self._rises(good, stepped, direction):
                # β no longer grows with the primary (flat, or fell and the secondary
                # was raised): it has saturated, and the other leads from here
                primary, secondary = secondary, primary
            rung.accepted = True
            if self._within(rung.stats):
                return self._confirm(rung)
            previous, good = good, rung
        return self._refine(previous, good, direction)

    def _climb_on(self, confirmed: Rung) -> Outcome:
        """Carry the ladder on from a rung whose confirmation fell short of the target."""
        direction = 1 if confirmed.stats.beta < self.target else -1
        primary: Variable = self.settings.first
        for variable in (primary, "rolling" if primary == "static" else "static"):
            candidate = self.step(confirmed.stats.point, variable, direction)
            if candidate is not None:
                rung = self._measure(candidate, "ladder")
                rung.accepted = True
                low, high = (confirmed, rung) if direction > 0 else (rung, confirmed)
                if direction * (rung.stats.beta - self.target) >= 0:
                    return self._refine(low, high, direction)
                return self._climb(rung)
        return self._unreachable(direction)

    def _climbs(self, good: Rung, rung: Rung, direction: int) -> bool:
        """β did not fall (towards the target's far side) by more than the noise."""
        if rung.stats.n == 0:
            return False
        fall = direction * (good.stats.beta - rung.stats.beta)
        return fall <= self._noise(good.stats, rung.stats)

    def _rises(self, good: Rung, rung: Rung, direction: int) -> bool:
        """β moved towards the target by more than the noise."""
        rise = direction * (rung.stats.beta - good.stats.beta)
        return rise > self._noise(good.stats, rung.stats)

    def _refine(self, low: Rung, high: Rung, direction: int) -> Outcome:
        """Regula falsi between two rungs that bracket the target (Illinois variant)."""
        a, b = low, high
        fa = a.stats.beta - self.target
        fb = b.stats.beta - self.target
        side = 0
        for _ in range(self.settings.max_refinements):
            if self._within(b.stats):
                return self._confirm(b)
            if self._within(a.stats):
                return self._confirm(a)
            pa, pb = a.stats.point, b.stats.point
            proposed = self._proposed(pa, pb)
            t = proposed if proposed is not None else fa / (fa - fb) if fa != fb else 0.5
            t = min(max(t, 0.1), 0.9)
            point = Point.of(pa.mu_s + t * (pb.mu_s - pa.mu_s), pa.mu_r + t * (pb.mu_r - pa.mu_r))
            if point in (pa, pb):
                break
            rung = self._measure(point, "refine", surrogate=proposed is not None)
            if rung.stats.n == 0:
                break
            f = rung.stats.beta - self.target
            if self._within(rung.stats):
                return self._confirm(rung)
            if (f < 0) == (fa < 0):
                a, fa = rung, f
                if side == -1:
                    fb /= 2.0
                side = -1
            else:
                b, fb = rung, f
                if side == 1:
                    fa /= 2.0
                side = 1
        best = self.closest()
        return Outcome(
            "budget_exhausted",
            best,
            self.rungs,
            f"no point within tolerance after {self.settings.max_refinements} refinements; "
            f"closest: {self._describe(best) if best else 'none'}",
        )

    def _confirm(self, rung: Rung) -> Outcome:
        seeds = max(self.settings.confirm_seeds, rung.stats.n)
        local = self._by_local_model(rung, seeds)
        if local is not None:
            return local
        confirmed = self._measure(rung.stats.point, "confirm", seeds)
        confirmed.accepted = True
        if self._within(confirmed.stats) and confirmed.stats.failed:
            return self._jammed(confirmed)  # some packings do not flow here: no answer
        if self._within(confirmed.stats):
            dof = scatter_dof(self._seed_groups())
            floor = self.settings.tolerance_deg
            stated = stated_by_seeds(confirmed.stats, self.seed_sd, dof, floor)
            return self._converged(confirmed, stated, self.tolerance(confirmed.stats))
        # The extra seeds moved the mean out: go on refining around this point.
        direction = 1 if confirmed.stats.beta < self.target else -1
        # each other pair at its largest measurement, on the far side of the target
        others = [
            r
            for r in largest_by_point(self.rungs).values()
            if r.stats.n
            and r.stats.point != confirmed.stats.point
            and direction * (r.stats.beta - self.target) > 0
        ]
        if not others:
            return self._climb_on(confirmed)
        partner = min(others, key=lambda r: abs(r.stats.beta - self.target))
        low, high = (confirmed, partner) if direction > 0 else (partner, confirmed)
        return self._refine(low, high, direction)

    def _converged(self, rung: Rung, stated: StatedBeta, tolerance: float) -> Outcome:
        message = converged_message(stated, self.target, tolerance)
        warnings = wide_tolerance(stated, tolerance, self.settings.tolerance_deg)
        outcome = Outcome("converged", rung, self.rungs, message, tolerance, stated=stated)
        outcome.warnings = warnings
        return outcome

    def _by_local_model(self, rung: Rung, seeds: int) -> Outcome | None:
        """The answer at ``rung`` from the local model, without the ``seeds`` of a
        confirmation and held to its tolerance, where `accept_local` takes it."""
        found = self.local_model(rung.stats.point) if self.local_model is not None else None
        if found is None:
            return None
        tolerance, dof = self.tolerance(rung.stats, seeds), scatter_dof(self._seed_groups())
        floor = self.settings.tolerance_deg
        stated = accept_local(found, seeds, self.seed_sd, dof, floor, self.target, tolerance)
        if stated is None:
            return None
        rung.accepted = True
        return self._converged(rung, stated, tolerance)
