"""Bad photos and profiles (docs/photos.md): each fails with one line naming the file and
what is wrong, exit code 2, and nothing written (no plot)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from demcal.cli import app
from demcal.measure.ruler import Frame
from demcal.report.photo import draw_photo, plate_ends_text, write_photo

D = 0.01


def _pile(tmp: Path, height_deg: float = 30.0, name: str = "pile.png") -> tuple[Path, str]:
    """A photo of a pile of 10 mm discs with flanks at ``height_deg`` on the reference
    plate, and its plate ends."""
    xs, zs = [], []
    for x in np.arange(-0.15 + D / 2, 0.15, D / 2):
        top = max(0.0, (0.15 - abs(x)) * math.tan(math.radians(height_deg)) - D / 2)
        for z in np.arange(D / 2, top + D / 2, D / 2):
            xs.append(x)
            zs.append(z)
    grey, ends = draw_photo(np.array(xs), np.array(zs), np.full(len(xs), D / 2),
                            Frame.reference(), 1600.0)  # fmt: skip
    return write_photo(tmp / name, grey, ends), plate_ends_text(ends)


def _image(tmp: Path, grey: np.ndarray, name: str = "x.png") -> Path:
    from PIL import Image

    Image.fromarray((grey * 255).astype(np.uint8)).save(tmp / name)
    return tmp / name


Case = Callable[[Path], list[str]]


def _truncated(tmp: Path) -> list[str]:
    path, ends = _pile(tmp)
    path.write_bytes(path.read_bytes()[:300])
    return [str(path), "--plate-ends", ends]


def _cut_off(tmp: Path) -> list[str]:
    grey = np.full((200, 400), 0.9)
    grey[0:150, 150:250] = 0.2  # a column of grains from the plate to the image's top
    return [str(_image(tmp, grey)), "--plate-ends", "50,150,350,150"]


def _csv(text: str) -> Case:
    def setup(tmp: Path) -> list[str]:
        (tmp / "line.csv").write_text(text)
        return [str(tmp / "line.csv")]

    return setup


GOOD_ROWS = "\n".join(f"{x},{max(0.0, 80 - abs(x - 150) * 0.5):.1f}" for x in range(0, 301, 10))
BAD = [
    ("not an image", lambda t: [str((t / "a.png", (t / "a.png").write_text("hello"))[0]),
                                "--plate-ends", "1,1,100,1"], "not an image"),
    ("a truncated image", _truncated, "truncated"),
    ("an empty file", lambda t: [str((t / "e.png", (t / "e.png").write_bytes(b""))[0]),
                                 "--plate-ends", "1,1,100,1"], "not an image"),
    ("plate ends outside the image", lambda t: [_pile(t)[0].as_posix(), "--plate-ends",
                                                "10,100,5000,100"], "outside the"),
    ("plate ends in one pixel", lambda t: [_pile(t)[0].as_posix(), "--plate-ends",
                                           "100,100,101,100"], "pixels apart"),
    ("a plate far from horizontal", lambda t: [_pile(t)[0].as_posix(), "--plate-ends",
                                               "57,100,337,200"], "from horizontal"),
    ("no heap on the plate", lambda t: [str(_image(t, np.full((200, 400), 0.9))),
                                        "--plate-ends", "50,150,350,150"], "no heap found"),
    ("a heap the photo cuts off", _cut_off, "cuts it off"),
    ("grains too coarse", lambda t: [_pile(t)[0].as_posix(), "--plate-ends",
                                     _pile(t)[1], "--plate-length-m", "20"], "too coarse"),
    ("a photo without plate ends", lambda t: [_pile(t)[0].as_posix()], "--plate-ends"),
    ("--view on a photo", lambda t: [_pile(t)[0].as_posix(), "--plate-ends", _pile(t)[1],
                                     "--view", "walls"], "is a dump's"),
    ("a profile of too few points", _csv("x_mm,z_mm\n0,0\n10,5\n20,0\n"), "at least 8"),
    ("a profile with a word for a number", _csv(f"x_mm,z_mm\n{GOOD_ROWS}\n310,high\n"),
     "row 33, z"),
    ("a profile without units", _csv(f"x,z\n{GOOD_ROWS}\n"), "with a unit"),
    ("a profile with nan", _csv(f"x_mm,z_mm\n{GOOD_ROWS}\nnan,3\n"), "row 33, x"),
]  # fmt: skip


@pytest.mark.parametrize(("label", "setup", "says"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_photo_or_profile_is_one_line_and_writes_nothing(tmp_path, label, setup, says):
    args = setup(tmp_path)
    result = CliRunner().invoke(app, ["measure", *args, "--plot", str(tmp_path / "o.png")])
    assert result.exit_code == 2, (label, result.output)
    line = result.stderr.strip()
    assert says in line and "\n" not in line and "Traceback" not in result.output
    assert not (tmp_path / "o.png").exists()


def test_an_image_beyond_the_decompression_bomb_limit(tmp_path, monkeypatch):
    from PIL import Image

    path, ends = _pile(tmp_path)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 10_000)  # the photo has ~130 000
    result = CliRunner().invoke(app, ["measure", str(path), "--plate-ends", ends])
    assert result.exit_code == 2 and "decompression-bomb" in result.stderr


def test_a_zero_size_image_is_refused(tmp_path, monkeypatch):
    from PIL import Image

    _pile(tmp_path)
    real = Image.open

    def empty(*args, **kwargs):  # a decoder that gives an image of no pixels
        return real(*args, **kwargs).crop((0, 0, 0, 0))

    monkeypatch.setattr(Image, "open", empty)
    result = CliRunner().invoke(app, ["measure", str(tmp_path / "pile.png"), "--plate-ends",
                                      "1,1,100,1"])  # fmt: skip
    assert result.exit_code == 2 and "no pixels" in result.stderr


def test_a_hand_drawn_pile_reads_its_own_slopes_and_draws_its_overlay(tmp_path):
    path, ends = _pile(tmp_path, 30.0)
    # the fit reads the drawn slope; the chord runs from the plate's end to the crest's
    # edge, a radius short of the apex, so it reads steeper
    for method, low, high in (("fit", 28.5, 31.5), ("chord", 30.0, 34.0)):
        result = CliRunner().invoke(app, ["measure", str(path), "--plate-ends", ends,
                                          "--reading", method, "--json",
                                          "--plot", str(tmp_path / "o.png")])  # fmt: skip
        assert result.exit_code == 0, result.output
        import json

        assert low < json.loads(result.stdout)["beta"] < high
    assert (tmp_path / "o.png").stat().st_size > 10_000


def _listed(text: str) -> Case:
    def setup(tmp: Path) -> list[str]:
        (tmp / "l.yaml").write_text(text)
        return ["--target-photos", str(tmp / "l.yaml")]

    return setup


def _photo_target(*more: str, ends: bool = True) -> Case:
    def setup(tmp: Path) -> list[str]:
        path, plate = _pile(tmp)
        return ["--target-photo", str(path), *(["--plate-ends", plate] if ends else []), *more]

    return setup


LAB_TARGETS = [
    ("a photo without --plate-ends", _photo_target(ends=False), "needs --plate-ends"),
    ("photos and a list", _photo_target("--target-photos", "l.yaml"), "not both"),
    ("a list of no photos", _listed("photos: []"), "a list of 1 to"),
    ("a list entry without plate ends", _listed("photos:\n  - {photo: a.png}\n"), "photos[0]"),
    ("--target-sd without --target-n", lambda t: ["--target", "35", "--target-sd", "1"],
     "together"),
    ("photos beside --target", _photo_target("--target", "35"), "one of them"),
]  # fmt: skip


@pytest.mark.parametrize(("label", "setup", "says"), LAB_TARGETS, ids=[b[0] for b in LAB_TARGETS])
def test_a_bad_lab_target_is_one_line_before_any_run(tmp_path, label, setup, says):
    args = setup(tmp_path)
    result = CliRunner().invoke(app, ["calibrate", "smoke", *args, "--out", str(tmp_path / "c"),
                                      "--runs", str(tmp_path / "r")])  # fmt: skip
    assert result.exit_code == 2, (label, result.output)
    assert says in result.stderr and "Traceback" not in result.output
    assert not (tmp_path / "r").exists() or not any((tmp_path / "r").iterdir())
