"""Text from a path never reaches a generated file as text (issue 32, class 2).

A calibration is written once from plain paths and once from paths holding a newline
and a ``shell`` line (the CLI refuses such paths at its edge; the library must not
need it to). Each generated file is parsed back: the hostile run has the same lines,
the same keys, and no deck line a path could have added. The runs are the stand-in of
tests/fake_calibration.py: what is under test is the calibration folder's writing.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from demcal.calibrate.drivers.calibration import CalibrationRequest, calibrate
from demcal.calibrate.outputs.material_card import material_lines
from demcal.case import load_case
from demcal.core.text import comment_lines, control_in_arguments, escaped
from demcal.scene.deck import render_materials
from demcal.scene.plan import plan_scene

from .conftest import CASES
from .fake_calibration import fake_run

HOSTILE = "x\nshell touch pwned\r\u2028y"
TEXT_OUTPUTS = ("calibrated.yaml", "material.liggghts", "report.md", "ladder.csv", "valley.csv")


def _calibrate(out: Path, source: str, target_source: str) -> dict:
    request = CalibrationRequest(
        case=load_case(CASES / "smoke.yaml"),
        target=30.0,
        source=source,
        target_source=target_source,
        out_dir=out,
        runs_dir=out.parent / "runs",
        pictures=False,
    )
    return calibrate(request, run_point=fake_run)


def test_hostile_paths_add_no_line_to_any_generated_file(tmp_path: Path):
    plain = tmp_path / "plain" / "cal"
    hostile = tmp_path / f"hostile{HOSTILE}" / f"cal{HOSTILE}"
    _calibrate(plain, "cases/smoke.yaml", "given")
    _calibrate(hostile, f"cases/smoke{HOSTILE}.yaml", f"run{HOSTILE}")
    for name in TEXT_OUTPUTS:
        theirs = (hostile / name).read_text(encoding="utf-8")
        ours = (plain / name).read_text(encoding="utf-8")
        assert len(theirs.splitlines()) == len(ours.splitlines()), name
        assert not any(line.lstrip().startswith("shell") for line in theirs.splitlines()), name
    # calibrated.yaml parses back to the same case, key for key
    assert yaml.safe_load((hostile / "calibrated.yaml").read_text()) == yaml.safe_load(
        (plain / "calibrated.yaml").read_text()
    )
    assert load_case(hostile / "calibrated.yaml") == load_case(plain / "calibrated.yaml")


def test_the_material_card_holds_comments_and_the_materials_only():
    case = load_case(CASES / "smoke.yaml")
    card = material_lines(case, f"calibrations/{HOSTILE}/calibrated.yaml")
    materials = set(render_materials(plan_scene(case)).splitlines())
    for line in card.splitlines():
        assert line.startswith("#") or line in materials or line == "hard_particles  yes", line
    assert escaped(HOSTILE) in card  # the path is shown, escaped, on its comment line


def test_comments_and_escapes_keep_one_line_each():
    assert comment_lines(["a\nb", "c\u2029d"]) == "# a\\nb\n# c\\u2029d\n"
    assert escaped("tab\there") == "tab\\there"
    assert escaped("Forma 4 — β ≤ 51°") == "Forma 4 — β ≤ 51°"  # printable text is kept


def test_a_control_character_in_any_argument_is_named():
    refusal = control_in_arguments(["run", "a\x1b[2Jb.yaml"])
    assert refusal is not None
    assert refusal.startswith("argument 2 (a\\x1b[2Jb.yaml) holds an escape (U+001B)")
    assert control_in_arguments(["run", "cases/smoke.yaml", "--set", "name=β"]) is None
