"""One grain of a case: its spheres, size classes, volume and mass, and the one
effective radius its rolling friction is converted with."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from demcal.case import Case, grain_shape
from demcal.physics.contact_mechanics import (
    STANDARD_GRAVITY_M_S2,
    liggghts_rolling_friction,
    rolling_friction_in_convention,
    sphere_volume,
)


@dataclass(frozen=True)
class Grain:
    """One grain: its spheres (x, y, z, r in m; one for a sphere) and size classes.

    ``size_classes`` are (radius m, number fraction) of a discretised normal size
    distribution; a single class for monodisperse grains.
    """

    multisphere: bool
    spheres: tuple[tuple[float, float, float, float], ...]
    size_classes: tuple[tuple[float, float], ...]
    volume_m3: float
    mass_kg: float
    smallest_radius_m: float
    contact_radius_m: float

    @property
    def n_spheres(self) -> int:
        return len(self.spheres)

    def lift_work_per_sphere_j(self, height_m: float, ratio: float = 1.0) -> float:
        """``ratio`` × m g ``height_m`` per sphere of the grain: LIGGGHTS sums kinetic
        energy over spheres, so an energy rule in a deck is per sphere (the product in
        this order: the golden decks pin its last digit)."""
        return ratio * self.mass_kg / self.n_spheres * STANDARD_GRAVITY_M_S2 * height_m

    @property
    def largest_radius_m(self) -> float:
        """The largest sphere of any grain (of a clump, or of the size classes)."""
        return max(max(r for *_, r in self.spheres), max(r for r, _ in self.size_classes))


# A normal size distribution is discretised into this many classes over ±3 σ.
SIZE_CLASSES = 7


def normal_size_classes(
    mean_radius_m: float, sd_fraction: float
) -> tuple[tuple[float, float], ...]:
    """(radius, number fraction) of equal-width classes over mean ± 3σ, each class at its
    midpoint with the normal probability of its interval."""
    if sd_fraction == 0.0:
        return ((mean_radius_m, 1.0),)
    sd = sd_fraction * mean_radius_m
    edges = [-3.0 + 6.0 * k / SIZE_CLASSES for k in range(SIZE_CLASSES + 1)]

    def cdf(z: float) -> float:
        return 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))

    weights = [cdf(b) - cdf(a) for a, b in itertools.pairwise(edges)]
    total = sum(weights)
    return tuple(
        (mean_radius_m + sd * (a + b) / 2.0, w / total)
        for (a, b), w in zip(itertools.pairwise(edges), weights, strict=True)
    )


def plan_grain(case: Case) -> Grain:
    """The grain of a case: spheres, size classes, volume and mass."""
    p = case.particles
    shape = grain_shape(p)
    classes = normal_size_classes(p.diameter_m / 2.0, p.size_sd_fraction)
    if p.is_clump:
        smallest = shape.smallest_radius_m
        contact_radius = shape.mean_radius_m
        volume = shape.volume_m3
    else:
        smallest = min(radius for radius, _ in classes)
        contact_radius = p.diameter_m / 2.0
        volume = sum(w * sphere_volume(radius) for radius, w in classes)
    return Grain(
        multisphere=p.is_clump,
        spheres=shape.spheres,
        size_classes=classes,
        volume_m3=volume,
        mass_kg=volume * p.density_kg_m3,
        smallest_radius_m=smallest,
        contact_radius_m=contact_radius,
    )


def rolling_radius_m(grain: Grain) -> float:
    """The radius R_i of a grain's contacts in the rolling-friction conversion
    (`demcal.physics.contact_mechanics.liggghts_rolling_friction`, R* = R_i R_j / (R_i + R_j)): the
    sphere radius, the mean radius of a size distribution's classes, or for a clump
    its spheres' mean radius."""
    return grain.contact_radius_m


def liggghts_rolling_coefficients(case: Case, grain: Grain) -> tuple[float, float]:
    """(pp, pw) as LIGGGHTS' ``coefficientRollingFriction``, from the case's convention
    and its planned grain (`plan_grain`); a wall is a partner of infinite radius."""
    rf, r = case.material.rolling_friction, rolling_radius_m(grain)
    return (
        liggghts_rolling_friction(rf.pp, rf.convention, r, r),
        liggghts_rolling_friction(rf.pw, rf.convention, r, math.inf),
    )


def pp_rolling_in_convention(case: Case, coefficient: float) -> float:
    """A LIGGGHTS particle–particle coefficient in the case's own convention (the
    inverse of `liggghts_rolling_coefficients`, same radius)."""
    r = rolling_radius_m(plan_grain(case))
    convention = case.material.rolling_friction.convention
    return rolling_friction_in_convention(coefficient, convention, r, r)


def wall_rolling_in_convention(case: Case, coefficient: float) -> float:
    """A LIGGGHTS particle–wall coefficient in the case's own convention."""
    r = rolling_radius_m(plan_grain(case))
    convention = case.material.rolling_friction.convention
    return rolling_friction_in_convention(coefficient, convention, r, math.inf)


def liggghts_pp_rolling(case: Case, value: float) -> float:
    """A particle–particle value in the case's convention as LIGGGHTS' coefficient."""
    r = rolling_radius_m(plan_grain(case))
    return liggghts_rolling_friction(value, case.material.rolling_friction.convention, r, r)
