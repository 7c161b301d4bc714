"""The published figures `demcal study validate` compares with, and the ranges of Zhou
et al. (2002) it sweeps: one place for the validation and its report.

Sources: Santos (2013), the thesis (Tables 4.17 and 4.18, Appendix A); Zhou et al.
(2002) as the thesis quotes it (``tests/data/reference/zhou2002_dem_parameters.csv``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from demcal.studies.fidelity import THESIS_UNCERTAINTY

THESIS_BETA_DEG = 28.9  # Santos (2013), Table 4.17 run 1 (Forma 1, spheres)
THESIS_BAND_DEG = THESIS_UNCERTAINTY * THESIS_BETA_DEG  # ± 1.49°
THESIS_RETAINED = 602  # of 2000 spheres left on the plate
ZHOU_BETA_DEG = 28.1  # Zhou et al. (2002), base case, as the thesis quotes it
# The shapes and the thesis's angles for them (Forma 1 is the sphere).
FORMA_TARGETS = {"thesis_spheres": 28.9, "forma2": 48.4, "forma3": 46.2, "forma4": 51.3}
# The shapes run under the thesis's conditions: its four, and demcal's earlier Forma 4.
FORMA_CASES = (*FORMA_TARGETS, "forma4_equal")


@dataclass(frozen=True)
class ThesisRun:
    """One of the thesis's runs per shape (Santos 2013, Appendix A): grains left on the
    plate of the total, the porosity it printed beside them (of the bed or of the heap,
    it does not say), its fixed end time (s), and β_E, β_D and β (°)."""

    retained: int
    total: int
    porosity: float  # a fraction
    end_time_s: float
    beta_left: float
    beta_right: float
    beta: float


# tests/data/reference/thesis_shape_runs.csv, by demcal's case name (a test compares them)
THESIS_SHAPE_RUNS = {
    "thesis_spheres": ThesisRun(602, 2000, 0.4589, 7.0, 28.7, 29.1, 28.9),
    "forma2": ThesisRun(2413, 5200, 0.4326, 5.0, 44.1, 52.7, 48.4),
    "forma3": ThesisRun(1951, 4200, 0.4297, 5.0, 44.6, 47.8, 46.2),
    "forma4": ThesisRun(2043, 4000, 0.4607, 4.0, 47.2, 55.3, 51.25),
}
# The thesis's image reading: ±1 pixel is 1.31 % of β (docs/flowbox.md, 'Uncertainty').
THESIS_PIXEL_ERROR = 0.0131
# Before its gates opened the thesis filled for about 1 s and settled for 1 s.
THESIS_GATES_AT_S = 2.0

# Each of Zhou's ranges (zhou2002_dem_parameters.csv symbol): the case values at its
# low and its high end, on top of cases/zhou2002.yaml ({} is the base case itself).
# ν stops at 0.45: Zhou's 0.7 is above the 0.5 an isotropic solid allows. (fmt: skip
# below: a table, one range to a row, reads better than the formatter's split.)
ZHOU_SWEEPS: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "d": ("2 → 10 mm", {"particles.diameter_m": 0.002}, {}),
    "mu_r_pp": ("0 → 0.1 mm", {"material.rolling_friction.pp": 0.0},
                {"material.rolling_friction.pp": 0.1e-3}),
    "mu_r_pw": ("0 → 0.2 mm", {"material.rolling_friction.pw": 0.0},
                {"material.rolling_friction.pw": 0.2e-3}),
    "mu_s_pp": ("0 → 0.6", {"material.static_friction.pp": 0.0},
                {"material.static_friction.pp": 0.6}),
    "mu_s_pw": ("0 → 0.6", {"material.static_friction.pw": 0.0}, {}),
    # the heap rule's tolerance counts grains moving between the 1 d columns across the
    # box: six times the thickness moves six times the grains for the same profile
    # change (at 2 grains none of 3 seeds of the 24 d box came to rest within 40 s)
    "w": ("4 d → 24 d", {}, {"geometry.box_thickness_d": 24, "particles.count": 12000,
                             "run.rest.tolerance_grains": 12}),
    "rho": ("500 → 5000 kg/m³", {"particles.density_kg_m3": 500.0},
            {"particles.density_kg_m3": 5000.0}),
    "nu": ("0.1 → 0.45 (his 0.1 → 0.7)",
           {"material.elastic.poisson_ratio": 0.1, "wall.poisson_ratio": 0.1},
           {"material.elastic.poisson_ratio": 0.45, "wall.poisson_ratio": 0.45}),
    # his low end keeps the base's time step (the travel per step limits it, not the
    # Rayleigh time); his high end at 0.5 T_R (stiff: the Rayleigh time limits it)
    "E": ("1e5 → 1e8 Pa",
          {"material.elastic.youngs_modulus_pa": 1e5, "wall.youngs_modulus_pa": 1e5,
           "run.time_step_fraction": 0.2 * (1e5 / 2.16e6) ** 0.5},
          {"material.elastic.youngs_modulus_pa": 1e8, "wall.youngs_modulus_pa": 1e8,
           "run.time_step_fraction": 0.5}),
    "e": ("0.1 → 0.8", {"material.restitution.pp": 0.1, "material.restitution.pw": 0.1},
          {"material.restitution.pp": 0.8, "material.restitution.pw": 0.8}),
}  # fmt: skip
# Zhou's base ties the wall values to the particle's (his Table 4.1: μs_pw = 1.5 μs_pp,
# μr_pw = 2 μr_pp): the same ranges with the wall value following, by that ratio.
ZHOU_TIED_SWEEPS: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "mu_r_pp": ("0 → 0.1 mm, μr_pw = 2 μr_pp",
                {"material.rolling_friction.pp": 0.0, "material.rolling_friction.pw": 0.0},
                {"material.rolling_friction.pp": 0.1e-3, "material.rolling_friction.pw": 0.2e-3}),
    "mu_s_pp": ("0 → 0.6, μs_pw = 1.5 μs_pp",
                {"material.static_friction.pp": 0.0, "material.static_friction.pw": 0.0},
                {"material.static_friction.pp": 0.6, "material.static_friction.pw": 0.9}),
}  # fmt: skip
