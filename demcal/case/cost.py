"""What a case costs and how much room its grains take: the shape of one grain, and
the CPU-hours and memory of one run.

LIGGGHTS 3.8 costs about 7.5e-8 CPU-seconds per grain and time step here (2000
spheres, 5.4e5 steps in 80 s on one core of the development machine) and 250 bytes
per grain above a 20 MB base (its "Memory usage per processor" lines for 400 and
2000 grains).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Protocol

import numpy as np

from demcal.case.sections import Geometry, Material, Particles, Run
from demcal.case.shear_cell import ShearCell
from demcal.physics.contact_mechanics import rayleigh_time_step
from demcal.physics.shapes import LIBRARY_ENVELOPE_M, SHAPES, GrainShape, Sphere, clump_geometry


class CostedCase(Protocol):
    """The sections of a `demcal.case.Case` a run's cost depends on (a protocol, so that
    the case's validator can price itself without an import circle)."""

    @property
    def particles(self) -> Particles: ...
    @property
    def material(self) -> Material: ...
    @property
    def geometry(self) -> Geometry: ...
    @property
    def run(self) -> Run: ...
    @property
    def scene(self) -> str: ...
    @property
    def shear(self) -> ShearCell: ...


MAX_GRAINS = 200_000
CPU_S_PER_GRAIN_STEP = 7.5e-8
BYTES_PER_GRAIN = 250.0
BASE_MEMORY_BYTES = 20e6


def grain_shape(particles: Particles) -> GrainShape:
    """The spheres of one grain, in metres, and its volume."""
    spheres: tuple[tuple[float, float, float, float], ...]
    if particles.shape == "sphere":
        spheres = ((0.0, 0.0, 0.0, particles.diameter_m / 2.0),)
    elif particles.shape == "custom":
        assert particles.clump is not None
        spheres = tuple((s.x_m, s.y_m, s.z_m, s.radius_m) for s in particles.clump)
    else:
        scale = particles.diameter_m / LIBRARY_ENVELOPE_M
        spheres = tuple(
            (s.x * scale, s.y * scale, s.z * scale, s.radius * scale)
            for s in SHAPES[particles.shape].spheres
        )
    return GrainShape(spheres=spheres, volume_m3=_union_volume(spheres))


@cache
def _union_volume(spheres: tuple[tuple[float, float, float, float], ...]) -> float:
    return clump_geometry([Sphere(*s) for s in spheres]).volume_m3


@dataclass(frozen=True)
class RunCost:
    """What one run up to ``run.max_time_s`` costs, from the rates above."""

    steps: float
    cpu_hours: float
    memory_gb: float

    def wall_hours(self, ranks: int) -> float:
        """The wall time on ``ranks`` MPI ranks, the grains shared evenly between them."""
        return self.cpu_hours / max(1, ranks)

    def refusal(self) -> str | None:
        """Why demcal will not start such a run (None: it will)."""
        if not (self.steps <= MAX_STEPS and self.cpu_hours <= MAX_CPU_HOURS):
            return (
                f"{self.steps:.3g} time steps and about {self.cpu_hours:.3g} CPU-hours a run "
                f"(demcal takes at most {MAX_STEPS:.0e} steps and {MAX_CPU_HOURS:g} CPU-hours)"
            )
        if self.memory_gb > MAX_MEMORY_GB:
            return (
                f"about {self.memory_gb:.3g} GB of memory a run (demcal takes at most "
                f"{MAX_MEMORY_GB:g} GB)"
            )
        return None


# The keys that drive the cost, named in every refusal: one rule for all of them.
COST_KEYS = (
    "particles.count, particles.diameter_m (and the clump's smallest sphere), "
    "particles.density_kg_m3, material.elastic, run.time_step_fraction, run.max_time_s "
    "(scene shear_cell: the shear section's cell, displacement and speed)"
)
# The fill may take this many fill times for its last grains to find room.
FILL_TIME_ALLOWANCE = 3.0
MAX_STEPS = 1e9
# about 200 reference runs (0.045 CPU-hours each), 25 of Forma 2, or MAX_GRAINS spheres
MAX_CPU_HOURS = 10.0
MAX_MEMORY_GB = 16.0


def run_cost(case: CostedCase) -> RunCost:
    """Steps, CPU-hours and memory of one run up to ``run.max_time_s``. The time step
    follows the smallest sphere (of a clump, or of the size distribution's ±3σ)."""
    p, e = case.particles, case.material.elastic
    shape = grain_shape(p)
    smallest = shape.smallest_radius_m * (1.0 - 3.0 * p.size_sd_fraction)
    with np.errstate(all="ignore"):
        dt = case.run.time_step_fraction * rayleigh_time_step(
            smallest, p.density_kg_m3, e.shear_pa, e.poisson_ratio
        )
        steps = scene_time_s(case) / dt if dt > 0 else math.inf
    spheres = scene_grains(case) * len(shape.spheres)
    cpu_hours = spheres * steps * CPU_S_PER_GRAIN_STEP / 3600.0
    memory_gb = (BASE_MEMORY_BYTES + spheres * BYTES_PER_GRAIN) / 1e9
    return RunCost(steps=steps, cpu_hours=cpu_hours, memory_gb=memory_gb)


def scene_grains(case: CostedCase) -> int:
    """The grains one run of the case's scene holds (the shear cell's follow from it)."""
    if case.scene == "shear_cell":
        p = case.particles
        return case.shear.grain_count(p.diameter_m, grain_shape(p).volume_m3)
    return case.particles.count


def scene_time_s(case: CostedCase) -> float:
    """The longest simulated time of one run (s): the flow box's ``run.max_time_s``; the
    shear cell's fill, settle, consolidation and shear."""
    if case.scene != "shear_cell":
        return case.run.max_time_s
    s, d = case.shear, case.particles.diameter_m
    shear_s = s.shear_displacement_d * d / s.shear_speed_m_s
    fill_s = case.run.fill_time_s * FILL_TIME_ALLOWANCE
    return fill_s + case.run.settle_time_s + s.consolidate_time_s + shear_s


# A heap must stand this high for the measurement (repose needs 1.5 d), and a heap's
# grains pack at about this solid fraction.
LEAST_HEAP_HEIGHT_D = 2.0
HEAP_PACKING = 0.6


def least_heap_grains(case: CostedCase) -> int:
    """The fewest grains that can leave a measurable heap: a wedge LEAST_HEAP_HEIGHT_D
    high across the plate and the box's thickness, at HEAP_PACKING."""
    g, d = case.geometry, case.particles.diameter_m
    wedge_m3 = 0.5 * g.plate_width_d * LEAST_HEAP_HEIGHT_D * g.box_thickness_d * d**3
    return math.ceil(wedge_m3 * HEAP_PACKING / grain_shape(case.particles).volume_m3)
