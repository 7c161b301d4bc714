"""The sensitivity study's own logic on a model surface with known gradients: its
slopes, its iso-line angles, its verdicts and its page (a model stands in for LIGGGHTS
only to check the arithmetic; the runs themselves are LIGGGHTS' in make validate)."""

import dataclasses
import math

import numpy as np
import pytest

from demcal.case import Case, load_case
from demcal.core.record_file import record_kind
from demcal.run.executor import make_executor
from demcal.studies.record import read_study_record
from demcal.studies.sensitivity.report import SensitivityRequest, run_sensitivity
from demcal.studies.sensitivity.study import judge, sensitivity

from .fake_calibration import fake_result
from .test_validation import bed_numbers


def surface(case: Case, rho_slope_r: float = -600.0) -> tuple[float, float]:
    """β and the bed's bulk density of a model material, with seed noise."""
    mu_s, mu_r = case.material.static_friction.pp, case.material.rolling_friction.pp
    noise = np.random.default_rng(case.run.seed * 7919 + int(mu_s * 1e3) + int(mu_r * 1e5))
    beta = 20.0 + 15.0 * mu_s + 60.0 * mu_r + noise.normal(0.0, 0.5)
    rho = 1550.0 - 150.0 * mu_s + rho_slope_r * mu_r + noise.normal(0.0, 3.0)
    return beta, rho


def model_run(case: Case, rho_slope_r: float = -600.0):
    beta, rho = surface(case, rho_slope_r)
    bed = dataclasses.replace(bed_numbers(), bed_bulk_density_kg_m3=rho)
    return fake_result(case, beta=beta).model_copy(update={"bed": bed})


def test_slopes_and_iso_line_angle_of_a_model_surface(tmp_path):
    case = load_case("thesis_spheres")
    with make_executor("local", tmp_path, 1, None, model_run) as executor:
        study = sensitivity(case, [0.2, 0.4, 0.6, 0.8], [0.02, 0.05, 0.1, 0.2], 3, executor)
    beta, rho = study.observables["beta"], study.observables["bed_bulk_density_kg_m3"]
    assert beta.gradient(0.5, 0.1) == pytest.approx([15.0, 60.0], rel=0.2)
    assert rho.gradient(0.5, 0.1) == pytest.approx([-150.0, -600.0], rel=0.2)
    assert beta.seed_sd == pytest.approx(0.5, rel=0.35)
    # ∇β ∥ (15, 60), ∇ρ ∥ (−150, −600): the same direction, parallel iso-lines
    verdict = judge(beta, rho, 0.4, 0.05)
    assert verdict.angle_deg < 10.0 and not verdict.pins


def test_a_material_whose_density_follows_mu_s_only_is_pinned(tmp_path):
    case = load_case("thesis_spheres")
    flat_in_mu_r = lambda c: model_run(c, rho_slope_r=0.0)  # noqa: E731
    with make_executor("local", tmp_path, 1, None, flat_in_mu_r) as executor:
        study = sensitivity(case, [0.2, 0.4, 0.6, 0.8], [0.02, 0.05, 0.1, 0.2], 3, executor)
    verdict = judge(
        study.observables["beta"], study.observables["bed_bulk_density_kg_m3"], 0.4, 0.05
    )
    # ∇β (15, 60) against ∇ρ (−150, 0), in axes scaled by the grid's ranges (0.6, 0.18)
    expected = math.degrees(math.atan2(60.0 * 0.18, 15.0 * 0.6))
    assert verdict.angle_deg == pytest.approx(expected, abs=8.0)
    assert verdict.pins and verdict.region.half_width_mu_s < 0.1


def test_the_page_names_its_command_and_each_verdict(tmp_path):
    request = SensitivityRequest(
        case=load_case("thesis_spheres"),
        mu_s=(0.2, 0.5, 0.8),
        mu_r=(0.02, 0.1, 0.2),
        seeds=3,
        out_dir=tmp_path / "study",
        runs_dir=tmp_path / "runs",
        jobs=1,
        docs=tmp_path / "docs",
    )
    kept = "\n<!-- not written by demcal study sensitivity: kept as it is -->\nA calibration.\n"
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "two_observables.md").write_text("old page\n" + kept)
    page = run_sensitivity(request, run_point=model_run).read_text()
    assert page.endswith(kept) and "old page" not in page
    assert "`demcal study sensitivity thesis_spheres --mu-s 0.2,0.5,0.8 --mu-r 0.02,0.1,0.2" in page
    assert "### β (°) with settled bed's bulk density (kg/m³)" in page
    assert "Pinned at 0 of 9 grid pairs" in page
    assert (tmp_path / "docs" / "two_observables.png").stat().st_size > 10_000
    assert (tmp_path / "study" / "sensitivity.csv").read_text().startswith("mu_s_pp,mu_r_pp,")
    # its study.json, sealed with its kind, lists every run of the grid
    record = read_study_record(tmp_path / "study" / "study.json")
    assert record_kind(tmp_path / "study" / "study.json") == "sensitivity"
    assert len(record.runs) == 3 * 3 * 3
    assert [0.8, 0.2] in [r.value for r in record.runs]


def correlated_run(case: Case):
    """β and bulk density sharing one seed's noise: their deviations anti-correlate."""
    mu_s, mu_r = case.material.static_friction.pp, case.material.rolling_friction.pp
    noise = np.random.default_rng(case.run.seed * 7919 + int(mu_s * 1e3) + int(mu_r * 1e5))
    shared = noise.normal()
    bed = dataclasses.replace(
        bed_numbers(), bed_bulk_density_kg_m3=1550.0 - 150.0 * mu_s - 3.0 * shared
    )
    beta = 20.0 + 15.0 * mu_s + 60.0 * mu_r + 0.5 * shared
    return fake_result(case, beta=beta).model_copy(update={"bed": bed})


def test_the_checks_measure_scatter_correlation_and_secants(tmp_path):
    from demcal.studies.sensitivity.checks import same_run_correlation, scatter, secants

    case = load_case("thesis_spheres")
    with make_executor("local", tmp_path, 1, None, correlated_run) as executor:
        study = sensitivity(case, [0.2, 0.4, 0.6, 0.8], [0.02, 0.05, 0.1, 0.2], 4, executor)
    beta, rho = study.observables["beta"], study.observables["bed_bulk_density_kg_m3"]
    r, n = same_run_correlation(beta, rho)
    assert n == 64 and r < -0.99  # one noise, opposite signs
    spread = scatter(beta)
    assert len(spread.pair_sds) == 16 and 0.2 < float(np.median(spread.ratios)) < 2.0
    (surrogate_s, surrogate_r), (grid_s, grid_r) = secants(beta, (0.4, 0.05))
    assert surrogate_r == pytest.approx(60.0, rel=0.3)
    # a plane: the grid's secants are its slopes, within the noise over the spacing
    assert grid_s == pytest.approx(15.0, abs=4.0) and grid_r == pytest.approx(60.0, abs=25.0)
    assert surrogate_s == pytest.approx(15.0, rel=0.3)


def test_the_shear_grid_runs_each_pair_in_the_shear_cell(tmp_path):
    from demcal.studies.sensitivity.study import grid_points

    case = load_case("thesis_spheres")
    flow, shear = (
        grid_points(case, [0.2, 0.8], [0.05], 3, scene) for scene in ("flow_box", "shear_cell")
    )
    assert [p.value for p in flow] == [p.value for p in shear]
    for f, s in zip(flow, shear, strict=True):
        assert all(c.scene == "shear_cell" for c in s.cases)
        assert [c.run.seed for c in f.cases] == [c.run.seed for c in s.cases]
        # the same material: only the scene differs
        assert f.cases[0].material == s.cases[0].material and f.cases[0].wall == s.cases[0].wall


def test_the_precision_a_pin_needs_is_the_users(tmp_path):
    case = load_case("thesis_spheres")
    flat_in_mu_r = lambda c: model_run(c, rho_slope_r=0.0)  # noqa: E731
    with make_executor("local", tmp_path, 1, None, flat_in_mu_r) as executor:
        study = sensitivity(case, [0.2, 0.4, 0.6, 0.8], [0.02, 0.05, 0.1, 0.2], 3, executor)
    beta, rho = study.observables["beta"], study.observables["bed_bulk_density_kg_m3"]
    loose = judge(beta, rho, 0.4, 0.05)
    assert loose.pins  # under an eighth of the grid's range (0.075, 0.0225)
    width = loose.region.half_width_mu_s
    assert not judge(beta, rho, 0.4, 0.05, (width / 2, 1.0)).pins
    assert judge(beta, rho, 0.4, 0.05, (width * 2, 1.0)).pins


@pytest.mark.parametrize(
    ("given", "says"),
    [
        ("mu_s=0.05", "give mu_s=X,mu_r=Y"),
        ("mu_s=0.05,mu_r=-1", "mu_r=-1: a positive number"),
        ("mu_s=nan,mu_r=0.01", "a positive number"),
        ("mu_s=0.05,mu_s=0.01", "give mu_s=X,mu_r=Y"),
        ("tilt=3,mu_r=0.01", "give mu_s=X,mu_r=Y"),
    ],
)
def test_a_bad_precision_is_one_line(given, says):
    from typer.testing import CliRunner

    from demcal.cli import app

    result = CliRunner().invoke(
        app, ["study", "sensitivity", "thesis_spheres", "--precision", given]
    )
    assert result.exit_code == 2 and says in result.output


def test_calibrate_takes_a_precision_only_with_a_second_target(tmp_path):
    from typer.testing import CliRunner

    from demcal.cli import app

    lone = ["calibrate", "smoke", "--target", "30", "--out", str(tmp_path / "cal")]
    result = CliRunner().invoke(app, [*lone, "--precision", "mu_s=0.1,mu_r=0.01"])
    assert result.exit_code == 2 and "goes with a second target" in result.output
    assert not (tmp_path / "cal").exists()


def test_two_scenes_share_no_run_and_no_correlation():
    from demcal.studies.sensitivity.checks import same_run_correlation
    from demcal.studies.sensitivity.study import Observable

    keys = [(0.2, 0.05, seed) for seed in (1, 2, 3)] + [(0.4, 0.05, seed) for seed in (1, 2, 3)]
    means = {(0.2, 0.05): (1.0, 0.1, 3), (0.4, 0.05): (2.0, 0.1, 3)}
    runs = {k: means[k[:2]][0] + 0.1 * k[2] for k in keys}
    flow = Observable("beta", None, means, runs)  # type: ignore[arg-type]
    shear = Observable("shear_friction", None, means, runs, "shear_cell")  # type: ignore[arg-type]
    r, n = same_run_correlation(flow, flow)
    assert n == 6 and r == pytest.approx(1.0)
    r, n = same_run_correlation(flow, shear)  # same seeds, but other runs
    assert n == 0 and math.isnan(r)
