import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from demcal import __version__
from demcal.cli import app
from demcal.run.profile import available_cores

from .conftest import CASES, write
from .heaps import heap_surface, two_wall_heap

runner = CliRunner()


def test_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert __version__ in result.stdout


def test_deck_prints_the_deck_with_overrides():
    result = runner.invoke(
        app, ["deck", str(CASES / "glass_spheres.yaml"), "--set", "material.static_friction.pp=0.9"]
    )
    assert result.exit_code == 0
    assert "coefficientFriction peratomtypepair 2 0.9 0.6 0.6 0.6" in result.stdout
    assert result.stdout.startswith("# demcal flow-box deck")


def _dump_text(grains: np.ndarray) -> str:
    head = (
        "ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ATOMS\n"
        f"{len(grains)}\nITEM: BOX BOUNDS ff ff ff\n-0.3 0.3\n-0.02 0.06\n-0.2 0.4\n"
        "ITEM: ATOMS id type x y z radius \n"
    )
    rows = "".join(
        f"{i + 1} 1 {x:.6g} {y:.6g} {z:.6g} {r:.6g} \n" for i, (x, y, z, r) in enumerate(grains)
    )
    return head + rows


def test_measure_a_dump_in_the_default_frame(tmp_path: Path):
    surface = heap_surface(0.0, 0.08, 30.0, 30.0)
    dump = tmp_path / "heap.dump"
    dump.write_text(_dump_text(two_wall_heap(surface, surface)))
    result = runner.invoke(app, ["measure", str(dump), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert abs(data["beta"] - 30.0) < 0.5
    assert data["reading"]["method"] == "fit"


def test_measure_garbage_dump_is_exit_2(tmp_path: Path):
    dump = write(tmp_path / "bad.dump", "not a dump\n")
    result = runner.invoke(app, ["measure", str(dump)])
    assert result.exit_code == 2
    assert "expected 'ITEM: TIMESTEP'" in result.stderr


def test_run_json_prints_the_result_only(smoke_run):
    out = Path(smoke_run.run_dir).parent
    result = runner.invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["status"] == "ok"
    assert data["beta"] == smoke_run.beta


def test_run_prints_angles(smoke_run):
    out = Path(smoke_run.run_dir).parent
    result = runner.invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(out)])
    assert result.exit_code == 0
    assert "β =" in result.stdout
    assert "status ok" in result.stdout
    assert smoke_run.run_dir in result.stdout.replace("\n", "")


def test_failed_run_exits_1(tmp_path: Path, fake_liggghts):
    fake_liggghts("import sys\nprint('ERROR: fake crash')\nsys.exit(3)\n")
    result = runner.invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "status failed" in result.stdout
    assert "β =" not in result.stdout


def test_measure_plot_draws_the_profiles(tmp_path: Path):
    surface = heap_surface(0.0, 0.08, 30.0, 30.0)
    dump = tmp_path / "heap.dump"
    dump.write_text(_dump_text(two_wall_heap(surface, surface)))
    png = tmp_path / "profile.png"
    result = runner.invoke(app, ["measure", str(dump), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 20_000  # two panels with lines, not an empty canvas
    import matplotlib.image

    pixels = matplotlib.image.imread(png)
    assert pixels.std() > 0.05  # not a uniform image


def test_run_writes_its_profile_picture(smoke_run):
    out = Path(smoke_run.run_dir).parent
    result = runner.invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(out), "--json"])
    data = json.loads(result.stdout)
    assert Path(data["profile_png"]).stat().st_size > 20_000


def test_commands_without_a_case_take_the_reference_case(tmp_path: Path):
    runner = CliRunner()
    given = runner.invoke(app, ["deck", "thesis_spheres"])
    bare = runner.invoke(app, ["deck"])
    assert bare.exit_code == 0 and bare.stdout == given.stdout
    assert bare.stderr.startswith("no case given: the packaged reference case thesis_spheres")
    # `demcal calibrate --target 48.4` starts the reference case (this LIGGGHTS refuses)
    out = tmp_path / "cal"
    done = runner.invoke(app, ["calibrate", "--target", "48.4", "--max-runs", "1",
                               "--out", str(out), "--runs", str(tmp_path / "runs")])  # fmt: skip
    lines = done.stderr.splitlines()
    assert lines[0].startswith("no case given: the packaged reference case thesis_spheres")
    # a log's progress lines carry a time stamp; the plan line names the cores it uses
    stamp, plan = lines[1].split("] ", 1)
    assert stamp.startswith("[") and len(stamp) == len("[HH:MM:SS")
    assert plan.startswith(f"calibrating thesis_spheres to 48.4° (reading chord) in {out}")
    assert f"{available_cores()} at a time" in plan  # --jobs defaults to the cores
    assert "demcal calibrate thesis_spheres --target 48.4" in (out / "calibrated.yaml").read_text()


def test_init_writes_a_case_to_start_from_and_never_overwrites(tmp_path: Path):
    from demcal.case import load_case

    path = tmp_path / "mine.yaml"
    result = runner.invoke(app, ["init", str(path)])
    assert result.exit_code == 0, result.output
    case = load_case(path)  # a valid case, commented
    assert case.name == "mine" and case.measure.method == "chord"  # named by its file
    assert "# How a flank angle is read" in path.read_text()
    path.write_text("name: edited\n")
    again = runner.invoke(app, ["init", str(path)])
    assert again.exit_code == 2 and "never overwrites" in again.stderr
    assert path.read_text() == "name: edited\n"  # the user's file is untouched
    link = tmp_path / "link.yaml"
    link.symlink_to(tmp_path / "elsewhere.yaml")  # a dangling link is not followed either
    assert runner.invoke(app, ["init", str(link)]).exit_code == 2
    assert not (tmp_path / "elsewhere.yaml").exists()
