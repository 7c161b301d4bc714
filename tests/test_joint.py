"""A calibration to two targets on a model material: it finds a hidden pair and states
a region that holds it, says not_identifiable when the two iso-lines run together, and
refuses bad second targets in one line."""

import dataclasses
import json

import pytest
from typer.testing import CliRunner

from demcal.calibrate.drivers.calibration import calibrate
from demcal.calibrate.inputs.request import SecondTarget
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.surrogate.identifiability import Region
from demcal.cli import app

from .fake_calibration import calibration_request
from .fake_joint import ModelMaterial

HIDDEN = (0.5, 0.15)


def request_for(tmp_path, material: ModelMaterial, second: str = "bed_bulk_density_kg_m3"):
    target = material.beta(*HIDDEN)
    value = material.rho(*HIDDEN)
    return calibration_request(tmp_path, target, second=SecondTarget(second, value))


def test_a_hidden_pair_is_found_and_its_region_holds_it(tmp_path):
    material = ModelMaterial()
    summary = calibrate(request_for(tmp_path, material), run_point=material.run)
    assert summary.status == "converged", summary.message
    assert summary.runs <= 20
    ident = summary.identifiability
    # ∇β = (12, 40), ∇ρ = (−200, 300) cross at 50° in raw units, at 87° in axes scaled by
    # the bounds (Δμs 0.95, Δμr 0.4): the verdict is judged in the normalised plane
    assert ident.pinned and 80.0 < ident.crossing_angle_deg < 90.0
    c = ident.covariance
    region = Region(
        ident.mu_s_pp,
        ident.mu_r_pp,
        ((c[0], c[1]), (c[2], c[3])),
        ident.half_width_mu_s,
        ident.half_width_mu_r,
        (0.0, 0.0),
        0.0,
        ident.level,
    )
    assert region.contains(*HIDDEN)
    beta, rho = summary.targets
    assert (beta.observable, rho.observable) == ("beta", "bed_bulk_density_kg_m3")
    assert abs(beta.measured - beta.target) <= beta.tolerance
    assert abs(rho.measured - rho.target) <= rho.tolerance
    assert CalibrationDir(tmp_path / "cal").read_summary() == summary  # read back, typed
    stored = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert stored["targets"][1]["target"] == pytest.approx(material.rho(*HIDDEN))
    card = json.loads((tmp_path / "cal" / "material.json").read_text())
    assert card["identifiability"]["pinned"] is True
    assert "bed_bulk_density_kg_m3" in (tmp_path / "cal" / "ladder.csv").read_text()
    assert "Do the two targets pin the pair?" in (tmp_path / "cal" / "report.md").read_text()
    from demcal.report.html import write_report

    page = write_report(tmp_path / "cal").read_text()  # `demcal report` shows both targets
    assert "Two targets" in page and "bed_bulk_density_kg_m3" in page


def test_iso_lines_that_run_together_are_not_identifiable_within_ten_runs(tmp_path):
    # ∇ρ = (−200, −667) against ∇β = (12, 40): the two lines all but coincide
    material = ModelMaterial(rho_mu_r=-666.7)
    summary = calibrate(request_for(tmp_path, material), run_point=material.run)
    assert summary.status == "not_identifiable"
    assert summary.runs <= 10
    assert "bed_bulk_density_kg_m3 does not separate μs from μr" in summary.message
    assert summary.identifiability.crossing_angle_deg < 10.0
    assert summary.identifiability.segment  # the stretch of the valley consistent with both
    assert CalibrationDir(tmp_path / "cal").read_summary() == summary


@pytest.mark.parametrize(
    ("option", "value", "says"),
    [
        ("--bulk-density", "2500", "(250, 1850) kg/m³"),
        ("--bulk-density", "-3", "porosity in (0.26, 0.9)"),
        ("--porosity", "0.2", "(0.26, 0.9)"),
        ("--porosity", "0.95", "(0.26, 0.9)"),
        ("--retained", "1.0", "(0, 1)"),
        ("--retained", "0", "(0, 1)"),
    ],
)
def test_a_bad_second_target_is_refused_in_one_line_and_nothing_is_written(
    tmp_path, option, value, says
):
    out = tmp_path / "cal"
    result = CliRunner().invoke(
        app,
        [
            "calibrate",
            "thesis_spheres",
            "--target",
            "30",
            option,
            value,
            "--out",
            str(out),
            "--runs",
            str(tmp_path / "runs"),
        ],
    )
    assert result.exit_code == 2
    assert says in result.output and len(result.output.strip().splitlines()) == 1
    assert not out.exists() and not (tmp_path / "runs").exists()


def test_two_second_targets_or_one_with_target_from_are_refused(tmp_path):
    for extra in (
        ["--target", "30", "--bulk-density", "1500", "--porosity", "0.4"],
        ["--target-from", "thesis_spheres", "--retained", "0.3"],
        ["--target", "30,35", "--retained", "0.3"],
    ):
        result = CliRunner().invoke(
            app, ["calibrate", "thesis_spheres", *extra, "--out", str(tmp_path / "cal")]
        )
        assert result.exit_code == 2, result.output
        assert len(result.output.strip().splitlines()) == 1
    assert not (tmp_path / "cal").exists()


def test_a_target_outside_the_design_is_said_and_the_design_extended_toward_it(tmp_path):
    material = ModelMaterial()
    request = request_for(tmp_path, material)
    low = (0.06, 0.01)  # near the low corner: below every pair of the 2 × 2 design
    request = dataclasses.replace(
        request,
        target=material.beta(*low),
        second=SecondTarget("bed_bulk_density_kg_m3", material.rho(*low)),
    )
    said: list[str] = []
    calibrate(request, said.append, run_point=material.run)
    assert any("target outside what the design reached: β" in line for line in said), said
    runs = CalibrationDir(tmp_path / "cal").journal().runs()
    assert any(r.mu_s == 0.05 and r.mu_r == 0.0 for r in runs)  # the corner nearest it


def test_the_target_s_own_scatter_widens_the_region_and_can_unpin_the_pair():
    # two planes of the friction pair with seed noise: β and a bed number whose
    # iso-lines cross; with the lab's scatter on β's target the region grows, and once
    # it spans the bounds the pair is no longer pinned
    import numpy as np

    from demcal.calibrate.inputs.point import Point
    from demcal.calibrate.joint.model import fit_model, judge
    from demcal.calibrate.surrogate.valley import Sample

    rng = np.random.default_rng(5)
    bounds = ((0.05, 1.0), (0.0, 0.2))
    samples_b, samples_o = [], []
    for s in np.linspace(0.1, 0.9, 4):
        for r in np.linspace(0.02, 0.18, 4):
            for _ in range(3):
                samples_b.append(Sample(s, r, 20 + 10 * s + 80 * r + rng.normal(0, 0.5)))
                samples_o.append(Sample(s, r, 1500 - 60 * s + 100 * r + rng.normal(0, 2.0)))
    beta = fit_model("beta", samples_b, 35.0, bounds)
    other = fit_model("bed_bulk_density_kg_m3", samples_o, 1480.0, bounds)
    point = Point.of(0.5, 0.1)
    exact, lab = judge(beta, other, point), judge(beta, other, point, beta_target_se=1.5)
    assert exact.region is not None and lab.region is not None
    assert lab.region.half_width_mu_r > 1.2 * exact.region.half_width_mu_r
    assert exact.pinned and not judge(beta, other, point, beta_target_se=30.0).pinned
