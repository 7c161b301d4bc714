"""Particle shapes: single spheres and multisphere clumps (Santos 2013, Tables 4.14–4.16).

The thesis lists for each shape its number of spheres, volume, surface and
sphericity, all "inscribed in a 10 mm diameter", but no sphere centres or radii.
The clumps below are chosen so that their union reproduces those figures:

- Forma 1: one sphere of 5 mm radius (exact).
- Forma 2: two spheres of 3 mm radius 3 mm apart. The union is exactly 190.85 mm³
  and 54π = 169.65 mm², 9 mm long.
- Forma 3: three spheres of 3 mm radius on an equilateral triangle of side 3.21 mm,
  9.71 mm across.
- Forma 4: three spheres of 2.77 mm radius on an equilateral triangle of side 3.556 mm
  and a fourth of 2.0 mm radius on its axis, 4.07 mm above the triangle's plane:
  259.6 mm³ (−0.3 %), 242.9 mm² (−0.45 %), ψ 0.810, 10.12 mm across. The smallest
  radius is the thesis's: its Rayleigh time for Forma 4, 3.72e-5 s against 5.59e-5 s
  for the 3 mm spheres of Forma 2 and 3 (Appendix A; the Rayleigh time scales with the
  radius), puts it at 3 × 3.72/5.59 = 2.0 mm. Found by least squares on volume and
  surface with the smallest radius held at 2.0 mm (a cone of four was the simplest
  arrangement that meets both within 1 %).
- ``forma4_equal``: the earlier Forma 4, four spheres of 2.556 mm radius on a regular
  tetrahedron of edge 4.19 mm, 10.24 mm across. Its volume and surface are the
  thesis's, but its smallest sphere (2.556 mm) is not, so its time step is 1.28 times
  the thesis's.

`clump_geometry` gives a union's volume and surface. It is exact (inclusion–exclusion
over pairs: lens volumes and spherical caps, Weisstein's formulas) when no point lies
in three spheres. Otherwise it uses Monte Carlo with its standard error stated (the
volume from points in the bounding box, the surface from points on each sphere that
lie in no other sphere).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sphere:
    """One sphere of a clump: centre and radius in metres."""

    x: float
    y: float
    z: float
    radius: float

    def centre(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])


@dataclass(frozen=True)
class ClumpGeometry:
    """Volume (m³), surface (m²) and sphericity of a union of spheres."""

    volume_m3: float
    surface_m2: float
    method: str
    volume_stderr_m3: float = 0.0
    surface_stderr_m2: float = 0.0

    @property
    def sphericity(self) -> float:
        return sphericity(self.volume_m3, self.surface_m2)


def sphericity(volume: float, surface: float) -> float:
    """Wadell's sphericity ψ = π^(1/3) (6V)^(2/3) / S: the surface of the sphere of equal
    volume over the particle's surface."""
    return math.pi ** (1.0 / 3.0) * (6.0 * volume) ** (2.0 / 3.0) / surface


def lens_volume(r1: float, r2: float, d: float) -> float:
    """Volume of the intersection of two spheres with centres d apart (Weisstein, Sphere-
    Sphere Intersection): π (r1 + r2 − d)² (d² + 2d(r1 + r2) − 3(r1 − r2)²) / (12 d)."""
    if d >= r1 + r2:
        return 0.0
    if d <= abs(r1 - r2):
        return 4.0 / 3.0 * math.pi * min(r1, r2) ** 3
    return (
        math.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)
    )


def buried_cap_area(r_self: float, r_other: float, d: float) -> float:
    """Area of the cap of sphere ``r_self`` that lies inside the other sphere: 2π r h."""
    if d >= r_self + r_other:
        return 0.0
    if d <= abs(r_self - r_other):
        return 4.0 * math.pi * r_self**2 if r_self < r_other else 0.0
    plane = (d * d + r_self * r_self - r_other * r_other) / (2 * d)  # from the own centre
    return 2.0 * math.pi * r_self * (r_self - plane)


def _overlap(a: Sphere, b: Sphere) -> bool:
    return float(np.linalg.norm(a.centre() - b.centre())) < a.radius + b.radius


def _triple_overlap_possible(spheres: list[Sphere]) -> bool:
    """Whether any three spheres overlap pairwise (then a point may lie in all three)."""
    return any(
        _overlap(a, b) and _overlap(b, c) and _overlap(a, c)
        for a, b, c in itertools.combinations(spheres, 3)
    )


def clump_geometry(spheres: list[Sphere], samples: int = 400_000, seed: int = 0) -> ClumpGeometry:
    """Volume and surface of the union of ``spheres`` (exact when no triple overlap)."""
    if not spheres:
        raise ValueError("a clump needs at least one sphere")
    if not _triple_overlap_possible(spheres):
        volume = sum(4.0 / 3.0 * math.pi * s.radius**3 for s in spheres)
        surface = sum(4.0 * math.pi * s.radius**2 for s in spheres)
        for a, b in itertools.combinations(spheres, 2):
            d = float(np.linalg.norm(a.centre() - b.centre()))
            volume -= lens_volume(a.radius, b.radius, d)
            surface -= buried_cap_area(a.radius, b.radius, d) + buried_cap_area(
                b.radius, a.radius, d
            )
        return ClumpGeometry(volume, surface, "exact")
    return _monte_carlo(spheres, samples, seed)


def _monte_carlo(spheres: list[Sphere], samples: int, seed: int) -> ClumpGeometry:
    rng = np.random.default_rng(seed)
    centres = np.array([s.centre() for s in spheres])
    radii = np.array([s.radius for s in spheres])
    lo = (centres - radii[:, None]).min(axis=0)
    hi = (centres + radii[:, None]).max(axis=0)
    box = float(np.prod(hi - lo))
    points = rng.uniform(lo, hi, size=(samples, 3))
    inside = (((points[:, None, :] - centres[None]) ** 2).sum(-1) <= radii**2).any(axis=1)
    p = float(inside.mean())
    volume = box * p
    volume_se = box * math.sqrt(p * (1 - p) / samples)
    surface, surface_var = 0.0, 0.0
    per_sphere = max(1000, samples // len(spheres))
    for i, sphere in enumerate(spheres):
        directions = rng.normal(size=(per_sphere, 3))
        directions /= np.linalg.norm(directions, axis=1)[:, None]
        on_surface = centres[i] + sphere.radius * directions
        distance2 = ((on_surface[:, None, :] - centres[None]) ** 2).sum(-1)
        buried = distance2 < radii**2 * (1 - 1e-12)
        buried[:, i] = False
        exposed = float((~buried.any(axis=1)).mean())
        area = 4.0 * math.pi * sphere.radius**2
        surface += area * exposed
        surface_var += area**2 * exposed * (1 - exposed) / per_sphere
    return ClumpGeometry(volume, surface, "monte_carlo", volume_se, math.sqrt(surface_var))


def bounding_diameter(spheres: list[Sphere]) -> float:
    """Diameter of the sphere about the centroid of the centres that holds the clump (m)."""
    centres = np.array([s.centre() for s in spheres])
    middle = centres.mean(axis=0)
    return 2.0 * max(float(np.linalg.norm(s.centre() - middle)) + s.radius for s in spheres)


@dataclass(frozen=True)
class Shape:
    """A named particle shape of the library, with the thesis's figures for it
    (Santos 2013, Tables 4.14–4.16: volume mm³, surface mm², sphericity)."""

    name: str
    spheres: tuple[Sphere, ...]
    description: str
    thesis: tuple[float, float, float]

    @property
    def n_spheres(self) -> int:
        return len(self.spheres)

    @property
    def smallest_radius_m(self) -> float:
        return min(s.radius for s in self.spheres)

    def geometry(self) -> ClumpGeometry:
        return clump_geometry(list(self.spheres))


def _triangle(radius: float, side: float) -> tuple[Sphere, ...]:
    circum = side / math.sqrt(3.0)
    return tuple(
        Sphere(circum * math.cos(t), circum * math.sin(t), 0.0, radius)
        for t in (math.pi / 2, math.pi / 2 + 2 * math.pi / 3, math.pi / 2 + 4 * math.pi / 3)
    )


def _tetrahedron(radius: float, edge: float) -> tuple[Sphere, ...]:
    k = edge / (2.0 * math.sqrt(2.0))
    corners = ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))
    return tuple(Sphere(k * a, k * b, k * c, radius) for a, b, c in corners)


def _capped_triangle(
    radius: float, side: float, cap_radius: float, height: float
) -> tuple[Sphere, ...]:
    """Three spheres of ``radius`` on a triangle in z = 0 and one of ``cap_radius`` on
    its axis at z = ``height``."""
    return (*_triangle(radius, side), Sphere(0.0, 0.0, height, cap_radius))


MM = 1e-3
# The library's shapes are all inscribed in a 10 mm diameter; a case scales them to
# its particles.diameter_m.
LIBRARY_ENVELOPE_M = 10.0 * MM


@dataclass(frozen=True)
class GrainShape:
    """The spheres (x, y, z, r in metres) of one grain of a case, and its volume (m³)."""

    spheres: tuple[tuple[float, float, float, float], ...]
    volume_m3: float

    @property
    def smallest_radius_m(self) -> float:
        return min(s[3] for s in self.spheres)

    @property
    def mean_radius_m(self) -> float:
        return sum(s[3] for s in self.spheres) / len(self.spheres)


SHAPES: dict[str, Shape] = {
    "forma1": Shape(
        "forma1", (Sphere(0.0, 0.0, 0.0, 5.0 * MM),), "one sphere, 10 mm", (523.60, 314.16, 1.00)
    ),
    "forma2": Shape(
        "forma2",
        (Sphere(-1.5 * MM, 0.0, 0.0, 3.0 * MM), Sphere(1.5 * MM, 0.0, 0.0, 3.0 * MM)),
        "two spheres of 3 mm radius, 3 mm apart",
        (190.85, 169.65, 0.94),
    ),
    "forma3": Shape(
        "forma3",
        _triangle(3.0 * MM, 3.21 * MM),
        "three spheres of 3 mm radius, triangle side 3.21 mm",
        (260.92117, 214.79068, 0.92),
    ),
    "forma4": Shape(
        "forma4",
        _capped_triangle(2.77 * MM, 3.556 * MM, 2.0 * MM, 4.07 * MM),
        "three spheres of 2.77 mm radius (triangle side 3.556 mm) capped by one of 2.0 mm",
        (260.41785, 243.96045, 0.81),
    ),
    "forma4_equal": Shape(
        "forma4_equal",
        _tetrahedron(2.556 * MM, 4.19 * MM),
        "four spheres of 2.556 mm radius, tetrahedron edge 4.19 mm",
        (260.41785, 243.96045, 0.81),
    ),
}


def shape_table() -> list[dict[str, object]]:
    """The library as rows: spheres, volume, surface, sphericity, and the thesis's."""
    rows: list[dict[str, object]] = []
    for shape in SHAPES.values():
        g = shape.geometry()
        rows.append(
            {
                "shape": shape.name,
                "n_spheres": shape.n_spheres,
                "volume_mm3": g.volume_m3 * 1e9,
                "surface_mm2": g.surface_m2 * 1e6,
                "sphericity": g.sphericity,
                "method": g.method,
                "volume_stderr_mm3": g.volume_stderr_m3 * 1e9,
                "surface_stderr_mm2": g.surface_stderr_m2 * 1e6,
                "bounding_diameter_mm": bounding_diameter(list(shape.spheres)) * 1e3,
                "thesis_volume_mm3": shape.thesis[0],
                "thesis_surface_mm2": shape.thesis[1],
                "thesis_sphericity": shape.thesis[2],
                "description": shape.description,
            }
        )
    return rows
