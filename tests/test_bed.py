"""The bed's and the heap's bulk density and porosity, and the retained mass
(demcal.measure.bed), on packings of known porosity."""

import math

import numpy as np
import pytest

from demcal.measure.bed import (
    Container,
    Grains,
    grain_masses,
    measure_bed,
    sampling_stderr,
    solid_fraction,
)
from demcal.measure.repose import Frame

D = 0.010
RHO = 2500.0
SIMPLE_CUBIC = math.pi / 6  # solid fraction of a simple cubic packing of spheres
BOX = Container(Frame.reference(), x_min=-0.20, x_max=0.20, diameter_m=D)


def cubic(x_from: float, x_to: float, layers: int) -> Grains:
    """Spheres of diameter D on a simple cubic lattice filling x × the box's thickness."""
    xs = np.arange(x_from + D / 2, x_to, D)
    ys = np.arange(BOX.frame.y_front + D / 2, BOX.frame.y_back, D)
    zs = BOX.frame.plate_z + D / 2 + D * np.arange(layers)
    x, y, z = (a.ravel() for a in np.meshgrid(xs, ys, zs, indexing="ij"))
    return Grains(x, y, z, np.full(x.size, D / 2))


def test_solid_fraction_of_a_simple_cubic_packing():
    bed = cubic(BOX.x_min, BOX.x_max, 12)
    phi = solid_fraction(bed, (-0.1, 0.1, 0.01, 0.03, 0.01, 0.11))
    assert phi == pytest.approx(SIMPLE_CUBIC, abs=0.004)  # 200 000 points: se 0.0011


def test_the_sampling_error_of_a_solid_fraction_is_the_binomial_one():
    # the spread of one packing's reading over sampling seeds, at 5 000 points, against
    # √(φ(1 − φ)/N): a χ² test on 40 readings (sd within 30 % at about 99 %)
    bed = cubic(BOX.x_min, BOX.x_max, 12)
    region = (-0.1, 0.1, 0.01, 0.03, 0.01, 0.11)
    readings = [solid_fraction(bed, region, points=5_000, seed=s) for s in range(40)]
    expected = sampling_stderr(SIMPLE_CUBIC, 5_000)
    assert float(np.std(readings, ddof=1)) == pytest.approx(expected, rel=0.3)
    assert float(np.mean(readings)) == pytest.approx(SIMPLE_CUBIC, abs=3 * expected / 40**0.5)
    # and the default's, which the validation page states against the seed scatter
    assert sampling_stderr(SIMPLE_CUBIC) == pytest.approx(0.00112, abs=1e-5)


def test_bed_and_heap_of_known_porosity():
    settled = cubic(BOX.x_min, BOX.x_max, 12)  # 40 × 4 × 12 = 1920 spheres
    # the heap: a block over the plate's middle 20 d, 6 layers high, and 40 grains
    # that fell below the plate
    heap = cubic(-0.10, 0.10, 6)
    below = Grains(np.full(40, 0.17), np.full(40, 0.02), np.full(40, -0.05), np.full(40, D / 2))
    final = Grains(
        *(np.concatenate((getattr(heap, k), getattr(below, k))) for k in ("x", "y", "z", "radius"))
    )
    numbers = measure_bed(settled, final, BOX, math.pi / 6 * D**3, RHO)
    sphere_mass = RHO * math.pi / 6 * D**3
    assert numbers.total_grains == 1920
    assert numbers.retained_grains == 20 * 4 * 6
    assert numbers.retained_mass_kg == pytest.approx(480 * sphere_mass)
    assert numbers.retained_fraction == pytest.approx(480 / 1920)
    # the surface is the spheres' envelope: a column between two tops lies 0.13 r low
    assert numbers.bed_height_m == pytest.approx(12 * D, rel=0.01)
    assert numbers.bed_porosity == pytest.approx(1 - SIMPLE_CUBIC, abs=0.004)
    assert numbers.bed_bulk_density_kg_m3 == pytest.approx(RHO * SIMPLE_CUBIC, rel=0.01)
    assert numbers.bed_porosity_whole == pytest.approx(1 - SIMPLE_CUBIC, abs=0.005)
    # the heap's volume: 20 d of the plate 6 d high, the rest of the plate bare
    assert numbers.heap_volume_m3 == pytest.approx(0.20 * 0.04 * 0.06, rel=0.02)
    assert numbers.heap_bulk_density_kg_m3 == pytest.approx(RHO * SIMPLE_CUBIC, rel=0.02)
    assert numbers.heap_porosity == pytest.approx(1 - SIMPLE_CUBIC, abs=0.01)
    # the region is stated: 3 d from the ends, 1 d from the walls, base and surface
    assert numbers.bed_region_m == pytest.approx((-0.17, 0.17, 0.01, 0.03, 0.01, 0.11), abs=1e-3)


def test_a_looser_bed_reads_a_higher_porosity():
    dense = cubic(BOX.x_min, BOX.x_max, 12)
    # every fourth column along x removed: a quarter of every whole-cell region
    keep = np.round((dense.x - BOX.x_min - D / 2) / D) % 4 != 0
    loose = Grains(dense.x[keep], dense.y[keep], dense.z[keep], dense.radius[keep])
    region = (-0.1, 0.1, 0.01, 0.03, 0.01, 0.11)
    assert solid_fraction(loose, region) == pytest.approx(
        0.75 * solid_fraction(dense, region), abs=0.01
    )


def test_a_clump_counts_once_and_carries_its_own_mass():
    # two clumps of two overlapping spheres; the union's volume is given, not the sum
    grains = Grains(
        np.array([0.0, 0.003, 0.05, 0.053]),
        np.full(4, 0.02),
        np.full(4, 0.01),
        np.full(4, 0.003),
        body=np.array([7, 7, 9, 9]),
    )
    union = 1.9085e-7
    masses = grain_masses(grains, union, RHO)
    assert masses.sum() == pytest.approx(2 * union * RHO)
    assert grains.count(np.array([True, True, True, False])) == 2
