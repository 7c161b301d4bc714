import csv
import json
import math

import pytest
from typer.testing import CliRunner

from demcal.cli import app
from demcal.physics.shapes import (
    SHAPES,
    Sphere,
    bounding_diameter,
    clump_geometry,
    lens_volume,
    sphericity,
)

from .conftest import REFERENCE


def reference() -> dict[str, dict[str, str]]:
    with open(REFERENCE / "shapes.csv", newline="") as handle:
        return {row["shape"]: row for row in csv.DictReader(handle)}


def test_one_sphere_is_exact():
    g = clump_geometry([Sphere(0, 0, 0, 0.005)])
    assert g.method == "exact"
    assert g.volume_m3 == pytest.approx(4 / 3 * math.pi * 0.005**3, rel=1e-12)
    assert g.surface_m2 == pytest.approx(4 * math.pi * 0.005**2, rel=1e-12)
    assert g.sphericity == pytest.approx(1.0)


def test_two_overlapping_spheres_match_the_analytic_lens():
    # Equal spheres R at distance d: lens π (4R + d)(2R − d)² / 12; each buried cap 2πR(R − d/2).
    r, d = 0.003, 0.003
    g = clump_geometry([Sphere(0, 0, 0, r), Sphere(d, 0, 0, r)])
    assert g.method == "exact"
    lens = math.pi * (4 * r + d) * (2 * r - d) ** 2 / 12
    assert lens_volume(r, r, d) == pytest.approx(lens)
    assert g.volume_m3 == pytest.approx(2 * 4 / 3 * math.pi * r**3 - lens, rel=1e-12)
    assert g.surface_m2 == pytest.approx(2 * 4 * math.pi * r**2 - 2 * 2 * math.pi * r * (r - d / 2))


def test_unequal_lens_and_limits():
    assert lens_volume(0.002, 0.003, 0.006) == 0.0
    assert lens_volume(0.001, 0.003, 0.001) == pytest.approx(4 / 3 * math.pi * 0.001**3)
    # unequal spheres: the same lens from either side
    assert lens_volume(0.002, 0.003, 0.004) == pytest.approx(lens_volume(0.003, 0.002, 0.004))


def test_monte_carlo_agrees_with_exact_within_its_error():
    # Three spheres in a row overlapping pairwise with a triple region force Monte Carlo;
    # compare with two-sphere exact values by making the third sphere tiny and buried.
    pair = [Sphere(0, 0, 0, 0.003), Sphere(0.003, 0, 0, 0.003)]
    exact = clump_geometry(pair)
    buried = Sphere(0.0015, 0, 0, 0.0005)  # inside both: changes neither volume nor surface
    mc = clump_geometry([*pair, buried], samples=600_000, seed=3)
    assert mc.method == "monte_carlo"
    assert abs(mc.volume_m3 - exact.volume_m3) <= 4 * mc.volume_stderr_m3
    assert abs(mc.surface_m2 - exact.surface_m2) <= 4 * mc.surface_stderr_m2 + 1e-12
    assert mc.volume_stderr_m3 / mc.volume_m3 < 0.005


@pytest.mark.parametrize("name", ["forma1", "forma2", "forma3", "forma4"])
def test_library_reproduces_thesis_shapes_within_2_percent(name):
    row = reference()[name]  # shapes.csv, one row per shape
    shape = SHAPES[name]
    g = shape.geometry()
    assert shape.n_spheres == int(row["n_spheres"])
    assert g.volume_m3 * 1e9 == pytest.approx(float(row["volume_mm3"]), rel=0.02)
    assert g.surface_m2 * 1e6 == pytest.approx(float(row["surface_mm2"]), rel=0.02)
    assert g.sphericity == pytest.approx(float(row["sphericity"]), abs=0.01)


def test_forma2_is_exact_and_inscribed():
    g = SHAPES["forma2"].geometry()
    assert g.volume_m3 * 1e9 == pytest.approx(190.85, abs=0.01)
    assert g.surface_m2 * 1e6 == pytest.approx(54 * math.pi, rel=1e-9)
    assert bounding_diameter(list(SHAPES["forma2"].spheres)) == pytest.approx(0.009)


def test_envelopes_are_about_10_mm():
    for name in ("forma1", "forma2", "forma3"):
        assert bounding_diameter(list(SHAPES[name].spheres)) <= 0.010 + 1e-12
    # the documented exceptions: Forma 4 is 1.2 % wider, the equal-sphere one 2.4 %
    assert bounding_diameter(list(SHAPES["forma4"].spheres)) == pytest.approx(0.01012, abs=5e-5)
    assert bounding_diameter(list(SHAPES["forma4_equal"].spheres)) == pytest.approx(
        0.01024, abs=5e-5
    )


@pytest.mark.parametrize("name", ["forma4", "forma4_equal"])
def test_both_forma4_keep_the_thesis_volume_surface_and_sphericity_within_1_percent(name):
    row = reference()["forma4"]
    g = SHAPES[name].geometry()
    assert g.volume_m3 * 1e9 == pytest.approx(float(row["volume_mm3"]), rel=0.01)
    assert g.surface_m2 * 1e6 == pytest.approx(float(row["surface_mm2"]), rel=0.01)
    assert g.sphericity == pytest.approx(float(row["sphericity"]), rel=0.01)


def test_forma4_has_the_thesis_smallest_sphere_and_its_rayleigh_time():
    # the thesis's Rayleigh times (Appendix A) scale with the smallest radius: Forma 2
    # and 3 have 3 mm spheres at 5.59e-5 s, so Forma 4's 3.72e-5 s is a 2.0 mm sphere
    rows = reference()
    implied = (
        3.0e-3 * float(rows["forma4"]["rayleigh_time_s"]) / float(rows["forma2"]["rayleigh_time_s"])
    )
    assert SHAPES["forma4"].smallest_radius_m == pytest.approx(2.0e-3, abs=0.1e-3)
    assert SHAPES["forma4"].smallest_radius_m == pytest.approx(implied, abs=0.1e-3)
    assert SHAPES["forma4_equal"].smallest_radius_m == pytest.approx(2.556e-3)


def test_sphericity_of_a_cube_like_volume():
    # a cube of side 1 has ψ = π^(1/3) 6^(2/3) / 6 ≈ 0.806
    assert sphericity(1.0, 6.0) == pytest.approx(0.806, abs=1e-3)


def test_shapes_command_json():
    result = CliRunner().invoke(app, ["shapes", "--json"])
    assert result.exit_code == 0
    rows = {row["shape"]: row for row in json.loads(result.stdout)}
    assert set(rows) == {"forma1", "forma2", "forma3", "forma4", "forma4_equal"}
    assert rows["forma3"]["n_spheres"] == 3
    assert {"volume_mm3", "surface_mm2", "sphericity"} <= set(rows["forma4"])
