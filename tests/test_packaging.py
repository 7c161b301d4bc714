"""Templates and cases ship inside the package: demcal works outside the checkout."""

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

from .conftest import ROOT


def test_package_data_is_declared():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert config["package-dir"] == {
        "demcal.templates": "templates",
        "demcal.cases": "cases",
        "demcal.cases.stability": "cases/stability",
    }
    assert "*.j2" in config["package-data"]["demcal.templates"]


def test_installed_layout_renders_the_reference_deck(tmp_path: Path):
    # the layout a wheel installs: demcal/, demcal/templates/, demcal/cases/
    site = tmp_path / "site"
    shutil.copytree(ROOT / "demcal", site / "demcal")
    shutil.copytree(ROOT / "templates", site / "demcal" / "templates")
    shutil.copytree(ROOT / "cases", site / "demcal" / "cases")
    code = (
        "from demcal.core.paths import package_data_dir as d\n"
        "from demcal.case import load_case\n"
        "from demcal.scene.plan import plan_scene\n"
        "from demcal.scene.deck import render_deck\n"
        f"assert str(d('templates')).startswith({str(site)!r})\n"
        "print(render_deck(plan_scene(load_case(d('cases') / 'glass_spheres.yaml'))))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert (
        done.stdout == (ROOT / "tests" / "golden" / "glass_spheres.in.flowbox").read_text() + "\n"
    )


def test_the_command_line_starts_without_the_heavy_libraries():
    # `demcal --help` and a bad argument answer at once: pandas, scipy, scikit-learn,
    # matplotlib, pyvista and Dask are imported by the commands that use them
    heavy = ("pandas", "scipy", "sklearn", "matplotlib", "pyvista", "vtk", "dask", "jinja2")
    code = (
        "import sys\nimport demcal.cli\n"
        f"print(','.join(m for m in {heavy!r} if m in sys.modules))\n"
    )
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.strip()  # fmt: skip
    assert loaded == ""
