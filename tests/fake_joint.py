"""A model material for calibrations to two targets: β and the settled bed's bulk
density as known functions of (μs, μr) with seed noise, as a run result no simulator
made (for the joint search's own logic; its LIGGGHTS runs are tested apart)."""

from __future__ import annotations

import dataclasses
import zlib

import numpy as np

from demcal.case import Case
from demcal.measure.bed import BedNumbers

from .fake_calibration import fake_result

BETA_SD, RHO_SD = 0.8, 4.0  # one run's seed scatter: °, kg/m³


@dataclasses.dataclass(frozen=True)
class ModelMaterial:
    """β = 20 + 12 μs + 40 μr and ρ = 1550 − 200 μs + ``rho_mu_r`` μr (the default
    crosses β's iso-lines at 50°; −1000 makes them all but parallel)."""

    rho_mu_r: float = 300.0

    def beta(self, mu_s: float, mu_r: float) -> float:
        return 20.0 + 12.0 * mu_s + 40.0 * mu_r

    def rho(self, mu_s: float, mu_r: float) -> float:
        return 1550.0 - 200.0 * mu_s + self.rho_mu_r * mu_r

    def run(self, case: Case):
        m = case.material
        mu_s, mu_r = m.static_friction.pp, m.rolling_friction.pp
        key = f"{mu_s:.6g}/{mu_r:.6g}/{case.run.seed}/{self.rho_mu_r:g}".encode()
        rng = np.random.default_rng(zlib.crc32(key))
        beta = self.beta(mu_s, mu_r) + rng.normal(0.0, BETA_SD)
        rho = self.rho(mu_s, mu_r) + rng.normal(0.0, RHO_SD)
        bed = BedNumbers(
            retained_grains=600,
            total_grains=2000,
            retained_mass_kg=0.3,
            total_mass_kg=1.0,
            retained_fraction=0.3,
            bed_bulk_density_kg_m3=rho,
            bed_porosity=1 - rho / 2500,
            bed_region_m=(-0.17, 0.17, 0.01, 0.03, 0.01, 0.11),
            bed_height_m=0.115,
            bed_bulk_density_whole_kg_m3=rho - 50,
            bed_porosity_whole=1 - (rho - 50) / 2500,
            heap_bulk_density_kg_m3=rho - 100,
            heap_porosity=1 - (rho - 100) / 2500,
            heap_volume_m3=4e-4,
        )
        return fake_result(case, beta=beta).model_copy(update={"bed": bed})
