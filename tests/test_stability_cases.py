"""cases/stability/: each case is refused clearly, or its checks say what to expect."""

from pathlib import Path

import pytest

from demcal.case import load_case
from demcal.diagnose import diagnose
from demcal.errors import CaseError
from demcal.runner import run_case

from .conftest import CASES

STABILITY = CASES / "stability"
REFUSED = {
    "bed_too_large.yaml": "particles.count",
    "youngs_below_floor.yaml": "accepts in SI units",
}
FAILS_BEFORE_RUNNING = {"time_step_1_rayleigh.yaml", "time_step_5_rayleigh.yaml"}


def test_every_listed_case_is_there():
    names = {p.name for p in STABILITY.glob("*.yaml")}
    assert set(REFUSED) | FAILS_BEFORE_RUNNING <= names
    assert len(names) >= 12


@pytest.mark.parametrize("path", sorted(STABILITY.glob("*.yaml")), ids=lambda p: p.stem)
def test_stability_case(path: Path, tmp_path: Path):
    if path.name in REFUSED:
        with pytest.raises(CaseError, match=REFUSED[path.name]):
            load_case(path)
        return
    before = {c.name: c for c in diagnose(load_case(path), tmp_path).before}
    rayleigh = before["time step / Rayleigh time"]
    if path.name in FAILS_BEFORE_RUNNING:
        assert rayleigh.verdict == "fail"
    else:
        assert all(c.verdict == "pass" for c in before.values()), before


def test_one_rayleigh_time_reports_no_angle(tmp_path: Path):
    # The soft reference survives Δt = T_R in LIGGGHTS (no warning, no blow-up), but
    # a run that fails a check never reports an angle.
    case = load_case(
        CASES / "smoke.yaml", ["run.time_step_fraction=1.0", "run.unsafe_time_step=true"]
    )
    result = run_case(case, tmp_path)
    assert result["status"] == "unstable", result["message"]
    assert "time step / Rayleigh time" in result["message"]
    assert result["beta"] is None
