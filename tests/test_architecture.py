"""The stages' import contracts (pyproject.toml, docs/architecture.md) are held by
import-linter: the tree as it is keeps them, and one upward import breaks them."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from .conftest import ROOT

LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint(tree: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LINT_IMPORTS), "--config", str(tree / "pyproject.toml"), "--no-cache"],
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


def test_an_upward_import_breaks_the_layers(tmp_path: Path):
    tree = _copy(tmp_path)
    errors = tree / "demcal" / "core" / "errors.py"
    errors.write_text(errors.read_text() + "\nfrom demcal.calibrate import ladder  # upward\n")
    result = _lint(tree)
    assert result.returncode != 0
    assert "stages import downward only BROKEN" in result.stdout
    assert "demcal.core.errors -> demcal.calibrate.ladder" in result.stdout


def test_the_surrogate_may_not_read_runs(tmp_path: Path):
    tree = _copy(tmp_path)
    valley = tree / "demcal" / "calibrate" / "valley.py"
    valley.write_text(valley.read_text() + "\nfrom demcal.run.result import RunResult\n")
    result = _lint(tree)
    assert result.returncode != 0
    assert "the surrogate is a pure model: samples in, predictions out BROKEN" in result.stdout


def test_only_the_loader_and_the_cli_parse_key_value_text(tmp_path: Path):
    tree = _copy(tmp_path)
    runner = tree / "demcal" / "run" / "runner.py"
    runner.write_text(runner.read_text() + "\nfrom demcal.case.overrides import apply_override\n")
    result = _lint(tree)
    assert result.returncode != 0
    assert "speak the --set language (key=value text) BROKEN" in result.stdout
