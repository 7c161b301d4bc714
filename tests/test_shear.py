"""The shear cell (docs/shear_cell.md): its case, plan and deck, the reading of a run's
samples into μ_eff, and real runs of the tiny packaged cell."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from demcal.case import Case, case_from_dict, load_case
from demcal.core.errors import CaseError, MeasureError
from demcal.measure.shear import ShearSample, ShearTest, shear_numbers
from demcal.report.render import run_pictures
from demcal.run.runner import run_case
from demcal.scene.shear_deck import render_shear_run
from demcal.scene.shear_plan import plan_shear_scene
from tests.conftest import CASES

TEST = ShearTest(
    area_m2=0.1 * 0.05,
    travel_m=0.02,
    window=(0.5, 1.0),
    target_normal_stress_pa=5000.0,
    shear_speed_m_s=0.01,
    diameter_m=0.01,
    density_kg_m3=2500.0,
    band_d=10.0,
)


def samples_of(mu: np.ndarray, travel: np.ndarray, noise: float = 0.0) -> list[ShearSample]:
    """Samples whose τ/σn is ``mu`` (with noise), the lid at 25 N."""
    rng = np.random.default_rng(7)
    return [
        ShearSample(
            travel_m=float(t),
            lid_force_n=25.0,
            shear_force_n=float(m + noise * rng.standard_normal()) * 25.0,
            lid_z_m=0.09,
        )
        for m, t in zip(mu, travel, strict=True)
    ]


def test_a_known_curve_reads_its_steady_friction_and_peak():
    travel = np.linspace(1e-4, 0.02, 200)
    # rises to a peak of 0.6 at 5 mm, softens to 0.5 beyond 10 mm
    mu = 0.5 + 0.1 * np.exp(-(((travel - 0.005) / 0.002) ** 2)) - 0.5 * np.exp(-travel / 5e-4)
    numbers = shear_numbers(samples_of(mu, travel), TEST)
    assert numbers.steady_friction == pytest.approx(0.5, abs=1e-3)
    assert numbers.peak_friction == pytest.approx(0.6, abs=0.01)
    assert numbers.peak_travel_m == pytest.approx(0.005, abs=5e-4)
    assert numbers.window_m == pytest.approx((0.01, 0.02))
    assert numbers.normal_stress_pa == pytest.approx(25.0 / 0.005)
    assert numbers.curve.shear_stress_pa[-1] == pytest.approx(mu[-1] * 25.0 / 0.005)
    assert numbers.steady_angle_deg == pytest.approx(math.degrees(math.atan(0.5)), abs=0.1)
    # I = (v / 10 d) d / √(σn / ρs)
    assert numbers.inertial_number == pytest.approx(0.01 / 10 / math.sqrt(5000 / 2500))


def test_the_steady_error_grows_with_the_noise_and_covers_the_truth():
    travel = np.linspace(1e-4, 0.02, 200)
    flat = np.full(200, 0.45)
    quiet = shear_numbers(samples_of(flat, travel, noise=0.005), TEST)
    loud = shear_numbers(samples_of(flat, travel, noise=0.05), TEST)
    assert 0 < quiet.steady_friction_se < loud.steady_friction_se
    assert abs(loud.steady_friction - 0.45) < 4 * loud.steady_friction_se


def test_too_few_samples_or_a_lost_lid_is_a_measurement_error():
    travel = np.linspace(1e-4, 0.02, 12)
    with pytest.raises(MeasureError, match="at least 10"):
        shear_numbers(samples_of(np.full(12, 0.5), travel), TEST)
    lost = [
        s.__class__(**{**s.__dict__, "lid_force_n": -10.0})
        for s in samples_of(np.full(200, 0.5), np.linspace(1e-4, 0.02, 200))
    ]
    with pytest.raises(MeasureError, match="lost the bed"):
        shear_numbers(lost, TEST)
    with pytest.raises(MeasureError, match="never sheared"):
        shear_numbers([], TEST)


def test_a_flow_box_case_dumps_as_before_the_shear_cell():
    dumped = Case().model_dump(mode="json")
    assert "scene" not in dumped and "shear" not in dumped
    shear = load_case(CASES / "smoke_shear.yaml").model_dump(mode="json")
    assert shear["scene"] == "shear_cell" and shear["shear"]["cell_length_d"] == 10
    # the dump reads back as the same case
    assert case_from_dict(shear) == load_case(CASES / "smoke_shear.yaml")


@pytest.mark.parametrize(
    ("shear", "says"),
    [
        ({"normal_stress_pa": -5000}, "shear.normal_stress_pa"),
        ({"normal_stress_pa": float("nan")}, "shear.normal_stress_pa"),
        ({"shear_speed_m_s": 0}, "shear.shear_speed_m_s"),
        ({"steady_window": [0.8, 0.5]}, "low < high"),
        ({"shear_displacement_d": 200}, "shear.shear_displacement_d"),
        ({"cell_width_d": 1}, "shear.cell_width_d"),
        ({"lid": 1}, "unknown key"),
    ],
)
def test_a_bad_shear_section_names_its_field(shear, says):
    with pytest.raises(CaseError, match=re.escape(says)):
        case_from_dict({"scene": "shear_cell", "shear": shear})


def test_an_unknown_scene_names_the_valid_ones():
    with pytest.raises(CaseError, match=r"scene.*flow_box.*shear_cell"):
        case_from_dict({"scene": "drum"})


def test_the_deck_holds_the_planned_servo_and_only_the_shear_scene():
    case = load_case(CASES / "smoke_shear.yaml")
    scene = plan_shear_scene(case)
    rendered = render_shear_run(scene)
    deck = rendered.deck
    servo = scene.servo
    assert servo.target_force_n == pytest.approx(5000.0 * 0.1 * 0.05)
    assert f"target_val {-servo.target_force_n:.12g}" in deck
    # LIGGGHTS refuses a servo faster than skin / (2 Δt)
    assert servo.vel_max_m_s < scene.skin_m / (2 * scene.time_step_s)
    assert "mesh/surface/stress/servo" in deck
    for flow_box_only in ("gate_left", "on_plate", "DEMCAL check", "delete_atoms"):
        assert flow_box_only not in deck
    assert sorted(rendered.files) == ["in.flowbox", "meshes/floor.stl", "meshes/lid.stl"]
    assert deck.count("boundary        p p f") == 1  # periodic along and across the shear
    # the lid: its plate and five vanes (10 d at one every 2 d), two triangles each
    assert rendered.files["meshes/lid.stl"].count("facet normal") == 2 * (1 + 5)
    assert "fix             drive base move linear 0.01 0.0 0.0" in deck
    # the count fills the bed at a solid fraction of 0.6 of the grains' own volume: more
    # clumps of Forma 2 (two spheres inside the envelope) than spheres
    assert scene.count == math.ceil(0.6 * 10 * 5 * 8 / (math.pi / 6))
    clumps = plan_shear_scene(case.with_values({"particles.shape": "forma2"}))
    assert clumps.count == math.ceil(0.6 * 400 * 1e-6 / clumps.grain.volume_m3)
    assert clumps.count > scene.count


def test_the_flow_box_refuses_a_shear_case_and_calibrate_says_why(tmp_path):
    from demcal.scene.plan import plan_scene

    case = load_case(CASES / "smoke_shear.yaml")
    with pytest.raises(CaseError, match="scene: flow_box"):
        plan_scene(case)
    done = subprocess.run(
        [sys.executable, "-m", "demcal", "calibrate", str(CASES / "smoke_shear.yaml"),
         "--target", "30", "--out", str(tmp_path / "cal"), "--runs", str(tmp_path / "runs")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "scene" in done.stderr
    assert not (tmp_path / "cal").exists()


def test_demcal_check_grades_the_planned_inertial_number(tmp_path):
    fast = load_case(CASES / "smoke_shear.yaml").with_values({"shear.shear_speed_m_s": 0.5})
    from demcal.scene.scenes import case_pre_run_checks

    (inertial,) = [c for c in case_pre_run_checks(fast) if c.name.startswith("inertial")]
    # I = (v / 10 d) d / √(σn / ρs) = 0.05 / √2
    assert inertial.verdict == "fail"
    assert inertial.value == pytest.approx(0.5 / 10 / math.sqrt(5000 / 2500))
    with pytest.raises(CaseError, match="inertial number"):
        run_case(fast, tmp_path / "runs")


@pytest.mark.liggghts
def test_the_tiny_cell_runs_and_reads_a_friction(shared_runs):
    case = load_case(CASES / "smoke_shear.yaml")
    result = run_case(case, shared_runs / "runs")
    assert result.ok, result.message
    shear = result.shear
    assert shear is not None and result.heap is None and result.frame is None
    assert 0.2 < shear.steady_friction < 1.0 and 0 < shear.steady_friction_se < 0.1
    assert shear.peak_friction >= shear.steady_friction
    assert shear.inertial_number < 1e-3
    assert len(shear.curve.travel_m) >= 150
    assert shear.curve.travel_m[-1] == pytest.approx(3 * 0.01, rel=0.02)
    # the servo held the lid's stress through the shear: within 5 % on the window's mean,
    # within 30 % in every sample of it
    assert shear.normal_stress_pa == pytest.approx(5000.0, rel=0.05)
    window = np.asarray(shear.curve.travel_m) >= shear.window_m[0]
    assert np.all(np.abs(np.asarray(shear.curve.normal_stress_pa)[window] / 5000.0 - 1) < 0.3)
    assert result.n_particles == result.n_requested
    assert run_pictures(result)["shear_png"].endswith("shear.png")
    again = run_case(case, shared_runs / "runs")
    assert again.cached and again.shear == shear


@pytest.mark.liggghts
def test_sliding_friction_strengthens_the_sheared_bed(shared_runs):
    # nearly frictionless grains against μs 0.5 (the tiny cell read 0.18 and 0.30–0.36
    # over two seeds; above about 0.4 the thesis material's μ_eff no longer rises:
    # docs/shear_cell.md, 'What sets μ_eff')
    base = load_case(CASES / "smoke_shear.yaml")
    low, high = (
        run_case(base.with_values({"material.static_friction.pp": mu}), shared_runs / "runs")
        for mu in (0.02, 0.5)
    )
    assert low.shear is not None and high.shear is not None
    gap = high.shear.steady_friction - low.shear.steady_friction
    se = math.hypot(low.shear.steady_friction_se, high.shear.steady_friction_se)
    assert gap > 3 * se and gap > 0.05


def test_a_shear_key_is_set_on_a_case_whose_dump_leaves_the_section_out():
    # the default shear section is left out of a dump (a flow-box case dumps as before),
    # and an edit of one of its keys still finds it
    flow = load_case(CASES / "thesis_spheres.yaml")
    assert "shear" not in flow.model_dump(mode="json")
    edited = flow.with_values({"shear.normal_stress_pa": 3000.0, "scene": "shear_cell"})
    assert edited.shear.normal_stress_pa == 3000.0 and edited.scene == "shear_cell"
    # the packaged thesis cell is the default cell: the same edit works on it
    cell = load_case(CASES / "thesis_spheres_shear.yaml")
    assert cell.with_values({"shear.shear_displacement_d": 10.0}).shear.shear_displacement_d == 10
    assert (
        flow.with_values({"run.seed": 2}).model_dump(mode="json").keys()
        == flow.model_dump(mode="json").keys()
    )
