"""The examples shipped in docs/examples/ (`make examples`, a smoke calibration) are what
the current code writes: the summary reads back under today's schema and bounds, the
material card has today's keys, lines and version, and the report names this demcal.
When one of these fails, run `make examples` and commit what it writes."""

from __future__ import annotations

import json
from pathlib import Path

from demcal import __version__
from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.point import Point
from demcal.calibrate.outputs.material_card import material_lines
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import targets_shown
from demcal.case import load_case

from .conftest import CASES, ROOT
from .fake_calibration import fake_run

EXAMPLES = ROOT / "docs" / "examples"


def test_the_example_summary_reads_back_under_todays_schema_and_bounds():
    summary = CalibrationDir(EXAMPLES).read_summary()  # version, checksum and model
    settings = load_case(CASES / "smoke.yaml").calibration
    assert summary.case == "smoke" and summary.status == "converged"
    assert settings.mu_s_min <= summary.mu_s_pp <= settings.mu_s_max
    assert summary.mu_s_pw <= settings.mu_s_max


def test_the_example_material_card_is_what_the_code_writes_today(tmp_path: Path):
    shipped = json.loads((EXAMPLES / "material.json").read_text())
    out = tmp_path / "cal"
    calibrate(
        CalibrationRequest(load_case(CASES / "smoke.yaml"), 16.0, out_dir=out, pictures=False),
        run_point=fake_run,
    )
    fresh = json.loads((out / "material.json").read_text())
    assert set(shipped) == set(fresh)
    assert set(shipped["liggghts"]) == set(fresh["liggghts"])
    assert shipped["versions"]["demcal"] == __version__
    # the card's deck lines, as today's code renders the answer
    summary = CalibrationDir(EXAMPLES).read_summary()
    case = FrictionCase(load_case(CASES / "smoke.yaml")).case_at(
        Point.of(summary.mu_s_pp, summary.mu_r_pp)
    )
    deck_lines = [
        line for line in material_lines(case, "x").splitlines() if not line.startswith("#")
    ]
    card = (EXAMPLES / "material.liggghts").read_text().splitlines()
    assert [line for line in card if not line.startswith("#")] == deck_lines
    assert f"(demcal {__version__})" in card[0]


def test_the_example_report_names_this_demcal_and_its_answer():
    page = (EXAMPLES / "calibration_report.html").read_text(encoding="utf-8")
    summary = CalibrationDir(EXAMPLES).read_summary()
    assert f"demcal {__version__}" in page
    # the title names the target as every output does (targets_shown: "β 16°")
    assert f"Calibration of smoke to {targets_shown(summary)}: {summary.status}" in page


def test_the_readme_case_is_a_case_that_passes_its_checks(tmp_path: Path):
    import re

    from demcal.scene.checks import pre_run_checks
    from demcal.scene.plan import plan_scene

    text = (ROOT / "README.md").read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S)
    assert block is not None
    path = tmp_path / "readme_case.yaml"
    path.write_text(block.group(1))
    case = load_case(path)
    checks = pre_run_checks(plan_scene(case), case.bed_volume_m3)
    assert all(c.verdict != "fail" for c in checks), checks
    # and in the shear cell, as the README runs it with --set scene=shear_cell
    from demcal.scene.scenes import case_pre_run_checks

    sheared = case_pre_run_checks(case.with_values({"scene": "shear_cell"}))
    assert all(c.verdict == "pass" for c in sheared), sheared
