"""The HTML reports as a reader sees them: rendered by Debian's Chromium (headless) to a
screenshot, which must show every section's heading and nothing beyond the page's
right edge."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from demcal.report.html import write_report

CHROMIUM = shutil.which("chromium")
# The left bar of every section heading (templates/report.html.j2), as sRGB.
ACCENT = np.array([0x1F, 0x4E, 0x79]) / 255.0
WIDTH, HEIGHT = 1280, 16000


def screenshot(page: Path, png: Path, profile: Path) -> np.ndarray:
    """The page in a WIDTH-wide window as RGB floats (the probe's flags for this
    machine's closed network)."""
    if CHROMIUM is None:
        pytest.skip("chromium not found: `make setup` installs it (apt-get install chromium)")
    subprocess.run(
        [
            CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--hide-scrollbars", "--force-color-profile=srgb",
            f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}",
            f"--screenshot={png}", page.resolve().as_uri(),
        ],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    return imread(png)[:, :, :3]


def heading_bars(pixels: np.ndarray) -> int:
    """How many section headings the screenshot shows: runs of the accent colour down
    the column where the heading bars stand."""
    accent = np.all(np.abs(pixels - ACCENT) < 0.03, axis=2)
    columns = accent.sum(axis=0)
    if not columns.any():
        return 0
    bar_x = int(np.argmax(columns > 0.5 * columns.max()))
    runs = np.diff(np.concatenate([[0], accent[:, bar_x].astype(int), [0]]))
    starts, ends = np.flatnonzero(runs == 1), np.flatnonzero(runs == -1)
    return int(np.sum(ends - starts >= 10))


def check_page(page: Path, tmp_path: Path) -> None:
    html = page.read_text(encoding="utf-8")
    pixels = screenshot(page, tmp_path / f"{page.stem}.png", tmp_path / "profile")
    assert pixels.shape[1] == WIDTH
    white = np.all(pixels > 0.98, axis=2)
    assert not white.all(), "a blank page"
    # the whole page is in the shot, and every section's heading is shown
    assert white[-40:].all(), "the page is longer than the screenshot"
    assert heading_bars(pixels) == html.count("<h2>")
    # nothing runs off the right edge: wide tables scroll inside their own box
    assert white[:, -24:].all(), "something runs off the right edge of the page"
    assert str(tmp_path) not in html and "/tmp/" not in html  # paths relative to the page


def test_a_run_report_reads_well_in_a_browser(smoke_run, tmp_path: Path):
    run_dir = tmp_path / "run"
    shutil.copytree(smoke_run.run_dir, run_dir)
    check_page(write_report(run_dir), tmp_path)


def test_a_calibration_report_reads_well_in_a_browser(smoke_calibration, tmp_path: Path):
    folder = Path(smoke_calibration["summary"].directory)
    page = write_report(folder, tmp_path / "calibration.html")
    assert "The ladder" in page.read_text(encoding="utf-8")
    check_page(page, tmp_path)
