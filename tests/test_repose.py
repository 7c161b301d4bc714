import csv
import math

import numpy as np
import pytest

from demcal.core.errors import MeasureError
from demcal.measure.flanks import free_surface_profile
from demcal.measure.repose import Reading, four_sided_mean, measure_heap

from .conftest import REFERENCE
from .heaps import FRAME, R, heap_surface, two_wall_heap

TOLERANCE_DEG = 0.5


def measure(grains: np.ndarray, reading: Reading | None = None):
    x, y, z, r = grains.T
    return measure_heap(x, y, z, r, FRAME, reading)


def assert_flanks(result, left_front, left_back, right_front, right_back):
    assert result.beta_left_front == pytest.approx(left_front, abs=TOLERANCE_DEG)
    assert result.beta_left_back == pytest.approx(left_back, abs=TOLERANCE_DEG)
    assert result.beta_right_front == pytest.approx(right_front, abs=TOLERANCE_DEG)
    assert result.beta_right_back == pytest.approx(right_back, abs=TOLERANCE_DEG)


def test_symmetric_heap():
    surface = heap_surface(0.0, 0.08, 28.0, 28.0)
    result = measure(two_wall_heap(surface, surface))
    assert_flanks(result, 28.0, 28.0, 28.0, 28.0)
    assert result.beta == pytest.approx(28.0, abs=TOLERANCE_DEG)


def test_off_centre_crest_with_different_flanks():
    surface = heap_surface(0.04, 0.09, 35.0, 24.0)
    result = measure(two_wall_heap(surface, surface, seed=1))
    assert_flanks(result, 35.0, 35.0, 24.0, 24.0)
    front = result.profiles["front"]
    assert front.crest_from_m > 0.0  # the crest was found right of centre


def test_four_different_angles_and_their_means():
    front = heap_surface(-0.01, 0.08, 30.0, 40.0)
    back = heap_surface(0.02, 0.085, 36.0, 26.0)
    result = measure(two_wall_heap(front, back, seed=2))
    assert_flanks(result, 30.0, 36.0, 40.0, 26.0)
    assert result.beta_left == pytest.approx(33.0, abs=TOLERANCE_DEG)
    assert result.beta_right == pytest.approx(33.0, abs=TOLERANCE_DEG)


def test_steep_heap_with_flat_top():
    surface = heap_surface(0.0, 0.17, 55.0, 50.0, flat_top=0.10)
    result = measure(two_wall_heap(surface, surface, seed=3))
    assert_flanks(result, 55.0, 55.0, 50.0, 50.0)


def test_shoulder_at_plate_edges_is_left_out():
    # LIGGGHTS heaps keep a shoulder a grain or two high along the plate ends.
    surface = heap_surface(0.0, 0.08, 30.0, 30.0, shoulder=0.011)
    result = measure(two_wall_heap(surface, surface, seed=4))
    assert_flanks(result, 30.0, 30.0, 30.0, 30.0)


def test_spilled_and_stray_grains_do_not_move_the_angle():
    surface = heap_surface(0.0, 0.07, 27.0, 31.0)
    grains = two_wall_heap(surface, surface, seed=5)
    spilled = np.array(
        [[x, 0.005, -0.02 - 0.01 * k, R] for k in range(5) for x in (-0.18, -0.16, 0.16, 0.19)]
        + [[0.0, 0.005, -0.004, R], [0.1, 0.035, -0.03, R]]
    )
    stray = np.array([[-0.145, 0.005, R, R], [0.146, 0.035, R, R], [0.14, 0.005, R, R]])
    result = measure(np.vstack([grains, spilled, stray]))
    assert_flanks(result, 27.0, 27.0, 31.0, 31.0)
    assert result.n_on_plate == len(grains) + len(stray)


def test_grains_away_from_the_walls_are_not_the_wall_profile():
    wall = heap_surface(0.0, 0.08, 30.0, 30.0)
    middle = heap_surface(0.0, 0.12, 45.0, 45.0)
    result = measure(two_wall_heap(wall, wall, seed=6, middle=middle))
    assert_flanks(result, 30.0, 30.0, 30.0, 30.0)


def test_chord_reading_of_a_heap_reaching_the_plate_edges():
    # Toe at the plate edge: the chord (height over crest-to-edge run) is the slope.
    height = 0.15 * math.tan(math.radians(30.0))
    surface = heap_surface(0.0, height, 30.0, 30.0)
    result = measure(two_wall_heap(surface, surface), Reading(method="chord"))
    # The chord's crest spans the bins within a radius of the top: a grain's width of
    # run is lost, so the chord reads about a degree steep on a 15 d flank.
    assert result.beta == pytest.approx(30.0, abs=1.5)
    assert result.reading.method == "chord"


def test_fit_quality_is_reported():
    surface = heap_surface(0.0, 0.08, 28.0, 28.0)
    flank = measure(two_wall_heap(surface, surface)).profiles["front"].left
    assert flank.r_squared > 0.98
    assert 0 < flank.stderr_deg < 0.5
    assert flank.n_points >= 10


def test_no_heap_is_an_error():
    flat = heap_surface(0.0, 0.0, 0.0, 0.0, shoulder=0.01)
    with pytest.raises(MeasureError, match="no heap"):
        measure(two_wall_heap(flat, flat))
    with pytest.raises(MeasureError, match="no grains on the plate"):
        measure(np.array([[0.17, 0.01, -0.05, R]]))


def test_a_bed_that_did_not_flow_is_no_heap():
    # Very high rolling friction can leave the bed standing as a block over the plate's
    # ends, with rounded shoulders: those shoulders are no angle of repose.
    block = heap_surface(0.0, 0.24, 60.0, 60.0, flat_top=0.22, shoulder=0.16)
    with pytest.raises(MeasureError, match="did not flow off"):
        measure(two_wall_heap(block, block, seed=6))
    # the same pile that flowed off down to the usual grain-high shoulder is measured
    heap = heap_surface(0.0, 0.24, 60.0, 60.0, flat_top=0.22, shoulder=0.011)
    assert_flanks(measure(two_wall_heap(heap, heap, seed=6)), 60.0, 60.0, 60.0, 60.0)
    # a pile a few grains high keeps a shoulder of half its height: still a heap
    low = heap_surface(0.0, 0.025, 12.0, 12.0, shoulder=0.013)
    assert measure(two_wall_heap(low, low, seed=6)).beta > 0.0


def _table_2_1() -> list[dict[str, str]]:
    with open(REFERENCE / "four_sided_examples.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize("row", _table_2_1())
def test_four_sided_mean_reproduces_thesis_table_2_1(row):
    # four_sided_examples.csv rows 1–2 (Santos 2013, Table 2.1).
    left, right, beta = four_sided_mean(
        float(row["beta_left_front"]),
        float(row["beta_left_back"]),
        float(row["beta_right_front"]),
        float(row["beta_right_back"]),
    )
    assert beta == pytest.approx(float(row["beta"]), abs=0.005)
    assert (left + right) / 2 == pytest.approx(beta)


def test_free_surface_is_the_envelope_of_the_silhouettes():
    x = np.array([0.0, 0.01])
    z = np.array([0.005, 0.02])
    r = np.array([0.005, 0.005])
    h = free_surface_profile(x, z, r, np.array([0.0, 0.004, 0.01, 0.05]))
    assert h[0] == pytest.approx(0.01)
    assert h[2] == pytest.approx(0.025)
    assert h[1] == pytest.approx(0.005 + np.sqrt(0.005**2 - 0.004**2))  # grain 2 is out of reach
    assert h[3] == -np.inf
