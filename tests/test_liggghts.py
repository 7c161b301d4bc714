"""The real LIGGGHTS on cases/smoke.yaml: these runs are what the other tests stand on."""

import json
import math
import shutil
from pathlib import Path

import pytest

from demcal.case import load_case
from demcal.run.profile import Profile
from demcal.run.reuse import reusable_for
from demcal.run.rundir import FINAL_DUMP, RESULT_NAME, RunDir, run_key
from demcal.run.runner import run_case

from .conftest import CASES

pytestmark = pytest.mark.liggghts

REQUIRED_FIELDS = {
    "status", "message", "beta", "beta_left", "beta_right", "beta_left_front",
    "beta_left_back", "beta_right_front", "beta_right_back", "n_particles", "n_on_plate",
    "simulated_time_s", "wall_time_s", "liggghts_wall_s", "time_step_s", "rayleigh_time_s",
    "seed", "run_dir", "final_dump_sha256", "frame", "case", "versions", "heap",
    "schema_version",
}  # fmt: skip


def test_liggghts_is_installed():
    assert shutil.which("liggghts"), "run `make setup`: the tests need the real LIGGGHTS"


def test_smoke_run_is_ok_with_a_heap(smoke_run):
    result = smoke_run
    assert result.status == "ok", result.message
    assert result.n_particles == 400
    assert 20 < result.n_on_plate < 400
    for key in ("beta_left_front", "beta_left_back", "beta_right_front", "beta_right_back"):
        assert 0.0 < getattr(result, key) < 60.0, (key, getattr(result, key))
    assert 3.0 < result.beta < 45.0
    assert result.beta == pytest.approx((result.beta_left + result.beta_right) / 2)
    assert result.simulated_time_s < load_case(CASES / "smoke.yaml").run.max_time_s
    assert result.versions.liggghts == "LIGGGHTS-PUBLIC 3.8.0"
    assert result.rolling_friction.convention == "length_m"


def test_result_json_is_complete_on_disk(smoke_run):
    run_dir = Path(smoke_run.run_dir)
    stored = json.loads((run_dir / RESULT_NAME).read_text())
    assert set(stored) >= REQUIRED_FIELDS
    assert (run_dir / FINAL_DUMP).stat().st_size > 0
    frame = stored["frame"]
    assert (frame["plate_x_min"], frame["plate_x_max"], frame["plate_z"]) == (-0.09, 0.09, 0.0)
    assert (frame["y_front"], frame["y_back"]) == (0.0, pytest.approx(0.04))
    # the measured heap travels in the result: both walls' profiles and flank fits
    assert set(stored["heap"]["profiles"]) == {"front", "back"}
    assert stored["heap"]["beta"] == stored["beta"]
    assert stored["time_step_s"] == pytest.approx(0.5 * stored["rayleigh_time_s"])
    assert (run_dir / "log.liggghts").is_file()


def test_finished_run_is_reused(smoke_run):
    out = Path(smoke_run.run_dir).parent
    again = run_case(load_case(CASES / "smoke.yaml"), out)
    assert again.cached is True
    # a finished run needs no LIGGGHTS: reused even where the binary is missing
    elsewhere = run_case(load_case(CASES / "smoke.yaml"), out, Profile(("no-such-liggghts",)))
    assert elsewhere.cached is True and elsewhere.beta == smoke_run.beta
    assert again.beta == smoke_run.beta
    assert again.run_dir == smoke_run.run_dir


def test_another_seed_is_another_run_directory(smoke_run):
    from demcal.scene.deck import render_run
    from demcal.scene.plan import plan_scene

    other = load_case(CASES / "smoke.yaml", ["run.seed=2"])
    assert run_key(render_run(plan_scene(other)))[:12] != Path(smoke_run.run_dir).name


def test_edited_deck_is_not_reused(smoke_run, tmp_path: Path):
    copy = tmp_path / Path(smoke_run.run_dir).name
    shutil.copytree(smoke_run.run_dir, copy)
    key = smoke_run.run_key
    assert RunDir(copy).cached(key)[0] is not None
    deck = copy / "in.flowbox"
    deck.write_text(deck.read_text().replace("timestep", "timestep ", 1))
    assert RunDir(copy).cached(key)[0] is None


def test_time_step_of_five_rayleigh_times_is_unstable(tmp_path: Path):
    case = load_case(
        CASES / "smoke.yaml", ["run.time_step_fraction=5", "run.unsafe_time_step=true"]
    )
    result = run_case(case, tmp_path)
    assert result.status == "unstable", result.message
    assert "Rayleigh" in result.message
    assert result.beta is None


def test_too_short_a_run_is_not_settled(tmp_path: Path):
    case = load_case(CASES / "smoke.yaml", ["run.max_time_s=1.4"])
    result = run_case(case, tmp_path)
    assert result.status == "not_settled", result.message
    assert result.beta is None
    assert math.isclose(result.simulated_time_s, 1.4, abs_tol=0.06)
    # the run went to its end, so the same deck and seed would fail the same way: the
    # cache reuses the failure, as it judged it, instead of running LIGGGHTS again
    assert result.reproducible and result.final_dump_sha256
    again = run_case(case, tmp_path)
    assert again.cached and again.status == "not_settled"
    assert again.message == result.message
    # asked for in another reading, the same deck's failure is not reused (run_case runs
    # it again): a failure answers only the reading it was judged in (demcal.run.reuse)
    chord = load_case(CASES / "smoke.yaml", ["run.max_time_s=1.4", "measure.method=chord"])
    assert reusable_for(result, case) and not reusable_for(result, chord)


def test_two_mpi_ranks(tmp_path: Path):
    result = run_case(load_case(CASES / "smoke.yaml", ["mpi_ranks=2"]), tmp_path)
    assert result.status == "ok", result.message
    assert "processors      2 1 1" in (Path(result.run_dir) / "in.flowbox").read_text()
    assert 3.0 < result.beta < 45.0


def test_the_settled_beds_dump_changes_nothing_of_the_run(smoke_run, tmp_path: Path):
    """Every deck writes the settled bed before the gates open; the same deck without that
    line ends in the same final state, byte for byte (a dump moves no grain)."""
    import subprocess

    from demcal.run.rundir import SETTLED_DUMP

    run = Path(smoke_run.run_dir)
    without = tmp_path / "without"
    shutil.copytree(run / "meshes", without / "meshes")
    (without / "dump").mkdir()
    deck = (run / "in.flowbox").read_text()
    assert "dump/settled.dump" in deck and (run / SETTLED_DUMP).stat().st_size > 0
    (without / "in.flowbox").write_text(
        "".join(line for line in deck.splitlines(True) if "settled.dump" not in line)
    )
    subprocess.run(["liggghts", "-in", "in.flowbox"], cwd=without, check=True, capture_output=True)
    assert (without / FINAL_DUMP).read_bytes() == (run / FINAL_DUMP).read_bytes()
    assert smoke_run.bed is not None and 0.3 < smoke_run.bed.bed_porosity < 0.6
