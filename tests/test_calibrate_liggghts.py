"""A real calibration with LIGGGHTS: cases/smoke.yaml to a few degrees above its baseline."""

from pathlib import Path

from demcal.journal import Journal


def test_smoke_calibration_reaches_its_target(smoke_calibration):
    request, summary = smoke_calibration["request"], smoke_calibration["summary"]
    assert summary["status"] == "converged", summary["message"]
    assert abs(summary["beta"] - request.target) <= summary["tolerance_deg"]
    assert summary["n_seeds"] >= 3
    assert summary["mu_s_pp"] > 0.4 or summary["mu_r_pp"] > 0.05e-3  # friction was raised
    assert 0 < summary["runs"] <= 24
    _, records = Journal(request.out_dir / "journal.jsonl").read()
    assert records[0]["cached"] is True  # the start point's first seed came from the cache
    assert all(Path(r["run_dir"]).is_dir() for r in records)  # the shared run directories
