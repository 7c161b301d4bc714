"""What a case costs and how much room its grains take: the shape of one grain, and
the CPU-hours and memory of one run.

LIGGGHTS 3.8 costs about 7.5e-8 CPU-seconds per grain and time step here (2000
spheres, 5.4e5 steps in 80 s on one core of the development machine) and 250 bytes
per grain above a 20 MB base (its "Memory usage per processor" lines for 400 and
2000 grains).
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from demcal.case.sections import Particles
from demcal.physics import rayleigh_time_step
from demcal.shapes import LIBRARY_ENVELOPE_M, SHAPES, GrainShape, Sphere, clump_geometry

if TYPE_CHECKING:
    from demcal.case.model import Case

MAX_GRAINS = 200_000
CPU_S_PER_GRAIN_STEP = 7.5e-8
BYTES_PER_GRAIN = 250.0
BASE_MEMORY_BYTES = 20e6


def grain_shape(particles: Particles) -> GrainShape:
    """The spheres of one grain, in metres, and its volume."""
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


def run_cost(case: Case) -> tuple[float, float]:
    """(CPU-hours, GB of memory) of one run up to ``run.max_time_s``, from the rates above."""
    e = case.material.elastic
    r = case.particles.diameter_m / 2.0
    dt = case.run.time_step_fraction * rayleigh_time_step(
        r, case.particles.density_kg_m3, e.shear_pa, e.poisson_ratio
    )
    steps = case.run.max_time_s / dt
    count = case.particles.count
    cpu_hours = count * steps * CPU_S_PER_GRAIN_STEP / 3600.0
    memory_gb = (BASE_MEMORY_BYTES + count * BYTES_PER_GRAIN) / 1e9
    return cpu_hours, memory_gb
