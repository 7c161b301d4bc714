"""Tiny real LIGGGHTS runs of each kind of deck: clumps, cohesion with a size distribution."""

from pathlib import Path

import pyvista as pv

from demcal.case import load_case
from demcal.dump import read_final_snapshot
from demcal.export import export_run
from demcal.render import render_heap
from demcal.rundir import RunDir
from demcal.runner import run_case

from .conftest import CASES
from .pictures import picture_stats

# Clumps jam in the smoke box's 3 d gates; a 24 d box with a 14 d plate has 5 d gates.
CLUMP_SMOKE = [
    "particles.shape=forma2",
    "particles.count=500",
    "geometry.box_length_d=24",
    "geometry.plate_width_d=14",
]
COHESIVE_SMOKE = [
    "material.cohesion.surface_energy_j_m2.pp=0.15",
    "material.cohesion.surface_energy_j_m2.pw=0.01",
    "particles.size_sd_fraction=0.05",
]


def test_multisphere_clumps_run_and_are_measured(tmp_path: Path):
    result = run_case(load_case(CASES / "smoke.yaml", CLUMP_SMOKE), tmp_path)
    assert result.status == "ok", result.message
    assert result.n_particles == 500 and result.spheres_per_grain == 2
    snapshot = read_final_snapshot(RunDir(result.path).final_dump)
    bodies = snapshot.column("mol")
    assert len(bodies) == 2 * len(set(bodies))  # whole clumps only, none cut by deletion
    assert 0 < result.n_on_plate <= len(set(bodies))
    assert 0.0 < result.beta < 60.0
    picture = picture_stats(render_heap(result.run_dir))  # clumps drawn by body
    assert picture["spread"] > 0.1 and picture["colours"] > 500
    exported = pv.read(export_run(result.run_dir, tmp_path / "vtk")[0])
    assert sorted(set(exported.point_data["body"])) == sorted(set(bodies.astype(int)))


def test_cohesive_polydisperse_spheres_run(tmp_path: Path):
    result = run_case(load_case(CASES / "smoke.yaml", COHESIVE_SMOKE), tmp_path)
    assert result.status == "ok", result.message
    radii = read_final_snapshot(RunDir(result.path).final_dump).column("radius")
    assert radii.min() < 0.005 < radii.max()
    assert 0.0 < result.beta < 60.0


def test_strong_cohesion_ends_with_a_clear_status(tmp_path: Path):
    # γ = 0.20 J/m² arches and sticks to the walls in the thesis
    case = load_case(
        CASES / "smoke.yaml",
        [
            "material.cohesion.surface_energy_j_m2.pp=0.2",
            "material.cohesion.surface_energy_j_m2.pw=0.2",
            "run.max_time_s=4",
        ],
    )
    result = run_case(case, tmp_path)
    assert result.status in ("ok", "not_settled", "failed")
    if result.status != "ok":
        assert result.beta is None and result.message


def test_fixed_end_time_runs_to_its_end(tmp_path: Path):
    case = load_case(CASES / "smoke.yaml", ["run.rest.rule=fixed_time", "run.max_time_s=2.5"])
    result = run_case(case, tmp_path)
    assert result.status == "ok", result.message
    assert "fixed time" in result.message
    assert abs(result.simulated_time_s - 2.5) < 0.06
