"""The contact coefficients of a run as LIGGGHTS takes them: Hertz–Mindlin with
Coulomb friction, and the rolling-friction model with its coefficients converted from
the case's convention (`demcal.physics.contact_mechanics.rolling_friction_factor`)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from demcal.case import Case
from demcal.scene.grain import Grain, liggghts_rolling_coefficients

# Above this (SI units) LIGGGHTS needs `hard_particles yes`, below the other
# `soft_particles yes` (src/global_properties.cpp).
LIGGGHTS_MAX_YOUNGS_MODULUS_PA = 1.0e9
LIGGGHTS_MIN_YOUNGS_MODULUS_PA = 5.0e6


class RollingModelName(enum.Enum):
    """LIGGGHTS' rolling-friction models (``rolling_friction NAME``, src/rolling_model_*.h):
    fixed names, so the scene carries no text from a case."""

    EPSD2 = "epsd2"
    CDT = "cdt"
    EPSD = "epsd"
    EPSD3 = "epsd3"


@dataclass(frozen=True)
class Contact:
    """Contact coefficients as LIGGGHTS takes them (atom type 1 grains, type 2 walls)."""

    youngs_particle_pa: float
    poisson_particle: float
    youngs_wall_pa: float
    poisson_wall: float
    restitution_pp: float
    restitution_pw: float
    friction_pp: float
    friction_pw: float
    rolling_pp: float
    rolling_pw: float
    rolling_model: RollingModelName
    # coefficientRollingViscousDamping (pp, pw) of epsd and epsd3
    rolling_damping: tuple[float, float] | None = None
    # rollingStiffness, epsd3's k_r prefactor
    rolling_stiffness: float | None = None
    # torsionTorque on: the rolling torque also resists the spin about the normal
    torsion_torque: bool = False

    @property
    def rolling_friction(self) -> bool:
        """Whether the deck needs a rolling-friction model at all."""
        return self.rolling_pp > 0.0 or self.rolling_pw > 0.0

    @property
    def hard(self) -> bool:
        """Whether the deck needs ``hard_particles yes``: LIGGGHTS 3.8 refuses a Young's
        modulus above 1e9 Pa in SI units without it (src/global_properties.cpp), and
        real glass (63 GPa) is above."""
        return max(self.youngs_particle_pa, self.youngs_wall_pa) > LIGGGHTS_MAX_YOUNGS_MODULUS_PA

    @property
    def soft(self) -> bool:
        """Whether the deck needs ``soft_particles yes``: LIGGGHTS 3.8 refuses a Young's
        modulus below 5e6 Pa in SI units without it (Zhou 2002's is 2.16e6 Pa)."""
        return min(self.youngs_particle_pa, self.youngs_wall_pa) < LIGGGHTS_MIN_YOUNGS_MODULUS_PA


def plan_contact(case: Case, grain: Grain) -> Contact:
    """The contact coefficients of a case, its rolling friction in LIGGGHTS' terms."""
    m, e = case.material, case.material.elastic
    rf = m.rolling_friction
    rolling_pp, rolling_pw = liggghts_rolling_coefficients(case, grain)
    damping = rf.viscous_damping
    return Contact(
        youngs_particle_pa=e.youngs_pa,
        poisson_particle=e.poisson_ratio,
        youngs_wall_pa=case.wall.youngs_pa,
        poisson_wall=case.wall.poisson_ratio,
        restitution_pp=m.restitution.pp,
        restitution_pw=m.restitution.pw,
        friction_pp=m.static_friction.pp,
        friction_pw=m.static_friction.pw,
        rolling_pp=rolling_pp,
        rolling_pw=rolling_pw,
        rolling_model=RollingModelName(rf.model),
        rolling_damping=None if damping is None else (damping.pp, damping.pw),
        rolling_stiffness=rf.rolling_stiffness,
        torsion_torque=rf.torsion_torque,
    )
