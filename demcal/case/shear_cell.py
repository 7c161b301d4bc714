"""The shear cell of a case: a ring shear cell unrolled (docs/shear_cell.md).

A case describes its material once; ``scene: shear_cell`` runs it in this cell instead
of the flow box. The cell is periodic along the shear (x) and across it (y), as the
annulus of a ring shear tester is along its circumference, without its inner and outer
walls: a rough base of the case's grains moves along x at ``shear_speed_m_s`` under a
vaned lid that a servo holds at ``normal_stress_pa``; the lid's shear force over its
normal force is the effective friction μ_eff = τ/σn. Lengths are in particle
diameters d, as the flow box's.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import Field, model_validator

from demcal.case.sections import _Strict
from demcal.physics.contact_mechanics import inertial_number

# The consolidated bed's solid fraction the grain count is planned for, of the grains'
# own volume (random close packing under load is 0.60–0.64 for spheres; a clump packs
# otherwise, so its bed stands at another height: the lid finds it, and the run
# reports it).
PLANNED_SOLID_FRACTION = 0.6
# The shear band of a dense granular flow is about ten grains thick (GDR MiDi 2004,
# Eur. Phys. J. E 14, 341; docs/shear_cell.md, 'Quasi-static'): the shear rate of the
# inertial number is the speed over this band.
SHEAR_BAND_D = 10.0

Fraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False, strict=True)]


class ShearCell(_Strict):
    """The periodic shear cell in particle diameters and its test (docs/shear_cell.md).

    ``cell_length_d`` along the shear and ``cell_width_d`` across it (both periodic),
    ``bed_height_d`` the consolidated bed above the base. ``steady_window`` is the part of
    the shear displacement, as fractions of ``shear_displacement_d``, whose mean is the
    steady friction; the peak is the largest τ/σn before its end. ``consolidate_time_s``
    is how long the lid holds the stress before the shear starts.
    """

    cell_length_d: Annotated[float, Field(ge=4, le=200, allow_inf_nan=False)] = 20.0
    cell_width_d: Annotated[float, Field(ge=3, le=200, allow_inf_nan=False)] = 10.0
    bed_height_d: Annotated[float, Field(ge=4, le=200, allow_inf_nan=False)] = 10.0
    normal_stress_pa: Annotated[float, Field(ge=100, le=1e6, allow_inf_nan=False)] = 5000.0
    shear_speed_m_s: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = 0.01
    shear_displacement_d: Annotated[float, Field(ge=0.5, le=100, allow_inf_nan=False)] = 3.0
    steady_window: Annotated[tuple[Fraction, Fraction], Field(strict=False)] = (0.5, 1.0)
    consolidate_time_s: Annotated[float, Field(ge=0.01, le=100, allow_inf_nan=False)] = 0.3

    @model_validator(mode="after")
    def _fits(self) -> ShearCell:
        low, high = self.steady_window
        if not low < high:
            raise ValueError(
                f"steady_window must be [low, high] with low < high, got [{low:g}, {high:g}]"
            )
        return self

    def grain_count(self, diameter_m: float, grain_volume_m3: float) -> int:
        """Grains of ``grain_volume_m3`` that fill the consolidated bed at
        PLANNED_SOLID_FRACTION."""
        bed_m3 = self.cell_length_d * self.cell_width_d * self.bed_height_d * diameter_m**3
        return math.ceil(PLANNED_SOLID_FRACTION * bed_m3 / grain_volume_m3)

    def inertial_number(self, diameter_m: float, density_kg_m3: float, stress_pa: float) -> float:
        """I = γ̇ d / √(σn / ρs), with γ̇ the shear speed over a band of SHEAR_BAND_D
        grains (GDR MiDi 2004; docs/shear_cell.md, 'Quasi-static')."""
        rate = self.shear_speed_m_s / (SHEAR_BAND_D * diameter_m)
        return inertial_number(rate, diameter_m, stress_pa, density_kg_m3)


def default_dropped(data: Any, key: str, default: Any) -> Any:
    """``data`` without ``key`` when it holds ``default``: a case in the flow box dumps as
    before the shear cell existed (journal headers and run records hash the dump)."""
    if isinstance(data, dict) and data.get(key) == default:
        data.pop(key, None)
    return data
