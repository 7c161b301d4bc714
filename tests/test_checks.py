import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from demcal.case import case_from_dict
from demcal.cli import app
from demcal.scene.checks import check, max_overlap, post_run_checks, pre_run_checks, worst
from demcal.scene.plan import plan_scene

from .conftest import CASES


def pre(data: dict):
    case = case_from_dict(data)
    d = case.particles.diameter_m
    return {c.name: c for c in pre_run_checks(plan_scene(case), 40 * 4 * 12 * d**3)}


def test_grading():
    assert check("x", 0.1, 0.2, 0.5, "").verdict == "pass"
    assert check("x", 0.3, 0.2, 0.5, "").verdict == "warn"
    assert check("x", 0.6, 0.2, 0.5, "").verdict == "fail"
    assert worst([check("a", 0, 1, 2, ""), check("b", 1.5, 1, 2, "")]) == "warn"


def test_reference_case_passes_before_running():
    checks = pre({})
    assert all(c.verdict == "pass" for c in checks.values())
    assert checks["time step / Rayleigh time"].value == pytest.approx(0.5)


def test_a_static_friction_above_one_is_warned_at_the_default_step():
    """0.5 T_R ran within the default bounds (μs ≤ 1) but lost atoms at μs 1.35 / 2.03."""
    high = {"material": {"static_friction": {"pp": 1.35, "pw": 2.025}}}
    assert pre(high)["time step / Rayleigh time"].verdict == "warn"
    assert pre(high)["time step / Rayleigh time"].warn_above == 0.4
    at_bound = {"material": {"static_friction": {"pp": 1.0, "pw": 1.0}}}
    assert pre(at_bound)["time step / Rayleigh time"].verdict == "pass"
    careful = {**high, "run": {"time_step_fraction": 0.4}}
    assert pre(careful)["time step / Rayleigh time"].verdict == "pass"


def test_five_rayleigh_times_fail():
    checks = pre({"run": {"time_step_fraction": 5.0, "unsafe_time_step": True}})
    assert checks["time step / Rayleigh time"].verdict == "fail"


def test_real_glass_stiffness_needs_its_own_time_step():
    # E ≈ 63 GPa: the Rayleigh time is ~17x shorter than the soft reference's
    stiff = pre({"material": {"elastic": {"youngs_modulus_pa": 6.3e10, "shear_modulus_pa": None}}})
    assert stiff["time step / Rayleigh time"].verdict == "pass"  # Δt follows T_R
    soft = plan_scene(case_from_dict({}))
    hard = plan_scene(
        case_from_dict(
            {"material": {"elastic": {"youngs_modulus_pa": 6.3e10, "shear_modulus_pa": None}}}
        )
    )
    assert soft.time_step_s / hard.time_step_s == pytest.approx((6.3e10 / 2.16e8) ** 0.5, rel=0.01)


def test_max_overlap_ignores_spheres_of_one_clump():
    x = np.array([0.0, 0.009, 0.030])
    zeros = np.zeros(3)
    r = np.full(3, 0.005)
    assert max_overlap(x, zeros, zeros, r) == pytest.approx(0.001)
    assert max_overlap(x, zeros, zeros, r, body=np.array([1, 1, 2])) == 0.0


def test_post_run_checks_catch_overlap_penetration_and_energy():
    scene = plan_scene(case_from_dict({}))
    x = np.array([0.0, 0.006, 0.1])
    y = np.array([0.02, 0.02, 0.001])  # the third sphere is 4 mm into the front wall
    z = np.full(3, 0.05)
    r = np.full(3, 0.005)
    checks = {c.name: c for c in post_run_checks(scene, x, y, z, r, 1.0, 0)}
    assert checks["largest overlap / radius"].verdict == "fail"  # 4 mm of a 5 mm radius
    assert checks["deepest wall penetration / radius"].verdict == "fail"
    assert checks["peak kinetic energy / fall energy"].verdict == "fail"
    calm = {c.name: c for c in post_run_checks(scene, x[:1], y[:1], z[:1], r[:1], 0.0, 0)}
    assert all(c.verdict == "pass" for c in calm.values())


def test_check_command_on_a_finished_run(smoke_run):
    out = Path(smoke_run.run_dir).parent
    result = CliRunner().invoke(
        app, ["check", str(CASES / "smoke.yaml"), "--out", str(out), "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["status"] == "ok"
    assert data["after"] is not None
    assert {c["verdict"] for c in data["after"]} == {"pass"}
    assert [c.as_dict() for c in smoke_run.checks] == data["after"]


def test_check_command_fails_on_a_bad_time_step(tmp_path: Path):
    result = CliRunner().invoke(
        app,
        [
            "check", str(CASES / "smoke.yaml"), "--out", str(tmp_path),
            "--set", "run.time_step_fraction=5", "--set", "run.unsafe_time_step=true",
        ],
    )  # fmt: skip
    assert result.exit_code == 1
    assert "fail" in result.stdout
    assert "no finished run" in result.stdout


def test_check_reads_a_planted_screen_log_through_the_door(tmp_path: Path):
    # a FIFO as the run's screen.txt hung `demcal check`; now its post-run checks are
    # left out, at once
    import os

    from demcal.case import load_case
    from demcal.run.diagnose import diagnose
    from demcal.run.rundir import RunDir

    from .fake_calibration import fake_result
    from .hostile_iii import no_hang

    case = load_case(CASES / "smoke.yaml")
    folder = RunDir.of_case(case, tmp_path)
    folder.create()
    folder.write(fake_result(case, beta=20.0))
    folder.final_dump.parent.mkdir()
    folder.final_dump.write_text(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n"
        "-1 1\n-1 1\n-1 1\nITEM: ATOMS id type x y z radius\n1 1 0.0 0.02 0.01 0.005\n"
    )
    os.mkfifo(folder.screen)
    with no_hang(30):  # a hang fails the test, not CI
        found = diagnose(case, tmp_path)
    assert found.status == "ok" and found.after is None
    assert found.before  # the case's own checks still come
