"""The lab's heap read by the simulation's ruler (docs/photos.md): demcal's own photo of
a real run (`demcal render --photo`), clean and degraded as a camera degrades it, read
back by `demcal measure PHOTO` against the dump's own outline reading; and a measured
profile read by the same code."""

from __future__ import annotations

import dataclasses
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from demcal.cli import app
from demcal.measure.dump import read_final_snapshot
from demcal.measure.lab_heap import measure_photo
from demcal.measure.measurement import bodies, frame_of, reading_of, spheres
from demcal.measure.photo import PlateEnds
from demcal.measure.repose import measure_heap
from demcal.report.photo import draw_photo, render_photo, write_photo
from demcal.run.result import RunResult
from demcal.run.rundir import RunDir
from demcal.scene.plan import plan_scene

pytestmark = pytest.mark.liggghts


ANGLES = ("beta", "beta_left", "beta_right")


def _dump_outline(run: RunResult, method: str) -> np.ndarray:
    """β and its two flanks, the dump read in the outline view (°)."""
    case, scene = run.case, plan_scene(run.case)
    reading = dataclasses.replace(reading_of(case), method=method, view="outline")
    snapshot = read_final_snapshot(RunDir(Path(run.run_dir)).final_dump)
    heap = measure_heap(*spheres(snapshot), frame_of(scene), reading, bodies(snapshot, scene))
    return np.array([getattr(heap, k) for k in ANGLES])


def _photo_angles(run: RunResult, path: Path, ends: PlateEnds, method: str) -> np.ndarray:
    """β and its two flanks as the photo reads them (°): a tilt read the wrong way
    leaves β near its value and turns the flanks apart, so both flanks are compared."""
    case = run.case
    reading = dataclasses.replace(reading_of(case), method=method, view="outline")
    frame = frame_of(plan_scene(case))
    read = measure_photo(path, ends, frame, reading, case.particles.diameter_m).reading
    return np.array([getattr(read, k) for k in ANGLES])


@pytest.fixture(scope="module")
def photo(smoke_run: RunResult, tmp_path_factory) -> tuple[Path, PlateEnds]:
    return render_photo(Path(smoke_run.run_dir), tmp_path_factory.mktemp("photo") / "p.png")


@pytest.mark.parametrize("method", ["fit", "chord"])
def test_a_photo_of_a_run_reads_as_its_dump_seen_as_an_outline(smoke_run, photo, method):
    path, ends = photo
    gap = _photo_angles(smoke_run, path, ends, method) - _dump_outline(smoke_run, method)
    assert np.all(np.abs(gap) < 1.0), gap


def _tilted(grey: np.ndarray, ends: PlateEnds, degrees: float) -> tuple[np.ndarray, PlateEnds]:
    """The photo turned ``degrees`` counter-clockwise about the plate's left end, and the
    ends where they now are (a camera that was not level)."""
    from skimage.transform import rotate

    turned = rotate(grey, degrees, center=(ends.x1, ends.y1), mode="edge", order=1)
    a = math.radians(degrees)
    dx, dy = ends.x2 - ends.x1, ends.y2 - ends.y1
    x2 = ends.x1 + dx * math.cos(a) + dy * math.sin(a)
    y2 = ends.y1 - dx * math.sin(a) + dy * math.cos(a)
    return turned, PlateEnds(ends.x1, ends.y1, x2, y2)


def _jpeg(grey: np.ndarray, quality: int = 60) -> np.ndarray:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray((grey * 255).astype(np.uint8)).save(buffer, format="JPEG", quality=quality)
    return np.asarray(Image.open(buffer), dtype=float) / 255


def _degraded(name: str, grey: np.ndarray, ends: PlateEnds) -> tuple[np.ndarray, PlateEnds]:
    from skimage.filters import gaussian

    rng = np.random.default_rng(7)
    if name == "noise":
        return np.clip(grey + rng.normal(0, 0.06, grey.shape), 0, 1), ends
    if name == "blur":
        return gaussian(grey, sigma=1.5), ends
    if name == "tilt":
        return _tilted(grey, ends, 3.0)
    if name == "jpeg":
        return _jpeg(grey), ends
    if name == "uneven light":
        light = (
            np.linspace(0.65, 1.1, grey.shape[1])[None, :]
            * np.linspace(1.0, 0.85, len(grey))[:, None]
        )
        return np.clip(grey * light, 0, 1), ends
    raise AssertionError(name)


@pytest.mark.parametrize("name", ["noise", "blur", "tilt", "jpeg", "uneven light"])
@pytest.mark.parametrize("method", ["fit", "chord"])
def test_a_degraded_photo_reads_within_1_5_degrees(smoke_run, photo, tmp_path, name, method):
    from demcal.measure.photo import load_photo

    path, ends = photo
    grey, moved = _degraded(name, load_photo(path), ends)
    write_photo(tmp_path / "d.png", grey, moved)
    gap = _photo_angles(smoke_run, tmp_path / "d.png", moved, method) - _dump_outline(
        smoke_run, method
    )
    assert np.all(np.abs(gap) < 1.5), gap


def test_a_dark_background_is_found_and_read(smoke_run, tmp_path):
    path, ends = render_photo(Path(smoke_run.run_dir), tmp_path / "dark.png", "dark")
    result = CliRunner().invoke(app, [
        "measure", str(path), "--plate-ends", ",".join(map(str, dataclasses.astuple(ends))),
        "--case", str(_case_file(smoke_run, tmp_path)), "--json",
    ])  # fmt: skip
    assert result.exit_code == 0, result.output
    shown = json.loads(result.stdout)
    assert shown["background"] == "dark" and shown["pixels_per_grain"] == pytest.approx(16.0)
    assert abs(shown["beta"] - _dump_outline(smoke_run, "fit")[0]) < 1.5
    assert {"beta", "beta_left", "beta_right", "reading", "tilt_deg"} <= set(shown)


def _case_file(run: RunResult, tmp_path: Path) -> Path:
    import yaml

    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(run.case.model_dump(mode="json")))
    return path


def test_render_photo_prints_the_plate_ends_that_read_it(smoke_run, tmp_path):
    result = CliRunner().invoke(app, ["render", smoke_run.run_dir, "--photo", "--out",
                                      str(tmp_path / "p.png")])  # fmt: skip
    assert result.exit_code == 0, result.output
    ends = result.stdout.split("plate ends ")[1].strip()
    from PIL import Image

    assert Image.open(tmp_path / "p.png").text["demcal:plate_ends"] == ends
    case = str(_case_file(smoke_run, tmp_path))
    measured = CliRunner().invoke(
        app, ["measure", str(tmp_path / "p.png"), "--plate-ends", ends, "--case", case]
    )
    assert measured.exit_code == 0 and "β = " in measured.stdout


def test_a_measured_profile_reads_as_the_dump_outline(smoke_run, tmp_path):
    # the dump's own outline, written as a laser line would give it (mm, from the left end)
    case, scene = smoke_run.case, plan_scene(smoke_run.case)
    frame = frame_of(scene)
    reading = dataclasses.replace(reading_of(case), view="outline")
    snapshot = read_final_snapshot(RunDir(Path(smoke_run.run_dir)).final_dump)
    heap = measure_heap(*spheres(snapshot), frame, reading, bodies(snapshot, scene))
    profile = heap.profiles["front"]
    rows = [f"{(x - frame.plate_x_min) * 1e3:.3f},{h * 1e3:.3f}"
            for x, h in zip(profile.x_m, profile.height_m, strict=True)]  # fmt: skip
    (tmp_path / "line.csv").write_text("x (mm),z (mm)\n" + "\n".join(rows) + "\n")
    result = CliRunner().invoke(app, ["measure", str(tmp_path / "line.csv"), "--case",
                                      str(_case_file(smoke_run, tmp_path)), "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["beta"] == pytest.approx(heap.beta, abs=0.05)


def test_the_photo_of_a_heap_by_hand_reads_its_slopes(tmp_path):
    # no LIGGGHTS: a pile of discs with 30° flanks, drawn and read back
    d, rng = 0.01, np.random.default_rng(3)
    xs, zs = [], []
    for x in np.arange(-0.15 + d / 2, 0.15, d / 2):
        top = max(0.0, (0.15 - abs(x)) * math.tan(math.radians(30.0)) - d / 2)
        for z in np.arange(d / 2, top + d / 2, d / 2):
            xs.append(x + rng.uniform(-1e-4, 1e-4))
            zs.append(z)
    x, z = np.array(xs), np.array(zs)
    from demcal.measure.ruler import Frame, Reading

    grey, ends = draw_photo(x, z, np.full(len(x), d / 2), Frame.reference(), 1600.0)
    write_photo(tmp_path / "pile.png", grey, ends)
    read = measure_photo(tmp_path / "pile.png", ends, Frame.reference(), Reading(view="outline"), d)
    assert read.reading.beta == pytest.approx(30.0, abs=1.5)


def test_the_outline_view_reads_a_run_from_its_cache_and_a_dump_alike(smoke_run, tmp_path):
    # the same run, read in the outline view: no LIGGGHTS run (the dump is re-read), and
    # `demcal measure DUMP --view outline` gives the same β as the run's result
    runs = str(Path(smoke_run.run_dir).parent)
    result = CliRunner().invoke(app, ["run", "smoke", "--view", "outline", "--out", runs,
                                      "--no-plot", "--no-render", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    run = json.loads(result.stdout)
    assert run["run_dir"] == smoke_run.run_dir and run["heap"]["reading"]["view"] == "outline"
    assert run["beta"] == pytest.approx(_dump_outline(smoke_run, "fit")[0])
    assert "chord outline" in run["readings"] and run["beta"] != pytest.approx(smoke_run.beta)
    dump = str(RunDir(Path(smoke_run.run_dir)).final_dump)
    measured = CliRunner().invoke(app, ["measure", dump, "--case", str(_case_file(smoke_run,
                                        tmp_path)), "--view", "outline", "--json"])  # fmt: skip
    assert json.loads(measured.stdout)["beta"] == pytest.approx(run["beta"])


def test_a_calibration_from_two_photos_states_both_uncertainties(smoke_run, tmp_path):
    # two lab heaps: the smoke case at seeds 1 and 2, photographed and listed with their
    # own plate ends; the calibration reads its runs as the photos were read
    from demcal.case import load_case
    from demcal.run.runner import run_case

    from .conftest import CASES

    runs = Path(smoke_run.run_dir).parent
    second = run_case(load_case(CASES / "smoke.yaml", ["run.seed=2"]), runs)
    listed = []
    for i, run in enumerate((smoke_run, second)):
        path, ends = render_photo(Path(run.run_dir), tmp_path / f"lab{i}.png")
        listed.append({"photo": path.name, "plate_ends": list(dataclasses.astuple(ends))})
    import yaml

    (tmp_path / "photos.yaml").write_text(yaml.safe_dump({"photos": listed}))
    result = CliRunner().invoke(app, [
        "calibrate", str(CASES / "smoke.yaml"), "--target-photos", str(tmp_path / "photos.yaml"),
        "--runs", str(runs), "--out", str(tmp_path / "cal"), "--replicates", "2",
        "--max-runs", "12", "--set", "calibration.surrogate=false", "--json",
    ])  # fmt: skip
    assert result.exit_code in (0, 1), result.output  # converged, or said why not
    summary = json.loads(result.stdout)
    betas = [_dump_outline(r, "fit")[0] for r in (smoke_run, second)]
    assert summary["target"] == pytest.approx(np.mean(betas), abs=0.5)  # photo against dump
    assert summary["target_n"] == 2 and summary["target_basis"] == "2 photos"
    read = [
        _photo_angles(run, tmp_path / f"lab{i}.png", PlateEnds(*item["plate_ends"]), "fit")[0]
        for i, (run, item) in enumerate(zip((smoke_run, second), listed, strict=True))
    ]
    expected = 12.706 * np.std(read, ddof=1) / math.sqrt(2)  # t(0.975, 1) × se of 2 photos
    assert summary["target_interval_deg"] == pytest.approx(expected, rel=1e-3)
    if summary["status"] == "converged":  # a card only for an answer
        card = (tmp_path / "cal" / "material.liggghts").read_text()
        assert "the outline view" in card and "2 photos" in card
    assert "outline view" in summary["target_source"]
