"""The rolling-friction section of a case: the value's convention, the LIGGGHTS rolling
model, and the extra coefficients only some models take."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from demcal.physics.contact_mechanics import ROLLING_FRICTION_CONVENTIONS

RollingModel = Literal["epsd2", "cdt", "epsd", "epsd3"]
# The models that add a viscous rolling dashpot (coefficientRollingViscousDamping).
DAMPED_MODELS = ("epsd", "epsd3")
# epsd's fixed rolling-stiffness prefactor (Ai et al. 2011, src/rolling_model_epsd.h);
# epsd3 takes it from the case.
EPSD_ROLLING_STIFFNESS = 2.25

Coefficient = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]

_AMBIGUOUS_EDEM = (
    "'edem' is ambiguous: use 'edem_rvd' (EDEM's Hertz-Mindlin with RVD rolling "
    "friction, torque μ R* F_n, the model the thesis ran; passes to LIGGGHTS unchanged) "
    "or 'edem_standard' (EDEM's standard rolling friction, torque μ R_i F_n)"
)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class ViscousDamping(_Strict):
    """LIGGGHTS' ``coefficientRollingViscousDamping`` η_r (dimensionless), the rolling
    dashpot of epsd and epsd3: C_r = η_r · 2 √(I_r k_r) (Ai et al. 2011, eq. 13)."""

    pp: Coefficient
    pw: Coefficient


class RollingFriction(_Strict):
    """Rolling friction μr in the stated convention, and the LIGGGHTS model that applies it.

    ``convention`` (see `demcal.physics.contact_mechanics.rolling_friction_factor`):
    ``length_m``, a length in metres (Zhou 2002); ``liggghts``, LIGGGHTS' own coefficient;
    ``edem_rvd``, EDEM's RVD coefficient (the thesis: unchanged); ``edem_standard``, EDEM's standard
    coefficient (× R_i / R*).

    ``model``: ``epsd2`` (elastic-plastic spring, torque capped at μr R* F_n, no
    dashpot), ``cdt`` (a constant torque μr R* F_n against the relative rotation),
    ``epsd`` (epsd2's spring with k_r = 2.25 k_n μr² R*² and a viscous dashpot), or
    ``epsd3`` (epsd with k_r = ``stiffness`` · k_n μr² R*²). ``viscous_damping`` is
    required for epsd and epsd3 and refused for the others; ``stiffness`` is epsd3's
    only (default 2.25, epsd's value; LIGGGHTS needs ≥ 1 in SI units).

    ``torsion_torque``: LIGGGHTS' rolling models subtract the relative spin about the
    contact normal (torsion) before applying the torque, unless ``torsionTorque on``
    (src/rolling_model_epsd2.h); with ``true`` the whole relative rotation is resisted.
    At the front and back walls the normal is the axis grains roll about going down a
    flank (docs/flowbox.md, 'Procedure').
    """

    convention: Literal["length_m", "liggghts", "edem_rvd", "edem_standard"]
    model: RollingModel = "epsd2"
    pp: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
    pw: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
    viscous_damping: ViscousDamping | None = None
    stiffness: Annotated[float, Field(ge=1, le=1000, allow_inf_nan=False)] | None = None
    torsion_torque: bool = False

    @field_validator("convention", mode="before")
    @classmethod
    def _not_bare_edem(cls, value: Any) -> Any:
        if value == "edem":
            raise ValueError(_AMBIGUOUS_EDEM)
        return value

    @model_validator(mode="after")
    def _model_coefficients(self) -> RollingFriction:
        damped = self.model in DAMPED_MODELS
        if damped and self.viscous_damping is None:
            raise ValueError(
                f"model {self.model} needs viscous_damping: {{pp: η, pw: η}} "
                "(LIGGGHTS' coefficientRollingViscousDamping, 0 to 1)"
            )
        if not damped and self.viscous_damping is not None:
            raise ValueError(
                f"viscous_damping is only for the epsd and epsd3 models, not {self.model}"
            )
        if self.stiffness is not None and self.model != "epsd3":
            raise ValueError(f"stiffness is only for the epsd3 model, not {self.model}")
        return self

    @property
    def rolling_stiffness(self) -> float | None:
        """epsd3's prefactor as the deck needs it (None for the other models)."""
        if self.model != "epsd3":
            return None
        return EPSD_ROLLING_STIFFNESS if self.stiffness is None else self.stiffness


assert set(ROLLING_FRICTION_CONVENTIONS) == {"length_m", "liggghts", "edem_rvd", "edem_standard"}
