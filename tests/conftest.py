"""Shared fixtures: reference data, a smoke run with the real LIGGGHTS, fake engines."""

from __future__ import annotations

import os
import stat
import textwrap
from pathlib import Path

import pytest

from demcal.calibration import CalibrationRequest, calibrate
from demcal.case import load_case
from demcal.result import RunResult
from demcal.runner import run_case

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"
REFERENCE = Path(__file__).resolve().parent / "data" / "reference"


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    """One real LIGGGHTS run of cases/smoke.yaml, shared by the tests that read it."""
    out = tmp_path_factory.mktemp("runs")
    return run_case(load_case(CASES / "smoke.yaml"), out)


@pytest.fixture(scope="session")
def smoke_calibration(smoke_run: RunResult, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A real calibration of cases/smoke.yaml to 4° above its baseline (local executor).

    Every run keeps one rank (no spreading of lone runs), so the same calibration on
    any executor or number of jobs finds all its runs cached. Returns the request and
    its summary; the start point's seed 1 is the smoke run.
    """
    target = round(smoke_run.beta + 4.0, 1)
    case = load_case(
        CASES / "smoke.yaml",
        [
            "calibration.replicates=2",
            "calibration.confirm_seeds=3",
            "calibration.max_runs=24",
            "calibration.spread_lone_runs=false",
        ],
    )
    request = CalibrationRequest(
        case=case,
        target=target,
        source="cases/smoke.yaml",
        out_dir=tmp_path_factory.mktemp("cal") / "smoke",
        runs_dir=Path(smoke_run.run_dir).parent,
        jobs=2,
    )
    return {"request": request, "summary": calibrate(request)}


@pytest.fixture
def fake_liggghts(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """Install a fake `liggghts` (a Python script body) through a demcal config file.

    Only for error paths: crash, hang, garbage output.
    """

    def install(body: str) -> Path:
        script = tmp_path / "fake_liggghts"
        script.write_text("#!/usr/bin/env python3\n" + textwrap.dedent(body))
        script.chmod(script.stat().st_mode | stat.S_IXUSR)
        config = tmp_path / "config.toml"
        config.write_text(f'[profile]\nliggghts = ["{script}"]\n')
        monkeypatch.setenv("DEMCAL_CONFIG", str(config))
        return script

    return install


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


os.environ.pop("DEMCAL_CONFIG", None)
