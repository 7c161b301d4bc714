"""How a friction ladder ends when no rung is an answer: the target beyond the bounds,
the closest rung, and a pair where the bed jams.

A pair is no answer when some of its packings do not flow off the plate (the run says
"no heap … did not flow off"): β there speaks only for the packings that flowed, and a
material that jams a third of the time is no material to carry into a hopper. Where a
rung on the other side of the target flowed in every run, the ladder bisects between
the two; with none, it ends ``jammed`` and says what the target needs.
"""

from __future__ import annotations

from typing import Any

from demcal.calibrate.ladder.answer import stated_by_seeds, unreachable_message
from demcal.calibrate.ladder.rungs import Outcome, Point, Rung, largest_by_point
from demcal.measure.uncertainty import scatter_dof


class LadderEnds:
    """The endings of `demcal.calibrate.ladder.climb.Ladder` (a mixin: its state is the ladder's,
    declared here for the reader; the ladder imports this module, not the reverse)."""

    target: float
    settings: Any
    mu_r_bounds: tuple[float, float]
    rungs: list[Rung]
    jammed: set[Any]

    @property
    def seed_sd(self) -> float:
        raise NotImplementedError  # the ladder's own

    def _refine(self, low: Rung, high: Rung, direction: int) -> Outcome:
        raise NotImplementedError  # the ladder's own (regula falsi between two rungs)

    def _measure(self, point: Point, role: str, seeds: int | None = None) -> Rung:
        raise NotImplementedError  # the ladder's own

    def _within(self, stats: Any) -> bool:
        raise NotImplementedError  # the ladder's own

    def _seed_groups(self) -> list[Any]:
        raise NotImplementedError  # the ladder's own

    def tolerance(self, stats: Any, n: int | None = None) -> float:
        raise NotImplementedError  # the ladder's own

    def _converged(self, rung: Rung, stated: Any, tolerance: float) -> Outcome:
        raise NotImplementedError  # the ladder's own

    def _jammed(self, rung: Rung) -> Outcome:
        """``rung`` is within the tolerance but some of its runs jammed: refine towards
        the nearest rung across the target that flowed in every run, or end jammed."""
        point = rung.stats.point
        self.jammed.add(point)
        above = rung.stats.beta >= self.target
        flowing = [
            r
            for r in largest_by_point(self.rungs).values()
            if r.stats.n
            and not r.stats.failed
            and r.stats.point not in self.jammed
            and (r.stats.beta < self.target) == above
        ]
        if flowing:
            partner = min(flowing, key=lambda r: abs(r.stats.beta - self.target))
            low, high = (partner, rung) if above else (rung, partner)
            return self._refine(low, high, 1 if above else -1)
        runs = rung.stats.n + rung.stats.failed
        return Outcome(
            "jammed",
            rung,
            self.rungs,
            f"β = {rung.stats.beta:.1f}° within the tolerance of {self.target:g}° at μs "
            f"{point.mu_s:g}, μr {point.mu_r:g}, but {rung.stats.failed} of {runs} runs there "
            "did not flow off the plate (the bed jams): no pair that flows in every run was "
            "found on the ladder; the target needs frictions where the bed jams, or one of "
            "the valley's pairs that flowed (its checks below)",
        )

    def adopt(self, point: Point, jammed: Outcome) -> tuple[Outcome | None, Rung]:
        """A valley pair that a check found on target, in place of a ``jammed`` answer:
        measured at the confirmation's seeds, taken only if every run there flowed and
        β is within the tolerance, stated like any confirmed answer (None otherwise);
        and the rung that measured it."""
        seeds = self.settings.confirm_seeds
        rung = self._measure(point, "confirm", seeds)
        if rung.stats.failed or not self._within(rung.stats):
            return None, rung
        rung.accepted = True
        dof = scatter_dof(self._seed_groups())
        stated = stated_by_seeds(rung.stats, self.seed_sd, dof, self.settings.tolerance_deg)
        outcome = self._converged(rung, stated, self.tolerance(rung.stats))
        p = jammed.best.stats.point if jammed.best is not None else None
        where = f" (the ladder's μs {p.mu_s:g}, μr {p.mu_r:g} jammed)" if p else ""
        outcome.message += f"; a valley pair where every run flowed{where}"
        return outcome, rung

    def _unreachable(self, direction: int) -> Outcome:
        best = self.closest()
        s, (r0, r1) = self.settings, self.mu_r_bounds
        bounds = (
            f"μs_max {s.mu_s_max:g}, μr_max {r1:g}"
            if direction > 0
            else f"μs_min {s.mu_s_min:g}, μr_min {r0:g}"
        )
        reached = self._describe(best) if best else "none"
        message = unreachable_message(direction, bounds, self.target, reached)
        return Outcome("unreachable", best, self.rungs, message, bound=bounds)

    def closest(self) -> Rung | None:
        """The measured rung nearest the target."""
        measured = [r for r in self.rungs if r.stats.n]
        return min(measured, key=lambda r: abs(r.stats.beta - self.target), default=None)

    @staticmethod
    def _describe(rung: Rung) -> str:
        p = rung.stats.point
        return f"rung {rung.index} (μs {p.mu_s:g}, μr {p.mu_r:g}) β = {rung.stats.beta:.2f}°"
