"""Hostile input IV (issue 43): each class held at its root. Inputs here differ from the
issue's examples on purpose: the mechanism, not the example, is under test."""

from __future__ import annotations

import dataclasses
import fcntl
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from demcal.calibrate.drivers.calibration import calibrate
from demcal.calibrate.drivers.many import calibrate_targets, target_dir
from demcal.calibrate.inputs.request import CalibrationRequest, SecondTarget
from demcal.calibrate.record.journal import Journal, JournalHeader, RunRecord
from demcal.case import load_case
from demcal.cli import app
from demcal.core.errors import DemcalError, MeasureError, ReadError, SetupError
from demcal.core.folders import check_folder, make_folder
from demcal.core.locks import LOCK_NAME
from demcal.core.numbers import parse_count, parse_number, parse_numbers
from demcal.measure.bodies import body_ids
from demcal.measure.dump import parse_dump
from demcal.scene.grain import pp_rolling_in_convention
from demcal.studies.sensitivity.study import DEFAULT_MU_R_LIGGGHTS, default_mu_r
from demcal.studies.validation.tables import zhou_ranges

from .conftest import CASES, REFERENCE
from .fake_calibration import calibration_request, fake_run
from .fake_joint import ModelMaterial
from .study_records import sealed_study
from .test_hostile_inputs import assert_one_line

runner = CliRunner()
SMOKE = str(CASES / "smoke.yaml")
ZHOU_CSV = REFERENCE / "zhou2002_dem_parameters.csv"


class Counting:
    """A run function that counts its calls (a refusal before work calls it never)."""

    def __init__(self, run=fake_run) -> None:
        self.calls, self.run = 0, run

    def __call__(self, case):
        self.calls += 1
        return self.run(case)


def _request(tmp_path: Path, target: float = 30.0, **kw) -> CalibrationRequest:
    return calibration_request(tmp_path, target, **kw)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


# 1. A finished answer is kept on re-run ------------------------------------------------


@pytest.mark.parametrize("joint", [False, True], ids=["one target", "two targets"])
def test_a_finished_calibration_asked_again_runs_and_writes_nothing(tmp_path, joint):
    material = ModelMaterial()
    second = SecondTarget("bed_bulk_density_kg_m3", material.rho(0.35, 0.12)) if joint else None
    target = material.beta(0.35, 0.12) if joint else 33.0
    run = Counting(material.run if joint else fake_run)
    first = calibrate(_request(tmp_path, target, second=second), run_point=run)
    assert first.status in ("converged", "not_identifiable", "unreachable"), first.message
    before, calls = _snapshot(tmp_path / "cal"), run.calls
    said: list[str] = []
    again = calibrate(_request(tmp_path, target, second=second), said.append, run_point=run)
    assert again == first
    assert run.calls == calls  # nothing run, not even from the cache
    assert _snapshot(tmp_path / "cal") == before  # nothing written
    assert any("finished already" in line for line in said)


def test_a_finished_calibration_with_a_larger_budget_goes_on(tmp_path):
    small = dataclasses.replace(
        _request(tmp_path, 33.0), case=load_case("thesis_spheres", ["calibration.max_runs=2"])
    )
    first = calibrate(small, run_point=fake_run)
    assert first.status == "budget_exhausted"
    more = calibrate(_request(tmp_path, 33.0), run_point=fake_run)
    assert more.runs > first.runs


# 2 and 12. Every output, lock and option is checked before the first run ------------------


def test_a_held_lock_of_a_later_target_is_found_before_the_first_target_runs(tmp_path):
    out = tmp_path / "cal"
    held = target_dir(out, 40.0)
    held.mkdir(parents=True)
    fd = os.open(held / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(fd, fcntl.LOCK_EX)
    run = Counting()
    try:
        with pytest.raises(SetupError, match="another demcal is running"):
            calibrate_targets(_request(tmp_path), [30.0, 40.0], run_point=run)
    finally:
        os.close(fd)
    assert run.calls == 0
    assert not target_dir(out, 30.0).exists()


@pytest.mark.parametrize("name", ["material.json", "valley.csv", "calibrated.yaml"])
def test_an_output_name_that_is_a_folder_is_refused_before_any_run(tmp_path, name):
    (tmp_path / "cal" / name).mkdir(parents=True)
    run = Counting()
    with pytest.raises(DemcalError, match=re.escape(name)):
        calibrate(_request(tmp_path), run_point=run)
    assert run.calls == 0
    assert sorted(p.name for p in (tmp_path / "cal").iterdir()) == [name]


def test_fresh_over_a_planted_output_keeps_the_journal(tmp_path):
    calibrate(_request(tmp_path, 33.0), run_point=fake_run)
    journal = (tmp_path / "cal" / "journal.jsonl").read_bytes()
    (tmp_path / "cal" / "ladder.csv").unlink()
    (tmp_path / "cal" / "ladder.csv").mkdir()
    with pytest.raises(DemcalError, match=r"ladder\.csv"):
        calibrate(_request(tmp_path, 33.0, fresh=True), run_point=fake_run)
    assert (tmp_path / "cal" / "journal.jsonl").read_bytes() == journal


def test_a_refused_resume_of_another_case_leaves_no_lock(tmp_path):
    folder = tmp_path / "cal"
    folder.mkdir()
    Journal(folder / "journal.jsonl").append(JournalHeader(case_sha256="1" * 64, target=30.0))
    with pytest.raises(DemcalError, match="belongs to another calibration"):
        calibrate(_request(tmp_path), run_point=fake_run)
    assert sorted(p.name for p in folder.iterdir()) == ["journal.jsonl"]


def test_a_run_whose_result_name_is_a_folder_is_refused_before_liggghts(tmp_path):
    from demcal.run.rundir import RunDir
    from demcal.scene.deck import render_run
    from demcal.scene.plan import plan_scene

    case = load_case(SMOKE)
    folder = RunDir.of(render_run(plan_scene(case)), tmp_path / "runs")
    (folder.result_path).mkdir(parents=True)
    result = runner.invoke(app, ["run", SMOKE, "--out", str(tmp_path / "runs")])
    assert_one_line(result, "result.json a folder", "result.json")
    assert not (folder.path / "log.liggghts").exists()  # LIGGGHTS never started


def test_sensitivity_refuses_a_planted_docs_page_before_its_grid(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("docs/two_observables.md").mkdir(parents=True)
    result = runner.invoke(
        app, ["study", "sensitivity", SMOKE, "--docs", "docs", "--runs", "r", "--out", "s"]
    )
    assert_one_line(result, "planted page", "two_observables.md")
    assert not Path("r").exists() and not Path("s").exists()


def test_validate_refuses_a_docs_folder_that_is_a_file_before_any_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("notes").write_text("mine\n")
    argv = ["study", "validate", "--zhou", str(ZHOU_CSV), "--docs", "notes", "--runs", "r"]
    assert_one_line(runner.invoke(app, argv), "docs a file", "notes")
    assert not Path("r").exists()


# 3. Every count that sets the work has a bound ----------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["study", "fidelity", SMOKE, "--reference-seeds", "5000"],
        ["study", "fidelity", SMOKE, "--seeds", "101"],
        ["calibrate", SMOKE, "--target", "20", "--replicates", "51"],
        ["calibrate", SMOKE, "--target", "20", "--max-runs", "10001"],
        ["calibrate", SMOKE, "--target", "20", "--jobs", "99999"],
        ["study", "sweep", SMOKE, "--vary", "run.seed=" + ",".join(map(str, range(1, 30)))],
    ],
    ids=["reference seeds", "fidelity seeds", "replicates", "max runs", "jobs", "sweep values"],
)
def test_counts_past_their_bound_are_refused_at_once(tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, argv)
    assert result.exit_code == 2, result.output
    assert len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_library_caller_meets_the_same_seed_bound():
    from demcal.studies.study import seeded_point

    with pytest.raises(DemcalError, match="seeds"):
        seeded_point(load_case(SMOKE), "k", 1, 10**7)


# 4. Tables and configuration that would crash ----------------------------------------------


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("symbol,variable\nd,diameter\n", "no column angle_range_deg"),
        (ZHOU_CSV.read_text().replace("28 to 19", "28 to x"), "lacks an angle range"),
        ("\n\n", "not Zhou's parameter table"),
        ("symbol,variable,angle_range_deg\nd,diameter,38.1.2 to 28\n", "lacks an angle range"),
    ],
    ids=["a column missing", "a range unreadable", "blank", "a malformed number"],
)
def test_a_bad_zhou_table_is_one_line_before_anything_runs(tmp_path, text, says):
    from demcal.studies.validation.published import ZHOU_SWEEPS

    path = tmp_path / "z.csv"
    path.write_text(text)
    with pytest.raises(ReadError, match=says):
        zhou_ranges(path, list(ZHOU_SWEEPS))


def test_a_broken_dask_configuration_is_one_line(tmp_path, monkeypatch):
    (tmp_path / "dask.yaml").write_text("distributed: {scheduler: [\n")
    monkeypatch.chdir(tmp_path)
    argv = [sys.executable, "-m", "demcal", "study", "sweep", SMOKE, "--vary", "run.seed=1,2"]
    argv += ["--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"]
    env = {**os.environ, "DASK_CONFIG": str(tmp_path / "dask.yaml")}
    done = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().count("\n") == 0 and "DASK_CONFIG" in done.stderr
    assert "Traceback" not in done.stderr


# 5. Paths through links -------------------------------------------------------------------


def test_a_dangling_link_inside_a_path_is_never_followed(tmp_path):
    target = tmp_path / "elsewhere" / "deep"
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "link").symlink_to(target)
    with pytest.raises(SetupError, match="does not exist"):
        make_folder(tmp_path / "a" / "link" / "b" / "c", "run folder")
    assert not (tmp_path / "elsewhere").exists()


def test_a_link_to_an_existing_folder_is_the_users_layout(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "alias").symlink_to(tmp_path / "real")
    made = make_folder(tmp_path / "alias" / "x" / "y", "output folder")
    assert (tmp_path / "real" / "x" / "y").is_dir() and made == tmp_path / "alias" / "x" / "y"


def test_a_loop_of_links_is_one_line_on_every_command(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.symlink("b", "a")
    os.symlink("a", "b")
    with pytest.raises(SetupError, match="loop"):
        check_folder(Path("a/x"), "runs folder")
    for argv in (
        ["run", SMOKE, "--out", "a/runs"],
        ["study", "sweep", SMOKE, "--vary", "run.seed=1,2", "--out", "b/s"],
        ["calibrate", SMOKE, "--target", "20", "--out", "cal", "--runs", "a/r"],
    ):
        assert_one_line(runner.invoke(app, argv), " ".join(argv), "loop of symbolic links")
    assert sorted(os.listdir()) == ["a", "b"]


# 6. Full disk: every writer atomic, and it names its file -------------------------------------


def test_init_under_a_file_size_limit_names_the_file_and_leaves_nothing(tmp_path):
    script = f"ulimit -f 1; exec {sys.executable} -m demcal init mine.yaml"
    done = subprocess.run(["bash", "-c", script], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "mine.yaml" in done.stderr and "Traceback" not in done.stderr
    assert list(tmp_path.iterdir()) == []  # no truncated case, no temporary
    again = subprocess.run([sys.executable, "-m", "demcal", "init", "mine.yaml"], cwd=tmp_path)
    assert again.returncode == 0  # and the name is free


@pytest.mark.liggghts
def test_export_under_a_file_size_limit_fails_in_one_line(smoke_run, tmp_path):
    script = f"ulimit -f 4; exec {sys.executable} -m demcal export {smoke_run.run_dir} --out vtk"
    done = subprocess.run(["bash", "-c", script], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert ".vtp: cannot write it" in done.stderr
    assert [p.name for p in (tmp_path / "vtk").rglob("*") if p.is_file()] == []


# 7. Ids read, never trusted ---------------------------------------------------------------


def _dump(rows: list[tuple[float, ...]], columns: str) -> str:
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(rows)), "ITEM: BOX BOUNDS"]
    head += ["-1 1", "-1 1", "-1 1", f"ITEM: ATOMS {columns}"]
    return "\n".join(head + [" ".join(f"{v:g}" for v in r) for r in rows]) + "\n"


def _clumps(n: int, mol_of) -> str:
    """n two-sphere clumps (members 0.6 r apart), apart from each other."""
    rows = []
    for k in range(n):
        for m in (0, 1):
            rows.append((2 * k + m + 1, mol_of(k, m), 0.05 * k, 0.0, 0.003 * m, 0.005))
    return _dump(rows, "id mol x y z radius")


def test_a_dump_with_a_repeated_atom_id_is_refused():
    text = _clumps(5, lambda k, m: k + 1).replace("\n3 ", "\n1 ", 1)
    with pytest.raises(MeasureError, match="appear more than once"):
        body_ids(parse_dump(text)[0], 2, "d")


@pytest.mark.parametrize(
    ("mol_of", "per_body", "says"),
    [
        (lambda k, m: 7, 2, "make bodies of 20"),  # every sphere in one body
        (lambda k, m: 2 * k + m + 1, 2, "make bodies of 1"),  # a body per sphere
        (lambda k, m: k // 2 + 1, None, "one shape's"),  # bodies of 4 and 2, no case
        (lambda k, m: 2 * k + m + 1, None, "overlap as a clump's members"),
    ],
    ids=["one body", "a body per sphere", "mixed sizes", "hidden clumps without a case"],
)
def test_mol_ids_that_do_not_fit_the_shape_are_refused(mol_of, per_body, says):
    snapshot = parse_dump(_clumps(10 if per_body else 5, mol_of))[0]
    with pytest.raises(MeasureError, match=says):
        body_ids(snapshot, per_body, "d")


def test_consistent_mol_ids_are_the_bodies():
    snapshot = parse_dump(_clumps(6, lambda k, m: 100 + k))[0]
    bodies = body_ids(snapshot, 2, "d")
    assert bodies is not None and len(np.unique(bodies)) == 6


# 8. One number parser ---------------------------------------------------------------------


@pytest.mark.parametrize("text", ["1_0", " 1", "0x1f", "1e", "--2", ".", "inf", "NaN", "", "1,5"])
def test_the_number_parser_takes_only_plain_decimals(text):
    with pytest.raises(ValueError, match="not a"):
        parse_number(text)


@pytest.mark.parametrize("text", ["0.3,", ",0.3", "0.2;0.4", "0.2, ,0.4", "0.1,0.1,0.2"])
def test_the_list_parser_refuses_gaps_and_repeats(text):
    with pytest.raises(ValueError):
        parse_numbers(text)


@pytest.mark.parametrize(
    ("option", "value"),
    [("--tolerance", "0_5"), ("--porosity", "4e-1x"), ("--retained", ".5."), ("--jobs", "2.0")],
)
def test_every_numeric_option_goes_through_the_one_parser(tmp_path, monkeypatch, option, value):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["calibrate", SMOKE, "--target", "20", option, value])
    assert_one_line(result, option, option)
    assert list(tmp_path.iterdir()) == []


def test_counts_parse_alike():
    assert parse_count("+7") == 7
    with pytest.raises(ValueError, match="out of range"):
        parse_count("0")


# 9. Values read back pass the bounds of values typed -------------------------------------------


def test_a_forged_journal_pair_outside_the_bounds_is_refused_before_a_run(tmp_path):
    calibrate(_request(tmp_path, 33.0), run_point=fake_run)
    path = tmp_path / "cal" / "journal.jsonl"
    lines = path.read_text().splitlines()
    run = json.loads(next(line for line in lines if '"kind": "run"' in line))
    run.update(mu_s=7.5, point="7.5/0.05")
    RunRecord.model_validate(run)  # a line any calibration could hold
    path.write_text("\n".join([*lines, json.dumps(run)]) + "\n")
    counting = Counting()
    with pytest.raises(ReadError, match=r"μs 7\.5 lies outside"):
        calibrate(_request(tmp_path, 33.0, fresh=False), run_point=counting)
    assert counting.calls == 0


def test_a_forged_bed_density_above_the_solid_is_refused(tmp_path):
    material = ModelMaterial()
    second = SecondTarget("bed_bulk_density_kg_m3", material.rho(0.4, 0.1))
    calibrate(_request(tmp_path, material.beta(0.4, 0.1), second=second), run_point=material.run)
    path = tmp_path / "cal" / "journal.jsonl"
    lines = path.read_text().splitlines()
    i = next(i for i, line in enumerate(lines) if '"kind": "run"' in line)
    forged = json.loads(lines[i]) | {"bed_bulk_density_kg_m3": 2600.0}
    path.write_text("\n".join([*lines[:i], json.dumps(forged), *lines[i + 1 :]]) + "\n")
    with pytest.raises(ReadError, match="not below the grains' density"):
        calibrate(_request(tmp_path, material.beta(0.4, 0.1), second=second), run_point=fake_run)


@pytest.mark.parametrize("value", ["0.9", "2499", "5e3"])
def test_a_bulk_density_no_bed_can_have_is_refused(tmp_path, monkeypatch, value):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["calibrate", SMOKE, "--target", "20", "--bulk-density", value])
    assert_one_line(result, value, "bulk density in (")
    assert list(tmp_path.iterdir()) == []


# 10. Folders the docs say `demcal report` handles -----------------------------------------------


def test_report_of_a_several_targets_folder(tmp_path):
    calibrate_targets(_request(tmp_path), [28.0, 34.0], run_point=fake_run)
    page = runner.invoke(app, ["report", str(tmp_path / "cal")])
    assert page.exit_code == 0, page.output
    html = (tmp_path / "cal" / "report.html").read_text()
    assert "28°" in html and "34°" in html and "Target 34°" in html


def test_report_of_a_sensitivity_folder(tmp_path):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "sensitivity.csv").write_text("mu_s,mu_r,beta_mean\n0.2,0.05,30.1\n0.4,0.05,33\n")
    (folder / "two_observables.md").write_text("# Two observables\n\nverdict: none pins\n")
    sealed_study(folder, "sensitivity")
    page = runner.invoke(app, ["report", str(folder), "--out", str(tmp_path / "p.html")])
    assert page.exit_code == 0, page.output
    html = (tmp_path / "p.html").read_text()
    assert "verdict: none pins" in html and "30.1" in html


# 11. Defaults in the case's convention ---------------------------------------------------------


def test_the_sensitivity_default_grid_is_one_physical_grid_in_every_convention():
    length, coefficient = load_case(SMOKE), load_case("thesis_spheres")
    assert length.material.rolling_friction.convention == "length_m"
    assert default_mu_r(coefficient) == DEFAULT_MU_R_LIGGGHTS  # EDEM RVD is epsd2's own
    grid = default_mu_r(length)
    expected = [pp_rolling_in_convention(length, c) for c in DEFAULT_MU_R_LIGGGHTS]
    assert grid == pytest.approx(expected, rel=1e-3)
    assert max(grid) < 0.2 * length.particles.diameter_m  # lengths of a grain, not of cm


def test_a_forged_valley_point_outside_the_bounds_is_refused_before_a_run(tmp_path):
    from demcal.calibrate.record.journal import ValleyEntry
    from demcal.calibrate.surrogate.valley import ValleyPoint

    calibrate(_request(tmp_path, 33.0), run_point=fake_run)
    journal = Journal(tmp_path / "cal" / "journal.jsonl")
    point = ValleyPoint(mu_s=9.9, mu_r=0.1, beta_sd=1.0, mu_r_low=0.05, mu_r_high=0.2)
    journal.append(ValleyEntry(points=[point]))  # typed: a journal line any calibration may hold
    counting = Counting()
    with pytest.raises(ReadError, match=r"valley point at μs 9\.9 lies outside"):
        calibrate(_request(tmp_path, 33.0), run_point=counting)
    assert counting.calls == 0
