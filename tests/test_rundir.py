"""The run folder's one owner and the typed result it writes: round trip, schema
version, checksum; and the house rules that keep it the one owner."""

import json
import re
import shutil
from pathlib import Path

import pytest

from demcal.case import load_case
from demcal.core.errors import ReadError
from demcal.run.result import RESULT_SCHEMA_VERSION, stored_checksum
from demcal.run.rundir import RunDir, finished_runs

from .conftest import CASES, ROOT
from .fake_calibration import fake_result

LIBRARY = ROOT / "demcal"


def test_a_result_round_trips_through_result_json(smoke_run, tmp_path: Path):
    copy = RunDir(tmp_path / "copy")
    copy.create()
    written = copy.write(smoke_run)
    loaded = copy.load()
    # `cached` is a fact of the call that made `written` (the smoke run may come from
    # the shared cache), not of the run
    assert loaded == written.model_copy(update={"cached": False})
    assert loaded.heap == smoke_run.heap  # the measured heap travels whole: profiles, fits
    assert loaded.heap is not None and loaded.heap.profiles["front"].x_m
    assert loaded.case == load_case(CASES / "smoke.yaml")
    assert loaded.checksum() == loaded.content_sha256
    stored = json.loads(copy.result_path.read_text())
    assert stored["schema_version"] == RESULT_SCHEMA_VERSION
    assert "cached" not in stored and "remeasured" not in stored  # facts of a call, not a run


def test_a_result_of_another_schema_is_not_reused(smoke_run, tmp_path: Path):
    folder = RunDir(tmp_path / "old")
    folder.create()
    folder.write(smoke_run)
    stored = json.loads(folder.result_path.read_text())
    stored["schema_version"] = RESULT_SCHEMA_VERSION - 1
    folder.result_path.write_text(json.dumps(stored))
    with pytest.raises(ReadError, match="written by another demcal"):
        folder.load()
    result, why = folder.cached(smoke_run.run_key)
    assert result is None and "written by another demcal" in why
    assert finished_runs(tmp_path) == []


def test_a_result_from_before_a_defaulted_field_is_still_reused(smoke_run, tmp_path: Path):
    # A result written before `rolling_friction.model` existed: its file's checksum
    # matches the JSON it holds, so the run is reused, not reported as edited.
    copy = tmp_path / "older"
    shutil.copytree(smoke_run.path, copy)
    folder = RunDir(copy)
    stored = json.loads(folder.result_path.read_text())
    del stored["rolling_friction"]["model"]
    del stored["case"]["material"]["rolling_friction"]["model"]
    stored["content_sha256"] = stored_checksum(stored)
    folder.result_path.write_text(json.dumps(stored))
    result, why = folder.cached(smoke_run.run_key)
    assert why is None and result is not None and result.rolling_friction.model == "epsd2"
    stored["beta"] = 80.0  # an edit the checksum does not cover is still caught
    folder.result_path.write_text(json.dumps(stored))
    result, why = folder.cached(smoke_run.run_key)
    assert result is None and "was edited" in why


def test_a_result_that_is_no_run_result_is_refused(tmp_path: Path):
    folder = RunDir(tmp_path / "junk")
    folder.create()
    for text, hint in [
        ("[1, 2]", "not a demcal run result"),
        ('{"case": {}, "schema_version": 2}', "not a demcal run result"),
        ('{"beta": ', "unreadable or truncated"),
    ]:
        folder.result_path.write_text(text)
        with pytest.raises(ReadError, match=hint):
            folder.load()
    with pytest.raises(ReadError, match="not a run directory"):
        RunDir(tmp_path / "nothing").load()


def test_only_ok_results_are_finished_runs(tmp_path: Path):
    case = load_case(CASES / "smoke.yaml")
    for name, status in (("a", "ok"), ("b", "failed"), ("c", "unstable")):
        folder = RunDir(tmp_path / name)
        folder.create()
        folder.write(fake_result(case, status, beta=20.0 if status == "ok" else None))
    assert [r.status for r in finished_runs(tmp_path)] == ["ok"]


def _library_files() -> list[Path]:
    return sorted(LIBRARY.rglob("*.py"))


def test_modules_stay_small():
    """No module over 400 lines, the runner at most 200, a CLI file at most 150."""
    lengths = {p.relative_to(LIBRARY).as_posix(): len(p.read_text().splitlines())
               for p in _library_files()}  # fmt: skip
    assert {name: n for name, n in lengths.items() if n > 400} == {}
    assert lengths["run/runner.py"] <= 200
    assert {name: n for name, n in lengths.items() if name.startswith("cli/") and n > 150} == {}


def test_each_folder_has_one_owner_of_its_files():
    """Only RunDir names a run's result.json, only CalibrationDir a calibration's files
    (calibration.json, journal.jsonl; result.json only to recognise an old folder)."""
    owners = {
        "result.json": {"run/rundir.py", "calibrate/record/folder.py"},
        "calibration.json": {"calibrate/record/folder.py"},
        "journal.jsonl": {"calibrate/record/folder.py"},
    }
    for name, allowed in owners.items():
        named = re.compile(rf"[\"']{re.escape(name)}[\"']")  # as a string literal
        users = {p.relative_to(LIBRARY).as_posix() for p in _library_files()
                 if named.search(p.read_text())}  # fmt: skip
        assert users <= allowed, (name, users - allowed)


def test_no_key_value_text_is_built_inside_the_library():
    """A calibration point or study setting is a typed edit (Case.with_values), never
    ``key.path=value`` text; only the command line's --set language parses such text."""
    built = re.compile(r"f\"[a-z_]+(\.[a-z_]+)*=\{")
    offenders = [
        f"{p.relative_to(LIBRARY)}:{i}"
        for p in _library_files()
        for i, line in enumerate(p.read_text().splitlines(), start=1)
        if built.search(line)
    ]
    assert offenders == []
    # who may parse such text is an import contract (tests/test_architecture.py)
