"""The model of the reference case both modes of `bench_ladder_noise.py` calibrate on:
one β surface and one seed noise, in one place.

β = 20 + 74 √μr − 18 exp(−μs / 0.1) degrees, fitted by eye to thesis_spheres' runs at
μs 0.05–1, μr 0–0.1 (chord). The seed sd rises with β as the reference case's does by
chord (2026-12-18: 0.8–0.9° at 35–37°, 1.0–1.1° at 43–45°, 1.6–2.4° at 47–49°;
`demcal.measure.uncertainty.NEAR_TARGET_DEG`): sd = 0.9° + 0.15° per degree above 42°.
Each run's noise is drawn from (pair, seed, draw), so two methods run on the same draw
see the same β at the same pair and seed: a comparison on common noise.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from demcal.calibrate.ladder.rungs import BudgetExhausted, Point, Stats
from demcal.calibrate.surrogate.valley import Sample

BASE_DEG, ROLLING_DEG, STATIC_DEG, STATIC_SCALE = 20.0, 74.0, 18.0, 0.1
SEED_SD_DEG, SD_PER_DEG, SD_RISE_FROM_DEG = 0.9, 0.15, 42.0
START = Point(0.4, 0.05)  # the reference case's pair (EDEM RVD = LIGGGHTS coefficients)
MU_S_BOUNDS, MU_R_BOUNDS = (0.05, 1.0), (0.0, 0.4)
MU_R_FIRST_STEP = 0.01
BUDGET = 40


def model_beta(p: Point) -> float:
    """The true β (°) of the model at a pair."""
    return (
        BASE_DEG + ROLLING_DEG * math.sqrt(p.mu_r) - STATIC_DEG * math.exp(-p.mu_s / STATIC_SCALE)
    )


def model_mu_r(target: float, mu_s: float) -> float:
    """The μr at which the model gives ``target`` at ``mu_s`` (model_beta solved for μr)."""
    return ((target - BASE_DEG + STATIC_DEG * math.exp(-mu_s / STATIC_SCALE)) / ROLLING_DEG) ** 2


def seed_sd(beta: float, sd: float = SEED_SD_DEG, sd_per_deg: float = SD_PER_DEG) -> float:
    """One run's seed sd (°) at a true β: ``sd``, rising by ``sd_per_deg`` a degree above 42°."""
    return sd + sd_per_deg * max(0.0, beta - SD_RISE_FROM_DEG)


class NoisyModel:
    """``evaluate(point, n) -> Stats``: the model's β plus seed noise, within a budget."""

    def __init__(
        self,
        draw: int,
        budget: int = BUDGET,
        sd: float = SEED_SD_DEG,
        sd_per_deg: float = SD_PER_DEG,
    ) -> None:
        self.draw, self.budget, self.sd, self.sd_per_deg = draw, budget, sd, sd_per_deg
        self.runs: dict[tuple[Point, int], float] = {}

    def beta(self, point: Point, seed: int) -> float:
        """Seed ``seed``'s β at ``point`` in this draw, whether or not it was run."""
        tag = f"{point.key()}/{seed}/{self.draw}".encode()
        truth = model_beta(point)
        noise = np.random.default_rng(zlib.crc32(tag)).normal(0.0, 1.0)
        return truth + seed_sd(truth, self.sd, self.sd_per_deg) * float(noise)

    def __call__(self, point: Point, n: int) -> Stats:
        betas = []
        for seed in range(1, n + 1):
            key = (point, seed)
            if key not in self.runs:
                if len(self.runs) >= self.budget:
                    raise BudgetExhausted
                self.runs[key] = self.beta(point, seed)
            betas.append(self.runs[key])
        return Stats(point=point, betas=tuple(betas), seeds=tuple(range(1, n + 1)))

    def samples(self) -> list[Sample]:
        """Every run so far, as the surrogate reads the run cache."""
        return [Sample(p.mu_s, p.mu_r, beta) for (p, _seed), beta in self.runs.items()]
