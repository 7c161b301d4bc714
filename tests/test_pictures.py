"""Heap pictures (pyvista, off-screen), VTK export and the HTML report, on real runs."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from typer.testing import CliRunner

from demcal.cli import app
from demcal.core.errors import DemcalError
from demcal.measure.dump import read_dump, read_final_snapshot
from demcal.report.export import export_run
from demcal.report.html import write_report
from demcal.report.render import render_heap
from demcal.run.rundir import RunDir, load_run
from demcal.scene.plan import plan_scene

from .conftest import CASES
from .pictures import BACK_BLUE, FRONT_RED, Page, count_near, picture_stats


def test_the_heap_picture_of_a_smoke_run(smoke_run, tmp_path: Path):
    path = render_heap(smoke_run.run_dir, tmp_path / "heap.png")
    stats = picture_stats(path)
    assert stats["bytes"] > 20_000 and stats["width"] == 1600
    assert stats["spread"] > 0.1 and stats["colours"] > 500  # not blank, not one colour
    # both walls' flank lines are drawn
    assert count_near(path, FRONT_RED) > 500 and count_near(path, BACK_BLUE) > 500


def test_a_picture_needs_a_run_directory(tmp_path: Path):
    with pytest.raises(DemcalError, match="not a run directory"):
        render_heap(tmp_path)
    result = CliRunner().invoke(app, ["render", str(tmp_path)])
    assert result.exit_code == 2 and "not a run directory" in result.stderr


def test_export_writes_what_paraview_reads(smoke_run, tmp_path: Path):
    paths = export_run(smoke_run.run_dir, tmp_path / "vtk")
    final = pv.read(tmp_path / "vtk" / "grains_final.vtp")
    snapshot = read_final_snapshot(RunDir(smoke_run.path).final_dump)
    assert final.n_points == len(snapshot.atoms) > 0
    np.testing.assert_allclose(final.points[:, 2], snapshot.column("z"), rtol=1e-6)
    np.testing.assert_allclose(final.point_data["radius"], snapshot.column("radius"))
    assert final.point_data["velocity"].shape == (final.n_points, 3)
    np.testing.assert_allclose(final.point_data["velocity"][:, 0], snapshot.column("vx"))
    np.testing.assert_array_equal(final.point_data["body"], snapshot.column("id"))
    case = load_run(smoke_run.run_dir).case
    box = plan_scene(case).box
    plate = pv.read(tmp_path / "vtk" / "box" / "plate.vtp")
    assert plate.bounds[0] == pytest.approx(box.plate_x_min)
    assert plate.bounds[1] == pytest.approx(box.plate_x_max)
    assert {p.name for p in paths} >= {"grains_final.vtp", "plate.vtp", "wall_front.vtp"}


@pytest.mark.liggghts
def test_a_fixed_end_run_dumps_a_time_series_that_is_exported(tmp_path: Path):
    # one run for two things: a fixed end time (the thesis's way) runs to its end, and
    # the time series it dumps is exported
    runner = CliRunner()
    result = runner.invoke(
        app,
        [
            "run", str(CASES / "smoke.yaml"), "--set", "run.snapshot_interval_s=1.0",
            "--set", "run.rest.rule=fixed_time", "--set", "run.max_time_s=2.5",
            "--out", str(tmp_path / "runs"), "--no-render", "--json",
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    run = json.loads(result.stdout)
    assert run["status"] == "ok", run["message"]
    assert "fixed time" in run["message"]
    assert abs(run["simulated_time_s"] - 2.5) < 0.06
    assert "heap_png" not in run  # --no-render
    series = sorted(
        Path(run["run_dir"]).glob("dump/series.*.dump"), key=lambda p: int(p.name.split(".")[1])
    )
    simulated = run["simulated_time_s"]
    assert int(simulated) <= len(series) <= int(simulated) + 1  # one a second, step 0 too
    exported = runner.invoke(app, ["export", run["run_dir"], "--out", str(tmp_path / "vtk")])
    assert exported.exit_code == 0, exported.output
    files = sorted((tmp_path / "vtk").glob("grains_0*.vtp"))
    assert len(files) == len(series)
    steps = [int(f.stem.split("_")[1]) for f in files]
    assert steps == sorted(steps) and steps[0] < steps[-1]
    last_dumped = read_dump(series[-1])[-1]
    assert pv.read(files[-1]).n_points == len(last_dumped.atoms)


def test_the_report_of_a_run(smoke_run):
    path = write_report(smoke_run.run_dir)
    page = Page(path.read_text(encoding="utf-8"))
    assert "smoke" in page.title and "β" in page.title
    rows = {r[0]: r[1] for r in page.tables[0] if len(r) == 2}
    assert float(rows["β (°)"]) == pytest.approx(smoke_run.beta, abs=0.01)
    assert rows["status"] == "ok"
    assert len(page.png_images()) == 2  # the heap and the profiles
    assert any("Numerical checks" in h for h in page.headings)
    assert any("name: smoke" in p for p in page.pre)  # the case
    assert "LIGGGHTS-PUBLIC 3.8.0" in path.read_text(encoding="utf-8")
    assert not [link for link in page.links if link]  # self-contained: nothing to fetch


def test_the_report_of_a_calibration(smoke_calibration):
    folder = smoke_calibration["request"].out_dir
    page = Page(write_report(folder).read_text(encoding="utf-8"))
    summary = smoke_calibration["summary"]
    assert summary.status in page.title
    ladder_rows = (folder / "ladder.csv").read_text().strip().splitlines()
    ladder = next(t for t in page.tables if t and t[0][:2] == ["rung", "role"])
    assert len(ladder) == len(ladder_rows)  # header + one row per rung
    assert len(page.png_images()) == 2  # the ladder plot and the heap at the answer
    assert any("Calibrated case" in h for h in page.headings)


def test_a_calibration_report_writes_only_its_page(smoke_calibration, tmp_path: Path):
    """The answer's heap picture is drawn for the page, not into the run directory a
    journal line names (which is not the report's to write into)."""
    folder = tmp_path / "cal"
    shutil.copytree(smoke_calibration["request"].out_dir, folder)
    (folder / "report.html").unlink(missing_ok=True)
    runs = tmp_path / "elsewhere"
    lines = []
    for line in (folder / "journal.jsonl").read_text().splitlines():
        record = json.loads(line)
        if record.get("run_dir"):
            copy = runs / Path(record["run_dir"]).name
            if not copy.exists():
                shutil.copytree(record["run_dir"], copy)
                for picture in ("heap.png", "profile.png"):
                    (copy / picture).unlink(missing_ok=True)
            record["run_dir"] = str(copy)
        lines.append(json.dumps(record))
    (folder / "journal.jsonl").write_text("\n".join(lines) + "\n")
    before = sorted((p.relative_to(runs), p.stat().st_mtime_ns) for p in runs.rglob("*"))
    page = Page(write_report(folder).read_text(encoding="utf-8"))
    assert len(page.png_images()) == 2  # the ladder plot and the answer's heap, drawn now
    assert sorted((p.relative_to(runs), p.stat().st_mtime_ns) for p in runs.rglob("*")) == before
    fixture = {p.name for p in smoke_calibration["request"].out_dir.iterdir()}
    assert {p.name for p in folder.iterdir()} == fixture | {"report.html"}


def test_the_report_of_a_sweep(smoke_run, tmp_path: Path):
    runs = Path(smoke_run.run_dir).parent
    result = CliRunner().invoke(
        app,
        [
            "study", "sweep", str(CASES / "smoke.yaml"), "--vary", "run.seed=1",
            "--seeds", "1", "--out", str(tmp_path / "s"), "--runs", str(runs),
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    record = json.loads((tmp_path / "s" / "study.json").read_text())
    assert record["run_dirs"] == [smoke_run.run_dir]
    reported = CliRunner().invoke(app, ["report", str(tmp_path / "s")])
    assert reported.exit_code == 0, reported.output
    page = Page((tmp_path / "s" / "report.html").read_text(encoding="utf-8"))
    assert page.title == "One-factor sweep of smoke"
    assert len(page.png_images()) == 1
    assert any(row[:2] == ["run.seed", "1"] for row in page.tables[0])


def test_report_refuses_a_folder_it_does_not_know(tmp_path: Path):
    result = CliRunner().invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 2
    assert "holds no record demcal knows" in result.stderr


def test_a_picture_that_cannot_be_drawn_leaves_the_run_standing(
    smoke_run, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    import demcal.report.render

    def broken(*_args, **_kwargs):
        raise DemcalError("pictures and VTK export need pyvista (no module named 'vtk')")

    monkeypatch.setattr(demcal.report.render, "render_heap", broken)
    # a copy of the finished run with no heap picture yet, so that one must be drawn
    runs = tmp_path / "runs"
    copy = shutil.copytree(smoke_run.run_dir, runs / Path(smoke_run.run_dir).name)
    (copy / "heap.png").unlink(missing_ok=True)
    result = CliRunner().invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(runs)])
    assert result.exit_code == 0, result.output
    assert "(cached)" in result.stdout
    assert f"run directory {copy}" in result.stdout  # where the copy is, not the original
    assert "no heap picture: pictures and VTK export need pyvista" in result.stdout
    assert f"β = {smoke_run.beta:.1f}°" in result.stdout
    assert not (copy / "heap.png").exists()


def test_a_cached_run_keeps_the_pictures_drawn_after_its_result(
    smoke_run, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    import demcal.report.render

    runs = tmp_path / "runs"
    copy = shutil.copytree(smoke_run.run_dir, runs / Path(smoke_run.run_dir).name)
    first = CliRunner().invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(runs)])
    assert first.exit_code == 0, first.output
    assert (copy / "profile.png").exists() and (copy / "heap.png").exists()

    def must_not_draw(*_args, **_kwargs):
        raise AssertionError("a picture newer than the result was drawn again")

    monkeypatch.setattr(demcal.report.render, "render_heap", must_not_draw)
    monkeypatch.setattr(demcal.report.render, "plot_profiles", must_not_draw)
    again = CliRunner().invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(runs)])
    assert again.exit_code == 0, again.output
    assert f"heap picture {copy / 'heap.png'}" in again.stdout
    # read in another reading (not written back), the profiles are drawn for it
    drawn: list[str] = []
    monkeypatch.setattr(
        demcal.report.render, "plot_profiles", lambda heap, *_: drawn.append(heap.reading.method)
    )
    chord = ["run", str(CASES / "smoke.yaml"), "--out", str(runs), "--set", "measure.method=chord"]
    assert CliRunner().invoke(app, chord).exit_code == 0
    assert drawn == ["chord"]
    # a result written after the pictures has them drawn anew
    drawn_at = (copy / "heap.png").stat().st_mtime_ns
    later = (copy / "heap.png").stat().st_mtime + 60
    os.utime(copy / "result.json", (later, later))
    monkeypatch.undo()
    drawn = CliRunner().invoke(app, ["run", str(CASES / "smoke.yaml"), "--out", str(runs)])
    assert drawn.exit_code == 0, drawn.output
    assert (copy / "heap.png").stat().st_mtime_ns > drawn_at


def test_a_pile_with_no_heap_is_framed_by_its_highest_grain():
    import pandas as pd

    from demcal.measure.dump import Snapshot
    from demcal.report.render import pile_top_m

    atoms = pd.DataFrame({"x": [0.0, 0.1], "y": [0.02, 0.02], "z": [0.005, 0.124],
                          "radius": [0.005, 0.005]})  # fmt: skip
    snapshot = Snapshot(timestep=0, box=np.zeros((3, 2)), atoms=atoms)
    # a bed standing 129 mm high gets its whole height in view, not the 5 d fallback
    assert pile_top_m(snapshot, 0.0, 0.05) == pytest.approx(0.129)
    assert pile_top_m(snapshot, 0.1, 0.05) == pytest.approx(0.05)
    assert pile_top_m(Snapshot(0, np.zeros((3, 2)), atoms.iloc[:0]), 0.0, 0.05) == 0.05
