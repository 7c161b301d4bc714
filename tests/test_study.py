import csv
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from demcal.case import load_case
from demcal.case.overrides import parse_vary
from demcal.cli import app
from demcal.core.errors import CaseError
from demcal.report.html import write_report
from demcal.run.executor import LocalExecutor
from demcal.studies.study import make_points
from demcal.studies.sweep import sweep

from .conftest import CASES
from .fake_calibration import fake_result
from .pictures import Page


def test_parse_vary():
    assert parse_vary("run.seed=1,2, 3") == ("run.seed", [1, 2, 3])  # read as YAML
    assert parse_vary("run.snapshot_interval_s=null,0.1") == (
        "run.snapshot_interval_s",
        [None, 0.1],
    )
    with pytest.raises(CaseError, match="KEY=V1"):
        parse_vary("run.seed")


def test_invalid_values_are_refused_before_anything_runs(tmp_path: Path):
    case = load_case(CASES / "smoke.yaml")
    calls = []
    with pytest.raises(CaseError, match="poisson_ratio"):
        sweep(
            case, [("material.elastic.poisson_ratio", [0.3, 0.7])], 1, LocalExecutor(calls.append)
        )
    assert calls == []


def test_points_have_their_seeds():
    (point,) = make_points(load_case(CASES / "smoke.yaml"), "particles.density_kg_m3", [5000], 3)
    assert [c.run.seed for c in point.cases] == [1, 2, 3]
    assert {c.particles.density_kg_m3 for c in point.cases} == {5000.0}


def test_sweep_command_with_the_real_liggghts(smoke_run, tmp_path: Path):
    runs = Path(smoke_run.run_dir).parent  # static friction 0.4, seed 1 is cached
    result = CliRunner().invoke(
        app,
        [
            "study", "sweep", str(CASES / "smoke.yaml"), "--vary",
            "material.static_friction.pp=0.4,0.2", "--seeds", "1", "--out", str(tmp_path / "s"),
            "--runs", str(runs), "--json",
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)
    assert [r["value"] for r in rows] == [0.4, 0.2]
    assert rows[0]["beta_mean"] == pytest.approx(smoke_run.beta)
    assert all(json.loads(r["statuses"]) == {"ok": 1} for r in rows)
    assert rows[1]["beta_mean"] < rows[0]["beta_mean"]  # less friction, lower heap
    assert rows[0]["beta_fit_error"] == pytest.approx(smoke_run.beta_fit_stderr)  # 1 seed
    assert rows[0]["beta_error"] is None  # no seed scatter from one seed: no E
    with open(tmp_path / "s" / "sweep.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 2
    assert (tmp_path / "s" / "sweep.png").stat().st_size > 10_000


def _fake(beta_by_dt):
    def run(case):
        beta = beta_by_dt[case.run.time_step_fraction] + 0.5 * (case.run.seed - 1.5)
        return fake_result(case, beta=beta, wall_time_s=1 / case.run.time_step_fraction)

    return run


def test_fidelity_arithmetic_and_the_cheapest_setting():
    from demcal.studies.fidelity import cheapest_within_scatter, fidelity

    knobs = {"run.time_step_fraction": ([0.1, 0.2, 0.4], 0.1)}
    # the case as given runs at 0.4: the default row is judged like any other
    case = load_case(CASES / "smoke.yaml", ["run.time_step_fraction=0.4"])
    table, ref = fidelity(
        case, 2, LocalExecutor(_fake({0.1: 30.0, 0.2: 30.2, 0.4: 35.0})), knobs=knobs,
    )  # fmt: skip
    assert ref.beta.n == 4 and ref.beta.mean == pytest.approx(30.0 + 0.5)
    default = table.iloc[0]
    assert (default["knob"], default["value"], default["n_seeds"]) == ("default", "as given", 4)
    assert default["error_deg"] == pytest.approx(5.0)  # seeds 1-4 as the reference's
    errors = dict(zip(table["value"][1:], table["error_deg"][1:], strict=True))
    # the reference has seeds 1-4 (mean offset +0.5), the others seeds 1-2 (offset 0)
    assert errors[0.2] == pytest.approx(0.3) and errors[0.4] == pytest.approx(4.5)
    best = cheapest_within_scatter(table, ref)
    assert best["value"] == 0.2  # 0.4 is faster but 5° off; 0.2 is within the scatter
    # more seeds for the two rows every other is judged against, the others keep theirs
    table, ref = fidelity(
        case, 2, LocalExecutor(_fake({0.1: 30.0, 0.2: 30.2, 0.4: 35.0})), knobs=knobs,
        reference_seeds=6,
    )  # fmt: skip
    assert ref.beta.n == 6 and list(table["n_seeds"]) == [6, 2, 2, 2]


def test_fidelity_with_the_real_liggghts(smoke_run, tmp_path: Path):
    runs = Path(smoke_run.run_dir).parent
    result = CliRunner().invoke(
        app,
        [
            "study", "fidelity", str(CASES / "smoke.yaml"), "--seeds", "1",
            "--knob", "run.time_step_fraction=0.4,0.5", "--out", str(tmp_path / "f"),
            "--runs", str(runs), "--json",
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["reference"]["n_seeds"] == 2
    assert [r["value"] for r in data["rows"]] == ["as given", 0.4, 0.5]
    _, slow, fast = data["rows"]
    assert fast["steps"] < slow["steps"]  # a longer time step takes fewer steps
    for name in ("fidelity.csv", "fidelity.md", "fidelity.png", "study.json"):
        assert (tmp_path / "f" / name).stat().st_size > 0
    page = Page(write_report(tmp_path / "f").read_text(encoding="utf-8"))
    assert page.title == "Fidelity study of smoke"
    assert len(page.png_images()) == 1
    knob = "run.time_step_fraction"
    assert [row[:2] for row in page.tables[0][1:]] == [
        ["default", "as given"],
        [knob, "0.4"],
        [knob, "0.5"],
    ]
    # every run: the reference's 2 seeds, the default's 2 and 1 each
    assert len(page.tables[1]) == 1 + 6


def test_a_fidelity_reference_without_an_ok_run_reads_back(tmp_path: Path):
    # its mean was NaN, written as null: the typed record takes it, the page says "—"

    from demcal.report.html import write_report

    from .study_records import sealed_study

    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "fidelity.csv").write_text("knob,value,beta_mean\nreference,,\n")
    reference = {"n_seeds": 0, "beta_mean": None, "beta_stderr": None, "beta_sd": None,
                 "wall_time_s": None, "statuses": '{"failed": 3}'}  # fmt: skip
    sealed_study(folder, "fidelity", reference=reference)
    page = write_report(folder).read_text(encoding="utf-8")
    assert "Reference (most careful setting, 0 seeds): β = — ± —°" in page
