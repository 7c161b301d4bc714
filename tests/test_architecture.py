"""The stages' import contracts (pyproject.toml, docs/architecture.md) are held by
import-linter: the tree as it is keeps them, and one upward import breaks them."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROOT

LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint(tree: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LINT_IMPORTS), str(tree / "pyproject.toml"), "--no-cache"],
        cwd=tree,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=120,
    )


def _copy(tmp_path: Path) -> Path:
    tree = tmp_path / "tree"
    shutil.copytree(ROOT / "demcal", tree / "demcal", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tree / "pyproject.toml")
    return tree


def test_the_tree_keeps_its_contracts(tmp_path: Path):
    result = _lint(_copy(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


# (the module an import is planted in, the import, the contract it breaks)
PLANTED = [
    ("core/errors.py", "from demcal.calibrate import ladder", "stages import downward only"),
    (
        "calibrate/surrogate/valley.py",
        "from demcal.run.result import RunResult",
        "the ladder and the surrogate are pure models: they run nothing and keep nothing",
    ),
    (
        "calibrate/ladder/rungs.py",
        "from demcal.calibrate.record.journal import Journal",
        "the ladder and the surrogate are pure models: they run nothing and keep nothing",
    ),
    (
        "calibrate/record/summary.py",
        "from demcal.calibrate.outputs import material_card",
        "a calibration's stages import downward only",
    ),
    (
        "studies/study.py",
        "from demcal.studies.validation import tables",
        "the studies import downward only",
    ),
    (
        "run/runner.py",
        "from demcal.case.overrides import apply_override",
        "only the loader and the command line speak the --set language (key=value text)",
    ),
]


@pytest.mark.parametrize(("module", "line", "contract"), PLANTED, ids=[p[0] for p in PLANTED])
def test_a_planted_import_breaks_its_contract(tmp_path: Path, module, line, contract):
    # an upward import (between stages, and inside calibrate/), a surrogate that reads
    # runs, a ladder that keeps a journal, a run that parses --set text
    tree = _copy(tmp_path)
    path = tree / "demcal" / module
    path.write_text(path.read_text() + f"\n{line}\n")
    result = _lint(tree)
    assert result.returncode != 0
    assert f"{contract} BROKEN" in result.stdout
