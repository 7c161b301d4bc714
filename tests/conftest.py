"""Shared fixtures: reference data, a smoke run with the real LIGGGHTS, fake engines."""

from __future__ import annotations

import os
import stat
import textwrap
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from filelock import FileLock

from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.case import load_case
from demcal.run.result import RunResult
from demcal.run.runner import run_case

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"
REFERENCE = Path(__file__).resolve().parent / "data" / "reference"


# Fixtures that run the real LIGGGHTS: a test that asks for one is marked `liggghts`.
LIGGGHTS_FIXTURES = {"smoke_run", "smoke_calibration", "shared_runs", "tiny_results"}


# Tests that share an expensive fixture run on one pytest-xdist worker (`--dist
# loadgroup`), so that it is made once and no worker waits idle for another's.
SHARED_FIXTURE_GROUPS = {"smoke_calibration": "smoke_calibration", "tiny_results": "stability"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    first: dict[int, int] = {}
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        if LIGGGHTS_FIXTURES & names:
            item.add_marker(pytest.mark.liggghts)
        for rank, (fixture, group) in enumerate(SHARED_FIXTURE_GROUPS.items()):
            if fixture in names:
                item.add_marker(pytest.mark.xdist_group(group))
                first[id(item)] = rank
                break
    # the groups of the two longest fixtures first: xdist hands the first work units out
    # one to each worker, so each starts one of them and the short tests fill in around
    items.sort(key=lambda item: first.get(id(item), len(SHARED_FIXTURE_GROUPS)))


@pytest.fixture(autouse=True)
def _liggghts_only_when_marked(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[None]:
    """A test not marked `liggghts` finds a LIGGGHTS (and mpirun) on PATH that refuses
    to run, so `make test-fast` (``-m "not liggghts"``) really runs no simulation."""
    if request.node.get_closest_marker("liggghts"):
        yield
        return
    guard = tmp_path_factory.getbasetemp() / "liggghts-guard"
    if not guard.exists():
        guard.mkdir(exist_ok=True)
        for name in ("liggghts", "mpirun"):
            script = guard / name
            script.write_text(
                "#!/bin/sh\necho 'ERROR: this test runs LIGGGHTS: mark it liggghts'\nexit 3\n"
            )
            script.chmod(0o755)
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("PATH", f"{guard}{os.pathsep}{os.environ.get('PATH', '')}")
        yield


@pytest.fixture(scope="session")
def shared_runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One run cache for the whole test run, shared by the pytest-xdist workers: a run
    one worker made is reused by the others (each result is checked as any cached one)."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the folder every worker's base folder lies in
    folder = root / "shared-runs"
    folder.mkdir(exist_ok=True)
    return folder


@contextmanager
def one_worker_at_a_time(folder: Path, name: str) -> Iterator[None]:
    """Let one xdist worker make a shared thing while the others wait for it."""
    with FileLock(str(folder / f"{name}.lock")):
        yield


@pytest.fixture(scope="session")
def smoke_run(shared_runs: Path) -> RunResult:
    """One real LIGGGHTS run of cases/smoke.yaml, shared by the tests that read it."""
    with one_worker_at_a_time(shared_runs, "smoke"):
        return run_case(load_case(CASES / "smoke.yaml"), shared_runs / "runs")


@pytest.fixture(scope="session")
def smoke_calibration(smoke_run: RunResult, shared_runs: Path) -> dict:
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
            # the start must not depend on what other tests put in the shared cache
            "calibration.surrogate=false",
        ],
    )
    request = CalibrationRequest(
        case=case,
        target=target,
        source="cases/smoke.yaml",
        out_dir=shared_runs / "cal" / "smoke",
        runs_dir=Path(smoke_run.run_dir).parent,
        jobs=2,
    )
    # a second worker resumes the finished calibration from its journal
    with one_worker_at_a_time(shared_runs, "smoke-calibration"):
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
# Tests run beside each other (pytest-xdist): an MPI rank that waits for its partner
# yields its core instead of spinning on it, so a 2-rank run beside another test is
# slowed by its share of the machine, not by a tenfold busy-wait.
os.environ.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
