"""Values that are legal but most likely a unit slip: one line each, naming the key,
the value and the unit it most likely was (the case keeps it; the user decides).

- a solid lighter than 100 kg/m³ (no grain is: cork is 240): g/cm³ given as kg/m³;
  it also shortens the Rayleigh time step by √1000 ≈ 31×;
- a grain over 0.1 m across: millimetres given as metres;
- a run estimated over an hour (demcal.case.cost): worth knowing before it starts.
"""

from __future__ import annotations

from demcal.case.cost import run_cost
from demcal.case.model import Case

LIGHTEST_SOLID_KG_M3 = 100.0
LARGEST_GRAIN_M = 0.1
LONG_RUN_CPU_HOURS = 1.0


def unit_slips(case: Case) -> list[str]:
    """The warnings a case earns (none for the packaged cases)."""
    out = []
    rho, d = case.particles.density_kg_m3, case.particles.diameter_m
    if rho < LIGHTEST_SOLID_KG_M3:
        out.append(
            f"particles.density_kg_m3 {rho:g}: lighter than any solid grain; if it is g/cm³, "
            f"the value is {rho * 1000:g} kg/m³ (as given, the time step falls ~31×)"
        )
    if d > LARGEST_GRAIN_M:
        out.append(
            f"particles.diameter_m {d:g}: a grain over {LARGEST_GRAIN_M * 100:g} cm across; "
            f"if it is millimetres, the value is {d / 1000:g} m"
        )
    cost = run_cost(case)
    if cost.cpu_hours > LONG_RUN_CPU_HOURS:
        out.append(
            f"one run is estimated at {cost.steps:.3g} time steps, about "
            f"{cost.cpu_hours:.1f} CPU-hours (`demcal check` says why)"
        )
    return out
