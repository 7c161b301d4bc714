import csv
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from demcal.case import read_case_data
from demcal.cli import app
from demcal.errors import CaseError
from demcal.study import make_points, parse_vary, sweep

from .conftest import CASES


def test_parse_vary():
    assert parse_vary("run.seed=1,2, 3") == ("run.seed", ["1", "2", "3"])
    with pytest.raises(CaseError, match="KEY=V1"):
        parse_vary("run.seed")


def test_invalid_values_are_refused_before_anything_runs(tmp_path: Path):
    data = read_case_data(CASES / "smoke.yaml")
    calls = []
    with pytest.raises(CaseError, match="poisson_ratio"):
        sweep(
            data, "smoke", [("material.elastic.poisson_ratio", ["0.3", "0.7"])], 1, tmp_path,
            run=lambda case: calls.append(case),
        )  # fmt: skip
    assert calls == []


def test_points_have_their_seeds():
    data = read_case_data(CASES / "smoke.yaml")
    (point,) = make_points(data, "smoke", "particles.density_kg_m3", ["5000"], 3)
    assert [c.run.seed for c in point.cases] == [1, 2, 3]
    assert {c.particles.density_kg_m3 for c in point.cases} == {5000.0}


def test_sweep_command_with_the_real_liggghts(smoke_run, tmp_path: Path):
    runs = Path(smoke_run["run_dir"]).parent  # static friction 0.4, seed 1 is cached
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
    assert rows[0]["beta_mean"] == pytest.approx(smoke_run["beta"])
    assert all(json.loads(r["statuses"]) == {"ok": 1} for r in rows)
    assert rows[1]["beta_mean"] < rows[0]["beta_mean"]  # less friction, lower heap
    with open(tmp_path / "s" / "sweep.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 2
    assert (tmp_path / "s" / "sweep.png").stat().st_size > 10_000
