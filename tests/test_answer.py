"""An answer a DEM engineer can act on (issue 44): intervals on the frictions, to the
digits they support, and a paste-ready card only for an answer."""

from __future__ import annotations

import numpy as np
import pytest

from demcal.calibrate.drivers.calibration import calibrate
from demcal.calibrate.inputs.point import Point
from demcal.calibrate.record.summary import frictions_line
from demcal.calibrate.surrogate.friction_interval import friction_intervals
from demcal.case import load_case
from demcal.core.formatting import with_interval

from .fake_calibration import calibration_request, fake_run


@pytest.mark.parametrize(
    ("value", "half", "shown"),
    [
        (0.316988, 0.031, "0.317 ± 0.031"),
        (0.05, 0.0123, "0.050 ± 0.012"),
        (1.2345e-4, 2.1e-5, "1.23e-04 ± 2.1e-05"),
        (34.47, 0.95, "34.47 ± 0.95"),
        (0.316988, None, "0.317"),
    ],
)
def test_a_value_is_written_to_the_digits_its_interval_supports(value, half, shown):
    assert with_interval(value, half) == shown


def test_friction_intervals_follow_the_local_slope_and_none_where_flat():
    def plane(s, r):  # β = 20 + 12 μs + 40 μr
        return 20.0 + 12.0 * s + 40.0 * r, np.zeros_like(s)

    found = friction_intervals(plane, Point.of(0.4, 0.1), 1.2, (0.05, 1.0), (0.0, 0.4))
    assert found.mu_s == pytest.approx(0.1) and found.mu_r == pytest.approx(0.03)

    def saturated(s, r):  # μs no longer moves β
        return 38.0 + 0.5 * s + 40.0 * r, np.zeros_like(s)

    flat = friction_intervals(saturated, Point.of(0.7, 0.1), 1.2, (0.05, 1.0), (0.0, 0.4))
    assert flat.mu_s is None and flat.mu_r == pytest.approx(0.03)


def _request(tmp_path, target, case=None):
    return calibration_request(tmp_path, target, case)


def _calibrate(tmp_path, target: float):
    return calibrate(_request(tmp_path, target), run_point=fake_run)


def test_a_converged_answer_states_both_frictions_with_intervals_and_a_card(tmp_path):
    summary = _calibrate(tmp_path, 33.0)
    assert summary.status == "converged", summary.message
    assert summary.mu_s_pp_interval or summary.mu_r_pp_interval
    line = frictions_line(summary)
    assert line.count("±") >= 1 and "0.316988" not in line
    card = (tmp_path / "cal" / "material.liggghts").read_text()
    assert "status: converged" in card and "β =" in card and "±" in card
    assert card.count("atom type") == 1  # one such comment, from the deck's own lines


def test_a_folder_without_an_answer_gets_no_paste_ready_card(tmp_path):
    _calibrate(tmp_path, 33.0)
    assert (tmp_path / "cal" / "material.liggghts").exists()
    summary = _calibrate(tmp_path / "other", 88.0)  # beyond what the model can reach
    assert summary.status != "converged"
    assert not (tmp_path / "other" / "cal" / "material.liggghts").exists()
    assert (tmp_path / "other" / "cal" / "material.json").exists()  # the record stays


def _jamming(limit_deg: float):
    """A model material whose bed jams (no heap: it did not flow off) in every other
    packing where its β would pass ``limit_deg``."""

    def run(case):
        m = case.material
        true = 20.0 + 15.0 * m.static_friction.pp + 60.0 * m.rolling_friction.pp
        beta = true + np.random.default_rng(case.run.seed).normal(0.0, 0.6)
        if true > limit_deg and case.run.seed % 2:
            from .fake_calibration import fake_result

            return fake_result(case, status="failed", beta=None).model_copy(
                update={
                    "message": "no heap at the front wall: the bed did not flow off",
                    "failure": "did_not_flow",
                }
            )
        return fake_run(case).model_copy(update={"beta": beta})

    return run


def test_an_answer_is_never_a_pair_whose_packings_jam(tmp_path):
    from demcal.calibrate.record.folder import CalibrationDir

    summary = calibrate(_request(tmp_path, 45.0), run_point=_jamming(45.3))
    runs = CalibrationDir(tmp_path / "cal").journal().runs()
    at_answer = [r for r in runs if r.point == Point.of(summary.mu_s_pp, summary.mu_r_pp).key()]
    assert summary.status == "converged", summary.message
    assert at_answer and all(r.ok for r in at_answer)  # every packing there flowed
    assert any(not r.ok for r in runs)  # and the ladder did meet pairs that jam


def test_a_target_only_jamming_pairs_reach_ends_jammed_and_says_so(tmp_path):
    summary = calibrate(_request(tmp_path, 45.0), run_point=_jamming(41.0))
    assert summary.status == "jammed", summary.message
    assert "did not flow off the plate" in summary.message
    assert not (tmp_path / "cal" / "material.liggghts").exists()


# --- mistakes caught, and progress that adds up -----------------------------------------


@pytest.mark.parametrize(
    ("value", "says"),
    [
        ("particles.density_kg_m3=2.5", "if it is g/cm³, the value is 2500 kg/m³"),
        ("particles.diameter_m=0.4", "if it is millimetres, the value is 0.0004 m"),
    ],
)
def test_a_likely_unit_slip_is_warned_in_one_line(value, says):
    from typer.testing import CliRunner

    from demcal.cli import app

    from .conftest import CASES

    result = CliRunner().invoke(app, ["deck", str(CASES / "smoke.yaml"), "--set", value])
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warnings) >= 1 and says in warnings[0], result.stderr
    assert "warning" not in CliRunner().invoke(app, ["deck", str(CASES / "smoke.yaml")]).stderr


def test_a_refused_value_from_set_is_named_as_from_set_with_its_unit():
    from typer.testing import CliRunner

    from demcal.cli import app

    from .conftest import CASES

    result = CliRunner().invoke(
        app, ["deck", str(CASES / "smoke.yaml"), "--set", "particles.diameter_m=3"]
    )
    assert result.exit_code == 2
    assert "with --set particles.diameter_m=3" in result.stderr
    assert "particles.diameter_m (in metres)" in result.stderr


def test_check_states_the_cost_on_the_ranks_asked(tmp_path):
    import json

    from typer.testing import CliRunner

    from demcal.cli import app

    from .conftest import CASES

    def cost(np_: str) -> dict:
        argv = ["check", str(CASES / "smoke.yaml"), "--out", str(tmp_path), "--json"]
        result = CliRunner().invoke(app, [*argv, "--np", np_])
        return json.loads(result.stdout)["cost"]

    one, two = cost("1"), cost("2")
    assert one["steps"] == two["steps"] and one["cpu_hours"] == two["cpu_hours"] > 0
    assert two["mpi_ranks"] == 2 and two["wall_hours"] == pytest.approx(one["wall_hours"] / 2)


def test_a_failed_run_says_why_and_a_resume_says_so(tmp_path):
    said: list[str] = []
    calibrate(_request(tmp_path, 45.0), said.append, run_point=_jamming(41.0))
    failed = [line for line in said if ": failed: " in line]
    assert failed and "did not flow off" in failed[0]
    again: list[str] = []
    more = load_case("thesis_spheres", ["calibration.max_runs=31"])  # not finished: goes on
    calibrate(_request(tmp_path, 45.0, more), again.append, run_point=_jamming(41.0))
    assert any(line.startswith("resuming from ") and "runs journaled" in line for line in again)


def test_the_run_page_names_its_reading_in_words():
    from demcal.measure.repose import Reading
    from demcal.report.html import reading_words

    assert "half the plate" in reading_words(Reading(method="half_plate"))
    assert reading_words(Reading(method="fit", band=(0.15, 0.85))).startswith("fit 0.15-0.85: ")


def test_a_jammed_answer_gives_way_to_a_valley_pair_that_flows_in_every_run():
    from demcal.calibrate.checks.valley_checks import ValleyOutcome
    from demcal.calibrate.drivers.calibration import prefer_flowing
    from demcal.calibrate.ladder.climb import Ladder
    from demcal.calibrate.ladder.rungs import Outcome, Rung, Stats
    from demcal.calibrate.record.summary import ValleyRecord

    jams, flows = Point.of(1.0, 0.16), Point.of(0.5, 0.29)

    def evaluate(point, n):
        rng = np.random.default_rng(7)
        betas = tuple(45.0 + rng.normal(0.0, 0.5, n))
        return Stats(point, betas, tuple(range(1, n + 1)), failed=2 if point == jams else 0)

    settings = load_case("thesis_spheres").calibration
    ladder = Ladder(45.0, jams, settings, (0.0, 0.4), 0.01, evaluate)
    jammed_rung = Rung(1, evaluate(jams, 5), "confirm")
    ladder.rungs.append(jammed_rung)
    outcome = Outcome("jammed", jammed_rung, ladder.rungs, "jams")

    def row(point, role, check):
        return ValleyRecord(
            mu_s_pp=point.mu_s,
            mu_r_pp=point.mu_r,
            mu_s_pw=0.6,
            mu_r_pw=0.0,
            predicted_beta_sd_deg=1.0,
            mu_r_pp_low=0.0,
            mu_r_pp_high=0.4,
            role=role,
            check=check,
            measured_beta_deg=45.0,
            measured_stderr_deg=0.3,
            seeds=3,
        )

    rows_in = [row(jams, "answer", "confirmed"), row(flows, "valley", "confirmed")]
    found = ValleyOutcome(rows_in, None, [])
    said: list[str] = []
    adopted, rows = prefer_flowing(ladder, outcome, found, said.append)
    assert adopted.status == "converged" and adopted.best.stats.point == flows
    assert "a valley pair where every run flowed" in adopted.message
    assert [r.role for r in rows.rows] == ["valley", "answer"]
    # one that jams too is no answer: the jammed outcome stands
    found_jams = ValleyOutcome([row(jams, "valley", "confirmed")], None, [])
    kept, _ = prefer_flowing(ladder, outcome, found_jams, said.append)
    assert kept is outcome and "2 of 7 runs did not flow off" in kept.message


def test_an_answer_where_beta_no_longer_rises_with_mu_s_says_at_least():
    import numpy as np

    from demcal.calibrate.inputs.point import Point
    from demcal.calibrate.surrogate.friction_interval import saturated_from

    def flat_above_half(mu_s, mu_r):  # β rises with μs up to 0.5, then stays
        return 20 + 30 * np.minimum(mu_s, 0.5) + 100 * mu_r, np.full_like(mu_s, 0.3)

    def rising(mu_s, mu_r):
        return 20 + 30 * mu_s + 100 * mu_r, np.full_like(mu_s, 0.3)

    bounds = (0.05, 1.0)
    found = saturated_from(flat_above_half, Point.of(0.8, 0.1), 1.0, bounds)
    assert found is not None and 0.45 <= found <= 0.5  # within 1° of the top from ≈ 0.47
    assert saturated_from(flat_above_half, Point.of(0.3, 0.1), 1.0, bounds) is None
    assert saturated_from(rising, Point.of(0.8, 0.1), 1.0, bounds) is None


def test_a_target_with_the_lab_s_scatter_widens_the_friction_intervals_and_says_both(tmp_path):
    from demcal.calibrate.inputs.lab_targets import TargetUncertainty
    from demcal.calibrate.record.summary import uncertainty_line

    exact = _calibrate(tmp_path / "exact", 33.0)
    lab = TargetUncertainty(sd_deg=1.2, n=4, basis="measured elsewhere")
    request = calibration_request(tmp_path / "lab", 33.0, target_uncertainty=lab)
    wide = calibrate(request, run_point=fake_run)
    assert exact.status == wide.status == "converged"
    assert (exact.mu_s_pp, exact.mu_r_pp) == (wide.mu_s_pp, wide.mu_r_pp)  # the same runs
    assert wide.target_interval_deg == pytest.approx(3.182 * 1.2 / 2, rel=1e-3)  # t(0.975, 3)
    pairs = [
        (getattr(exact, n), getattr(wide, n)) for n in ("mu_s_pp_interval", "mu_r_pp_interval")
    ]
    assert any(a and b for a, b in pairs)  # at least one friction is pinned both ways
    assert all(b > a for a, b in pairs if a and b)
    assert "± 1.9° (95 %, measured elsewhere); simulation ±" in uncertainty_line(wide)
    assert "taken as exact" in uncertainty_line(exact)
    # another target scatter is another calibration's settings: not "finished already"
    assert (
        request.settings_sha256() != calibration_request(tmp_path / "lab", 33.0).settings_sha256()
    )
