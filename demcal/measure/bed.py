"""The experiment's other numbers (docs/flowbox.md, 'The other numbers'): what is left on
the plate, and how densely the grains lie in the settled bed and in the heap.

Read from two states of one run: the settled bed just before the gates open
(``dump/settled.dump``) and the heap at the end (``dump/final.dump``).

- Retained: the grains whose centre lies above the plate between its ends (clumps
  counted once), their mass and its fraction of the bed's mass.
- The bed's bulk density and porosity in a central region away from the end walls
  (``END_MARGIN_D``), the front and back walls (``WALL_MARGIN_D``), the base and the
  free surface (``SURFACE_MARGIN_D``): the solid fraction of that block, sampled at
  ``SAMPLE_POINTS`` random points (a point is solid when it lies in a sphere, so a
  clump's overlaps count once). In a box 4 d thick every region is within 1–2 d of a
  wall: the region is stated, never called wall-free.
- The whole bed: the bed's mass over the volume below its mean free surface (box length
  × thickness × mean height of the surface, in columns ``COLUMN_D`` wide).
- The heap: the retained mass over the volume below the heap's free surface, across the
  plate (thickness × Σ surface height × column width); porosity = 1 − ρ_bulk / ρ_grain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from demcal.core.errors import MeasureError
from demcal.measure.flanks import free_surface_profile
from demcal.measure.ruler import Frame
from demcal.measure.uncertainty import beta_error

END_MARGIN_D = 3.0
WALL_MARGIN_D = 1.0
SURFACE_MARGIN_D = 1.0
COLUMN_D = 0.5
SAMPLE_POINTS = 200_000
SAMPLE_SEED = 0  # fixed: the same state always reads the same number
NEAREST = 8


@dataclass(frozen=True)
class Grains:
    """The spheres of one state (m) and, for clumps, the body each belongs to."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    radius: np.ndarray
    body: np.ndarray | None = None

    def count(self, mask: np.ndarray) -> int:
        """Grains among the spheres of ``mask`` (a clump counts once)."""
        if self.body is None:
            return int(mask.sum())
        return len(np.unique(self.body[mask]))


@dataclass(frozen=True)
class Container:
    """Where the bed lies (m): the measurement frame (the plate, its top the base, and
    the front and back walls) and the end walls, with the grain diameter."""

    frame: Frame
    x_min: float
    x_max: float
    diameter_m: float


# The other numbers a study tabulates (mean and standard error over seeds), by name.
OBSERVABLES = (
    "retained_fraction",
    "bed_bulk_density_kg_m3",
    "bed_porosity",
    "bed_porosity_whole",
    "heap_bulk_density_kg_m3",
    "heap_porosity",
)


def observable_columns(numbers: list[BedNumbers]) -> dict[str, float]:
    """``<name>_mean`` and ``<name>_stderr`` (standard error over the runs) of each of
    OBSERVABLES; NaN without runs, a standard error of NaN from one."""
    columns: dict[str, float] = {}
    for name in OBSERVABLES:
        error = beta_error([getattr(n, name) for n in numbers])  # any quantity's mean ± se
        columns[f"{name}_mean"], columns[f"{name}_stderr"] = error.mean, error.scatter
    return columns


@dataclass(frozen=True)
class BedNumbers:
    """Retained grains, and the bulk densities (kg/m³) and porosities of bed and heap."""

    retained_grains: int
    total_grains: int
    retained_mass_kg: float
    total_mass_kg: float
    retained_fraction: float  # of the bed's mass
    bed_bulk_density_kg_m3: float  # the central region
    bed_porosity: float
    bed_region_m: tuple[float, float, float, float, float, float]  # x, y, z bounds
    bed_height_m: float  # the mean free surface above the base
    bed_bulk_density_whole_kg_m3: float
    bed_porosity_whole: float
    heap_bulk_density_kg_m3: float
    heap_porosity: float
    heap_volume_m3: float


def surface_heights(
    grains: Grains, mask: np.ndarray, x_from: float, x_to: float, base_z: float, width: float
) -> np.ndarray:
    """The free surface above ``base_z`` (m) at the middle of each column ``width`` wide
    from ``x_from`` to ``x_to``: the upper envelope of the spheres of ``mask`` seen along
    y (`demcal.measure.flanks.free_surface_profile`), 0 where no sphere covers it."""
    n = max(1, round((x_to - x_from) / width))
    edges = np.linspace(x_from, x_to, n + 1)
    middles = (edges[:-1] + edges[1:]) / 2.0
    x, z, r = grains.x[mask], grains.z[mask] - base_z, grains.radius[mask]
    return np.clip(free_surface_profile(x, z, r, middles), 0.0, None)


def solid_fraction(
    grains: Grains,
    region: tuple[float, ...],
    points: int = SAMPLE_POINTS,
    seed: int = SAMPLE_SEED,
) -> float:
    """The share of ``region`` (x0, x1, y0, y1, z0, z1 in m) that lies inside a sphere,
    at ``points`` random points (standard error `sampling_stderr`, 0.001 here)."""
    x0, x1, y0, y1, z0, z1 = region
    if x1 <= x0 or y1 <= y0 or z1 <= z0:
        raise MeasureError(f"the bed region {region} is empty: the bed is too low or too thin")
    rng = np.random.default_rng(seed)
    sample = rng.uniform((x0, y0, z0), (x1, y1, z1), size=(points, 3))
    tree = cKDTree(np.column_stack((grains.x, grains.y, grains.z)))
    # the nearest centres within the largest radius; a point lies in at most a few spheres
    gap, near = tree.query(sample, k=NEAREST, distance_upper_bound=float(grains.radius.max()))
    radius = np.append(grains.radius, 0.0)[near]  # a missing neighbour has index n
    return float((gap <= radius).any(axis=1).mean())


def sampling_stderr(solid: float, points: int = SAMPLE_POINTS) -> float:
    """The standard error of a solid fraction ``solid`` read at ``points`` uniform random
    points: each point is solid with probability φ, so the share is binomial,
    √(φ(1 − φ)/points)."""
    return math.sqrt(solid * (1.0 - solid) / points)


def grain_masses(grains: Grains, grain_volume_m3: float, density_kg_m3: float) -> np.ndarray:
    """Each sphere's share of its grain's mass (kg): a sphere's own mass, or a clump's
    mass (its union's volume × ρ) spread over its spheres."""
    if grains.body is None:
        return density_kg_m3 * 4.0 / 3.0 * math.pi * grains.radius**3
    _, index, per_body = np.unique(grains.body, return_inverse=True, return_counts=True)
    return density_kg_m3 * grain_volume_m3 / per_body[index]


def measure_bed(
    settled: Grains,
    final: Grains,
    box: Container,
    grain_volume_m3: float,
    density_kg_m3: float,
) -> BedNumbers:
    """The other numbers of one run (module docstring), from its settled and final states."""
    d, f = box.diameter_m, box.frame
    thickness = f.y_back - f.y_front
    bed_mass = grain_masses(settled, grain_volume_m3, density_kg_m3)
    in_bed = settled.z > f.plate_z
    tops = surface_heights(settled, in_bed, box.x_min, box.x_max, f.plate_z, COLUMN_D * d)
    bed_height = float(tops.mean())
    region = (
        box.x_min + END_MARGIN_D * d,
        box.x_max - END_MARGIN_D * d,
        f.y_front + WALL_MARGIN_D * d,
        f.y_back - WALL_MARGIN_D * d,
        f.plate_z + SURFACE_MARGIN_D * d,
        f.plate_z + bed_height - SURFACE_MARGIN_D * d,
    )
    phi = solid_fraction(settled, region)
    total_mass = float(bed_mass[in_bed].sum())
    whole = total_mass / ((box.x_max - box.x_min) * thickness * bed_height)

    final_mass = grain_masses(final, grain_volume_m3, density_kg_m3)
    on_plate = (final.z > f.plate_z) & (final.x >= f.plate_x_min) & (final.x <= f.plate_x_max)
    retained_mass = float(final_mass[on_plate].sum())
    heap = surface_heights(final, on_plate, f.plate_x_min, f.plate_x_max, f.plate_z, COLUMN_D * d)
    heap_volume = thickness * float(heap.sum()) * (f.plate_x_max - f.plate_x_min) / len(heap)
    heap_density = retained_mass / heap_volume if heap_volume > 0 else 0.0
    return BedNumbers(
        retained_grains=final.count(on_plate),
        total_grains=settled.count(in_bed),
        retained_mass_kg=retained_mass,
        total_mass_kg=total_mass,
        retained_fraction=retained_mass / total_mass if total_mass > 0 else 0.0,
        bed_bulk_density_kg_m3=phi * density_kg_m3,
        bed_porosity=1.0 - phi,
        bed_region_m=region,
        bed_height_m=bed_height,
        bed_bulk_density_whole_kg_m3=whole,
        bed_porosity_whole=1.0 - whole / density_kg_m3,
        heap_bulk_density_kg_m3=heap_density,
        heap_porosity=1.0 - heap_density / density_kg_m3,
        heap_volume_m3=heap_volume,
    )
