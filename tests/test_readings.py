"""The readings a thesis number may need (docs/validation.md, 'Which reading'), each on
synthetic heaps of known geometry: a peaked heap, a flat-topped one, unequal flanks."""

import math

import pytest

from demcal.measure.repose import Reading, measure_heap

from .heaps import FRAME, heap_surface, two_wall_heap

HALF_PLATE_M = (FRAME.plate_x_max - FRAME.plate_x_min) / 2


def read(grains, method, band=(0.15, 0.85)):
    x, y, z, r = grains.T
    return measure_heap(x, y, z, r, FRAME, Reading(method=method, band=band))


def wall_angles(result) -> list[float]:
    return [
        math.degrees(math.atan(p.heap_height_m / HALF_PLATE_M)) for p in result.profiles.values()
    ]


def test_half_plate_chord_is_the_height_over_half_the_plate():
    surface = heap_surface(0.0, 0.08, 28.0, 28.0)
    result = read(two_wall_heap(surface, surface), "half_plate")
    front, back = wall_angles(result)
    assert result.beta_left_front == result.beta_right_front == pytest.approx(front, abs=1e-12)
    assert result.beta == pytest.approx((front + back) / 2, abs=1e-12)
    assert result.beta == pytest.approx(math.degrees(math.atan(0.08 / 0.15)), abs=0.6)


def test_half_plate_chord_gives_both_flanks_of_a_wall_one_angle():
    # unequal flanks (35° / 24°, crest off centre): the fit tells them apart, the
    # half-plate chord cannot: the thesis's unequal β_E and β_D are not from it
    surface = heap_surface(0.04, 0.09, 35.0, 24.0)
    grains = two_wall_heap(surface, surface, seed=1)
    half = read(grains, "half_plate")
    assert half.beta_left_front == half.beta_right_front
    assert half.beta_left_back == half.beta_right_back
    fit = read(grains, "fit")
    assert fit.beta_left - fit.beta_right == pytest.approx(11.0, abs=1.0)


def test_half_plate_chord_is_bounded_by_the_heap_height_and_misses_a_flat_top():
    # a steep heap with a flat top (flanks 55° / 50°, 0.10 m high): the flanks' fit
    # reads their slope, the half-plate chord only atan(0.10 / 0.15) = 33.7°
    surface = heap_surface(0.0, 0.17, 55.0, 50.0, flat_top=0.10)
    grains = two_wall_heap(surface, surface, seed=3)
    assert read(grains, "fit").beta == pytest.approx(52.5, abs=0.6)
    half = read(grains, "half_plate").beta
    assert half == pytest.approx(math.degrees(math.atan(0.10 / HALF_PLATE_M)), abs=0.6)
    # the chord (crest edge to plate end) runs over the flank only, so it reads steeper
    assert read(grains, "chord").beta > half + 10


def test_upper_flank_fit_reads_a_flank_that_steepens_towards_its_crest():
    # a flank of two slopes: 20° over its lower part, 40° over its upper part
    def surface(x):
        lower = heap_surface(0.0, 0.15 * math.tan(math.radians(20.0)), 20.0, 20.0)(x)
        kink = 0.15 * math.tan(math.radians(20.0)) * 0.5
        return lower + (lower > kink) * (lower - kink) * (
            math.tan(math.radians(40.0)) / math.tan(math.radians(20.0)) - 1
        )

    grains = two_wall_heap(surface, surface, seed=7)
    upper = read(grains, "fit", band=(0.5, 0.9)).beta
    whole = read(grains, "fit").beta
    assert upper == pytest.approx(40.0, abs=1.5)
    assert whole < upper - 5
