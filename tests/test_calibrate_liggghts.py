"""A real calibration with LIGGGHTS: cases/smoke.yaml to a few degrees above its baseline."""

from pathlib import Path

from demcal.calibration import CalibrationRequest, calibrate
from demcal.journal import Journal

from .conftest import CASES


def test_smoke_calibration_reaches_its_target(smoke_run, tmp_path: Path):
    target = round(smoke_run["beta"] + 4.0, 1)
    runs = Path(smoke_run["run_dir"]).parent  # the start point's seed 1 is already there
    request = CalibrationRequest(
        case_path=CASES / "smoke.yaml",
        target=target,
        out_dir=tmp_path / "cal",
        runs_dir=runs,
        overrides=(
            "calibration.replicates=2",
            "calibration.confirm_seeds=3",
            "calibration.max_runs=24",
        ),
        jobs=2,
    )
    summary = calibrate(request)
    assert summary["status"] == "converged", summary["message"]
    assert abs(summary["beta"] - target) <= summary["tolerance_deg"]
    assert summary["n_seeds"] >= 3
    assert summary["mu_s_pp"] > 0.4 or summary["mu_r_pp"] > 0.05e-3  # friction was raised
    assert 0 < summary["runs"] <= 24
    _, records = Journal(tmp_path / "cal" / "journal.jsonl").read()
    assert records[0]["cached"] is True  # the start point's first seed came from the cache
    assert all(Path(r["run_dir"]).is_dir() for r in records)  # the shared run directories
