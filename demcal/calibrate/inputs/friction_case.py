"""The friction space a calibration searches: `FrictionCase` turns a `Point` (μs_pp,
μr_pp) into a case, the particle–wall values following the case's wall rule
(docs/calibration.md), and `Bounds` is the box of pairs it may propose."""

from __future__ import annotations

from dataclasses import dataclass

from demcal.calibrate.inputs.point import Point, quantised
from demcal.case import Case
from demcal.scene.grain import (
    liggghts_pp_rolling,
    pp_rolling_in_convention,
    wall_rolling_in_convention,
)

# Zhou et al. (2002): μr_pw = 2 μr_pp, used when the start case has no μr_pp to take
# the ratio from.
ZHOU_ROLLING_WALL_RATIO = 2.0


@dataclass(frozen=True)
class Bounds:
    """The (min, max) of μs_pp and of μr_pp (μr in the case's convention) a calibration
    may propose."""

    mu_s: tuple[float, float]
    mu_r: tuple[float, float]


@dataclass(frozen=True)
class FrictionCase:
    """A case whose friction pair the ladder varies."""

    base: Case

    @property
    def bounds(self) -> Bounds:
        """The box the calibration searches (`calibration.mu_s_min` … `mu_r_max`)."""
        c = self.base.calibration
        return Bounds(mu_s=(c.mu_s_min, c.mu_s_max), mu_r=self.mu_r_bounds())

    @property
    def start(self) -> Point:
        m = self.base.material
        return Point.of(m.static_friction.pp, m.rolling_friction.pp)

    def wall_values(self, point: Point) -> tuple[float, float]:
        """(μs_pw, μr_pw) at a point, by the calibration's wall rule; a value the rule
        moves stays within the particle–particle bounds (μs_max, and μr_max as the same
        LIGGGHTS coefficient on a wall)."""
        m, rule = self.base.material, self.base.calibration.wall_rule
        if rule == "fixed":
            return m.static_friction.pw, m.rolling_friction.pw
        r_ratio = (
            m.rolling_friction.pw / m.rolling_friction.pp
            if m.rolling_friction.pp
            else ZHOU_ROLLING_WALL_RATIO
        )
        mu_r_pw = quantised(min(point.mu_r * r_ratio, self.mu_r_pw_max()))
        if rule == "thesis":
            return m.static_friction.pw, mu_r_pw
        s_ratio = m.static_friction.pw / m.static_friction.pp if m.static_friction.pp else 1.5
        mu_s_pw = min(point.mu_s * s_ratio, self.base.calibration.mu_s_max)
        return quantised(mu_s_pw), mu_r_pw

    def can_spread(self) -> bool:
        """Whether a lone run may take more MPI ranks (`calibration.spread_lone_runs`)."""
        return self.base.calibration.spread_lone_runs

    def case_at(self, point: Point, seed: int | None = None, mpi_ranks: int | None = None) -> Case:
        """The case at a friction point (wall values by the wall rule), seed and ranks."""
        mu_s_pw, mu_r_pw = self.wall_values(point)
        values: dict[str, object] = {
            "material.static_friction.pp": point.mu_s,
            "material.static_friction.pw": mu_s_pw,
            "material.rolling_friction.pp": point.mu_r,
            "material.rolling_friction.pw": mu_r_pw,
            "run.seed": seed if seed is not None else self.base.run.seed,
        }
        if mpi_ranks is not None:
            values["mpi_ranks"] = mpi_ranks
        return self.base.with_values(values)

    def mu_r_bounds(self) -> tuple[float, float]:
        """(min, max) of μr_pp in the case's convention (max default: LIGGGHTS 0.4)."""
        c = self.base.calibration
        if c.mu_r_max is not None:
            return c.mu_r_min, c.mu_r_max
        return c.mu_r_min, self._from_liggghts(0.4)

    def mu_r_first_step(self) -> float:
        """The first μr_pp when the ladder raises it from zero (default: LIGGGHTS 0.01)."""
        c = self.base.calibration
        return c.mu_r_first_step if c.mu_r_first_step is not None else self._from_liggghts(0.01)

    def mu_r_pw_max(self) -> float:
        """The wall's μr bound in the case's convention: the LIGGGHTS coefficient of the
        particle–particle bound, converted for a wall contact."""
        top = self.mu_r_bounds()[1]
        return wall_rolling_in_convention(self.base, liggghts_pp_rolling(self.base, top))

    def _from_liggghts(self, value: float) -> float:
        return quantised(pp_rolling_in_convention(self.base, value))
