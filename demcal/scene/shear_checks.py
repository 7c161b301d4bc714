"""Numerical soundness checks of a shear cell before it runs and after it ended
(docs/shear_cell.md, 'Quasi-static'): the flow box's time-step rules, the lid's speed
against the neighbour skin, and the inertial number of the shear, which must stay in
the quasi-static regime (I < 1e-3; GDR MiDi 2004) for μ_eff to be a material number
rather than a rate effect."""

from __future__ import annotations

from demcal.scene.checks import Check, check, rayleigh_warn, time_step_checks
from demcal.scene.shear_plan import ShearScene

# Quasi-static below this inertial number; a dense inertial flow above QUASI_STATIC_I
# and up to INERTIAL_I (GDR MiDi 2004, Eur. Phys. J. E 14, 341).
QUASI_STATIC_I = 1e-3
INERTIAL_I = 1e-2


def inertial_check(value: float, stress_pa: float, what: str) -> Check:
    """The inertial number graded: warn above quasi-static, fail in the inertial regime."""
    return check(
        "inertial number of the shear",
        value,
        QUASI_STATIC_I,
        INERTIAL_I,
        f"I = γ̇ d / √(σn/ρs) at {what} σn {stress_pa:.4g} Pa: quasi-static below "
        f"{QUASI_STATIC_I:g} (lower shear.shear_speed_m_s)",
    )


def shear_pre_run_checks(scene: ShearScene) -> list[Check]:
    """Checks of a planned shear cell: time step, the lid's speed, the inertial number."""
    return [
        *time_step_checks(
            scene.time_step_s,
            scene.rayleigh_time_s,
            scene.hertz_time_s,
            rayleigh_warn(scene.contact),
            "at the rain's impact speed",
        ),
        check(
            "shear travel per step / half skin",
            scene.stages.shear_speed_m_s * scene.time_step_s / (scene.skin_m / 2.0),
            0.5,
            1.0,
            f"{scene.stages.shear_speed_m_s:.3g} m/s × Δt against a skin of "
            f"{scene.skin_m * 1e3:.2g} mm",
        ),
        inertial_check(scene.planned_inertial_number, scene.normal_stress_pa, "the target"),
    ]
