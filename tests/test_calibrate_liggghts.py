"""A real calibration with LIGGGHTS: cases/smoke.yaml to a few degrees above its baseline."""

import csv
import dataclasses
import json
from pathlib import Path

from demcal.calibrate.record.journal import Journal


def test_smoke_calibration_reaches_its_target(smoke_calibration):
    request, summary = smoke_calibration["request"], smoke_calibration["summary"]
    assert summary.status == "converged", summary.message
    assert abs(summary.beta - request.target) <= summary.tolerance_deg
    assert summary.n_seeds >= 3
    assert summary.mu_s_pp > 0.4 or summary.mu_r_pp > 0.05e-3  # friction was raised
    assert 0 < summary.runs <= 24
    runs = Journal(request.out_dir / "journal.jsonl").runs()
    assert runs[0].cached is True  # the start point's first seed came from the cache
    assert all(r.run_dir and Path(r.run_dir).is_dir() for r in runs)  # the shared run folders


def test_smoke_calibration_is_bounded_and_writes_its_valley_and_card(smoke_calibration):
    request, summary = smoke_calibration["request"], smoke_calibration["summary"]
    out = request.out_dir
    card = json.loads((out / "material.json").read_text())
    liggghts = card["liggghts"]
    frictions = [*liggghts["coefficientFriction"], *liggghts["coefficientRollingFriction"]]
    assert max(frictions) <= 1.0 and summary.mu_s_pw == 0.6  # the thesis's wall rule
    assert card["versions"]["liggghts"] and card["seeds"]
    rows = list(csv.DictReader((out / "valley.csv").open()))
    assert len(rows) >= 3
    checked = [r for r in rows if r["role"] == "valley" and r["check"] != "not run"]
    # two points checked by real runs: each confirmed or refuted by the angles of the
    # seeds that left a heap (a seed whose bed left none, and its retry, give no angle)
    assert len(checked) == 2
    assert all(r["check"] in ("confirmed", "refuted") and int(r["seeds"]) >= 1 for r in checked)
    assert "pair_style      gran" in (out / "material.liggghts").read_text()


def test_smoke_joint_calibration_reads_both_numbers_off_real_runs(smoke_calibration, shared_runs):
    """A calibration to β and the settled bed's bulk density on LIGGGHTS: its runs carry
    both numbers, and its summary states a verdict on whether they pin the pair (a
    budget of 5 runs: the design's first three pairs, then the verdict from them)."""
    import numpy as np

    from demcal.calibrate.drivers.calibration import calibrate
    from demcal.calibrate.inputs.request import SecondTarget

    request, summary = smoke_calibration["request"], smoke_calibration["summary"]
    answer = [
        r
        for r in Journal(request.out_dir / "journal.jsonl").runs()
        if r.ok and (r.mu_s, r.mu_r) == (summary.mu_s_pp, summary.mu_r_pp)
    ]
    density = float(np.mean([r.bed_bulk_density_kg_m3 for r in answer]))
    joint = dataclasses.replace(
        request,
        case=request.case.with_values({"calibration.max_runs": 5}),
        out_dir=request.out_dir.parent / "joint",
        second=SecondTarget("bed_bulk_density_kg_m3", density),
    )
    found = calibrate(joint)
    assert found.status in ("converged", "not_identifiable", "budget_exhausted"), found.message
    assert found.runs <= 5
    runs = Journal(joint.out_dir / "journal.jsonl").runs()
    assert runs and all(0.3 < r.bed_porosity < 0.6 for r in runs if r.ok), found.message
    assert {t.observable for t in found.targets} == {"beta", "bed_bulk_density_kg_m3"}
    assert found.identifiability is not None
    assert 0.0 <= found.identifiability.crossing_angle_deg <= 90.0
