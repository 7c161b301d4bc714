"""Tiny real LIGGGHTS runs of each kind of deck: clumps, cohesion with a size distribution."""

import json
import subprocess
from pathlib import Path

import pytest
import pyvista as pv
import yaml
from typer.testing import CliRunner

from demcal.case import load_case
from demcal.cli import app
from demcal.measure.dump import read_final_snapshot
from demcal.report.export import export_run
from demcal.report.render import render_heap
from demcal.run.rundir import RunDir
from demcal.run.runner import run_case

from .conftest import CASES
from .pictures import picture_stats

pytestmark = pytest.mark.liggghts


def write_case(path: Path, overrides: list[str]) -> Path:
    """The smoke case with ``overrides`` as a case file of its own."""
    case = load_case(CASES / "smoke.yaml", overrides)
    path.write_text(yaml.safe_dump(case.model_dump(mode="json", exclude_defaults=True)))
    return path


# Clumps jam in the smoke box's 3 d gates; a 24 d box with a 14 d plate has 5 d gates.
# Forma 2 clumps on the smoke scene (its 18 d plate: a shorter one leaves flanks too
# short to fit at some seeds)
CLUMP_SMOKE = ["particles.shape=forma2", "particles.count=500"]
COHESIVE_SMOKE = [
    "material.cohesion.surface_energy_j_m2.pp=0.15",
    "material.cohesion.surface_energy_j_m2.pw=0.01",
    "particles.size_sd_fraction=0.05",
]


def test_multisphere_clumps_run_on_two_mpi_ranks_and_are_measured(tmp_path: Path):
    # one clump run serves both: a clump that straddles the two subdomains stays whole
    # (LIGGGHTS would stop at a lost atom, thermo_modify lost error; deletion takes
    # whole clumps), and the clumps are measured, drawn and exported as grains
    result = run_case(load_case(CASES / "smoke.yaml", [*CLUMP_SMOKE, "mpi_ranks=2"]), tmp_path)
    assert "processors      2 1 1" in (Path(result.run_dir) / "in.flowbox").read_text()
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
    # `demcal measure` of the same dump counts grains on the plate (clumps), not spheres
    dump = str(RunDir(result.path).final_dump)
    case_file = write_case(tmp_path / "c.yaml", [*CLUMP_SMOKE, "mpi_ranks=2"])
    measured = CliRunner().invoke(app, ["measure", dump, "--case", str(case_file), "--json"])
    assert measured.exit_code == 0, measured.output
    assert json.loads(measured.stdout)["n_on_plate"] == result.n_on_plate
    bare = CliRunner().invoke(app, ["measure", dump, "--json"])
    assert bare.exit_code == 0, bare.output  # no case: the body ids still tell the clumps
    assert json.loads(bare.stdout)["n_on_plate"] <= len(set(bodies))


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


# A short fixed-time run is enough to show LIGGGHTS takes a rolling model's deck and
# what it does to the heap.
SHORT_RUN = ["run.rest.rule=fixed_time", "run.max_time_s=1.8"]
DAMPED = [
    "material.rolling_friction.viscous_damping.pp=0.3",
    "material.rolling_friction.viscous_damping.pw=0.3",
]


def _short_run(model: str, extra: list[str], out: Path):
    case = load_case(CASES / "smoke.yaml", [*SHORT_RUN, f"material.rolling_friction.model={model}",
                                            *extra])  # fmt: skip
    result = run_case(case, out)
    assert result.status == "ok", result.message
    return result


def test_each_rolling_model_runs_in_liggghts(tmp_path: Path):
    runs = {
        "cdt": _short_run("cdt", [], tmp_path),
        "epsd": _short_run("epsd", DAMPED, tmp_path),
        "epsd3": _short_run("epsd3", DAMPED, tmp_path),
    }
    for model, result in runs.items():
        deck = (result.path / "in.flowbox").read_text()
        assert (
            f"pair_style      gran model hertz tangential history rolling_friction {model}\n"
            in deck
        )
        assert result.rolling_friction.model == model
        assert result.n_on_plate > 0 and result.beta is not None and 0.0 < result.beta < 60.0
    # epsd3 at its default stiffness prefactor (2.25) is epsd: LIGGGHTS read rollingStiffness
    epsd, epsd3 = runs["epsd"], runs["epsd3"]
    assert "rollingStiffness scalar 2.25" in (epsd3.path / "in.flowbox").read_text()
    assert (epsd3.beta, epsd3.n_on_plate) == (epsd.beta, epsd.n_on_plate)
    assert runs["cdt"].beta != epsd.beta


PLAIN_DECK = """atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          domain block -0.05 0.05 -0.05 0.05 0.0 0.1 units box
create_box      2 domain
neighbor        0.002 bin
neigh_modify    delay 0
{material}
timestep        1e-5
fix             gravity all gravity 9.81 vector 0.0 0.0 -1.0
fix             floor all wall/gran {wall} primitive type 2 zplane 0.0
create_atoms    1 single 0.0 0.0 0.02
create_atoms    1 single 0.001 0.0 0.04
set             atom * diameter 0.01 density 2500
fix             integrate all nve/sphere
thermo          500
run             3000
"""


def test_a_material_card_pastes_into_a_plain_deck(tmp_path: Path):
    from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
    from tests.fake_calibration import fake_run

    # the calibration machinery writes the card (its measurements stand in: the card is
    # made from the case); LIGGGHTS must take the card's lines in a deck of one's own
    case = load_case("thesis_spheres", ["material.rolling_friction.model=epsd3",
                                        *DAMPED])  # fmt: skip
    out = tmp_path / "cal"
    calibrate(CalibrationRequest(case, 30.0, out_dir=out, runs_dir=tmp_path / "runs"),
              run_point=fake_run)  # fmt: skip
    card = (out / "material.liggghts").read_text()
    wall_line = next(line for line in card.splitlines() if "wall/gran " in line)
    wall = wall_line.split("wall/gran ")[1].removesuffix(" ...")
    assert wall == "model hertz tangential history rolling_friction epsd3"
    deck = tmp_path / "in.plain"
    deck.write_text(PLAIN_DECK.format(material=card, wall=wall))
    done = subprocess.run(["liggghts", "-in", deck.name], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stdout[-2000:]
    assert "ERROR" not in done.stdout and "Loop time" in done.stdout
    assert "coefficientRollingViscousDamping" in card and "rollingStiffness" in card
