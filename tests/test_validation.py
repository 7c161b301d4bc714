"""The validation study's own logic: Zhou's ranges, β per reading, the magnitudes, the
chains that must add up, the plan's cases, and the report written from given results."""

import math
from pathlib import Path

import pytest

from demcal.case import Case, load_case
from demcal.measure.bed import BedNumbers
from demcal.run.result import ReadingAngles, RunResult
from demcal.scene.deck import render_deck
from demcal.scene.plan import plan_scene
from demcal.studies.validation.published import ZHOU_SWEEPS
from demcal.studies.validation.study import MODELS, ValidationRequest, plan, validate
from demcal.studies.validation.tables import (
    CHORD,
    FIT,
    HALF_PLATE,
    Magnitude,
    Measured,
    Step,
    chain,
    measured,
    zhou_ranges,
)

from .conftest import REFERENCE
from .fake_calibration import fake_result

ZHOU_CSV = REFERENCE / "zhou2002_dem_parameters.csv"


def bed_numbers(retained: int = 600, porosity: float = 0.40) -> BedNumbers:
    """The other numbers of a run no simulator made (2000 grains of 0.5 g)."""
    return BedNumbers(
        retained_grains=retained,
        total_grains=2000,
        retained_mass_kg=retained * 5e-4,
        total_mass_kg=1.0,
        retained_fraction=retained / 2000,
        bed_bulk_density_kg_m3=2500 * (1 - porosity),
        bed_porosity=porosity,
        bed_region_m=(-0.17, 0.17, 0.01, 0.03, 0.01, 0.11),
        bed_height_m=0.115,
        bed_bulk_density_whole_kg_m3=2500 * (1 - porosity - 0.05),
        bed_porosity_whole=porosity + 0.05,
        heap_bulk_density_kg_m3=2500 * (1 - porosity - 0.1),
        heap_porosity=porosity + 0.1,
        heap_volume_m3=4e-4,
    )


def read_as(
    case: Case, fit: float, chord: float, on_plate: int = 600, half_plate: float | None = None
) -> RunResult:
    """A result no simulator made, with a fit, a chord and a half-plate reading."""
    readings = {
        FIT: ReadingAngles(beta=fit, beta_left=fit - 1, beta_right=fit + 1),
        CHORD: ReadingAngles(beta=chord, beta_left=chord - 1, beta_right=chord + 1),
        HALF_PLATE: ReadingAngles(beta=half_plate if half_plate is not None else fit + 2),
    }
    return fake_result(case, beta=fit).model_copy(
        update={"readings": readings, "n_on_plate": on_plate, "bed": bed_numbers(on_plate)}
    )


def test_zhou_ranges_from_the_reference_table():
    ranges = zhou_ranges(ZHOU_CSV)
    assert (ranges["mu_s_pp"].low_deg, ranges["mu_s_pp"].high_deg) == (0.0, 33.0)
    assert ranges["d"].change_deg == -10.0  # 38 → 28: larger grains, a lower heap
    assert ranges["w"].change_deg == -9.0
    assert ranges["E"].flat_band_deg == 1.0 and ranges["E"].change_deg == 0.0
    assert "N" not in ranges  # no angle range
    assert set(ZHOU_SWEEPS) <= set(ranges)


def test_beta_per_reading_leaves_out_failed_runs():
    case = load_case("thesis_spheres")
    runs = [
        read_as(case, 30.0, 34.0, 600),
        read_as(case, 32.0, 36.0, 620),
        fake_result(case, status="failed"),
    ]
    chord = measured(runs, CHORD)
    assert (chord.mean, chord.n, chord.asked, chord.on_plate) == (35.0, 2, 3, 610.0)
    assert chord.stderr == pytest.approx(1.0)  # sd √2 over √2 seeds
    assert measured(runs, FIT).mean == 31.0
    assert math.isnan(measured(runs[2:], FIT).mean)


def _m(mean: float, stderr: float = 0.5) -> Measured:
    return Measured("chord", mean, stderr, 3, 3, 600.0)


def test_a_chain_adds_up_to_the_published_value():
    steps = [
        Step("start", "a", _m(20.0)),
        Step("convention", "b", _m(31.0)),
        Step("reading", "c", _m(35.0)),
        Step("model", "d", _m(33.5)),
    ]
    links, residual = chain(steps, 28.9)
    assert [link.delta for link in links[1:]] == [11.0, 4.0, -1.5]
    assert residual == pytest.approx(28.9 - 33.5)
    assert sum(link.delta for link in links[1:]) + residual == pytest.approx(28.9 - 20.0)
    assert links[1].delta_error == pytest.approx(math.hypot(0.5, 0.5))
    same = chain([Step("start", "a", _m(20.0)), Step("reading", "none", _m(20.0), False)], 28.1)
    assert (same[0][1].delta, same[0][1].delta_error) == (0.0, 0.0)
    apart = chain([Step("start", "a", _m(20.0)), Step("scene", "b", _m(20.0))], 28.1)
    assert apart[0][1].delta_error == pytest.approx(math.hypot(0.5, 0.5))


def test_magnitudes_give_the_ratio_for_trends_and_a_verdict_for_flat_rows():
    ranges = zhou_ranges(ZHOU_CSV)
    rising = Magnitude(ranges["mu_s_pp"], _m(5.0), _m(21.5))
    assert rising.ratio == pytest.approx(16.5 / 33.0) and rising.verdict == "same sign"
    assert Magnitude(ranges["w"], _m(30.0), _m(34.0)).verdict == "opposite sign"
    flat = Magnitude(ranges["E"], _m(28.0), _m(29.0))
    assert math.isnan(flat.ratio) and flat.verdict == "flat, as Zhou's"
    assert Magnitude(ranges["E"], _m(28.0), _m(36.0)).verdict == "not flat"


def test_the_plan_reuses_the_packaged_cases_and_sets_each_model():
    points = plan(seeds=3, forma_seeds=2).points
    thesis = render_deck(plan_scene(load_case("thesis_spheres")))
    # the thesis under epsd2 is the packaged case itself: `demcal run` fills the same cache
    assert render_deck(plan_scene(points["thesis epsd2"].cases[0])) == thesis
    for label, values in MODELS.items():
        case = points[f"thesis {label}"].cases[2]
        model = values["model"]
        assert case.material.rolling_friction.model == model and case.run.seed == 3
        assert f"rolling_friction {model}" in render_deck(plan_scene(case))
    stiff = points["thesis epsd3 k10"].cases[0]
    assert "rollingStiffness" in render_deck(plan_scene(stiff))
    assert render_deck(plan_scene(stiff)) != render_deck(
        plan_scene(points["thesis epsd3"].cases[0])
    )
    assert points["zhou w high"].cases[0].particles.count == 12000  # the bed keeps its height
    assert len(points["forma3 series"].cases) == 2
    assert points["forma4_equal thesis"].cases[0].run.protocol == "thesis"
    assert points["forma2 series"].cases[1].run.snapshot_interval_s == 0.25
    careful = points["thesis cdt careful"].cases[0]
    assert careful.run.time_step_fraction == 0.2 and careful.run.rest.rule == "kinetic"
    assert points["thesis cdt careful thesis"].cases[0].run.protocol == "thesis"
    assert points["zhou torsion"].cases[0].material.rolling_friction.torsion_torque
    assert points["zhou"].cases[0].material.elastic.youngs_pa == 2.16e6
    tied = points["zhou tied mu_s_pp high"].cases[0].material.static_friction
    assert tied.pw == pytest.approx(1.5 * tied.pp)
    only = plan(seeds=3, forma_seeds=2, parts=("spheres",)).points
    assert "thesis epsd2" in only and not any(n.startswith(("zhou", "forma")) for n in only)


def test_validation_report_from_given_results(tmp_path: Path):
    # stands in for LIGGGHTS only to check the report's own arithmetic and layout
    def run_point(case: Case) -> RunResult:
        rolling = case.material.rolling_friction
        fit = 20.0 + 0.2 * case.run.seed + 5.0 * (rolling.convention == "edem_rvd")
        fit += 2.0 * (rolling.model == "cdt") + 0.5 * (case.run.time_step_fraction == 0.2)
        fit += 1.0 * (case.run.protocol == "thesis")
        return read_as(case, fit, fit + 4.0)

    request = ValidationRequest(
        zhou_csv=ZHOU_CSV,
        docs=tmp_path / "docs",
        runs_dir=tmp_path / "runs",
        jobs=1,
        calibrate=False,
        records=tmp_path / "records",
        no_effect_seeds=3,  # the page's shape, not its bounds
    )
    text = validate(request, run_point=run_point).read_text()
    for title in (
        "Which reading can produce",
        "each rolling model",
        "stopping times",
        "Forma 1–4",
        "Forma 4's spheres",
        "other numbers",
        "Zhou's own material",
        "Zhou's trends in magnitude",
        "wall value tied",
        "## Torsion",
        "Why the numbers differ: the thesis's spheres, 28.9°",
        "Why the numbers differ: the thesis's forma2, 48.4°",
        "Why the numbers differ: Zhou's",
        "Every part was asked",
    ):
        assert title in text
    # the gap carries both scatters: demcal's se 0.12 and the thesis's ±5.16 % (1.49°)
    gap = "+0.5 ± 1.5 (se 0.1, thesis 1.5)"
    assert f"| epsd2 | 29.40 ± 0.12 | 25.40 ± 0.12 | 3 of 3 | 600 | {gap} |" in text
    assert (
        "| cdt | 31.40 ± 0.12 | 27.40 ± 0.12 | 3 of 3 | 600 | +2.5 ± 1.5 (se 0.1, thesis 1.5) |"
        in text
    )
    # glass_spheres fit 20.4 → +5 (convention) → +2 (half-plate chord) → +2 (cdt) → +0.5
    # (careful) → +1 (the thesis's stopping time)
    gap = "Gap from the first row to 28.9°: 8.50° = (+5.00) + (+2.00) + (+2.00) + (+0.50) + (+1.00)"
    assert gap in text and "residual (-2.00)" in text
    # the spheres' thesis numbers can come from the half-plate chord, the clumps' cannot
    assert "| Forma 1 (spheres) | 28.7 / 29.1 / 28.9 | yes |" in text
    assert "| forma2 | 44.1 / 52.7 / 48.4 | no |" in text
    # central bed 40 %, whole bed 45 %, heap 50 %: the whole bed is nearest 45.89 %
    assert "| 45.89 % | whole bed (-0.9 points) |" in text
    assert (tmp_path / "docs" / "validation.png").stat().st_size > 10_000


def test_a_range_end_with_no_heap_counts_as_zero_degrees():
    case = load_case("zhou2002")
    flat = fake_result(case, status="failed").model_copy(
        update={
            "message": "measurement: no heap at the front wall: the free surface is 10.0 mm",
            "failure": "no_heap",
        }
    )
    low = measured([flat, flat, flat], FIT)
    assert low.all_flat and low.level() == (0.0, 0.0)
    high = measured([read_as(case, 20.0, 24.0), read_as(case, 22.0, 26.0)], FIT)
    change = Magnitude(zhou_ranges(ZHOU_CSV)["mu_s_pw"], low, high)
    assert change.change[0] == 21.0 and change.ratio == pytest.approx(21.0 / 28.0)
    assert not measured([flat, fake_result(case, status="failed")], FIT).all_flat
    # a bed that did not flow off is no 0° heap, whatever its message says
    jammed = flat.model_copy(update={"failure": "did_not_flow"})
    assert measured([flat, jammed], FIT).flat == 1
    partly = measured([flat, flat, read_as(case, 6.0, 9.0)], FIT)
    assert partly.level()[0] == pytest.approx(2.0)  # 0, 0 and 6: the flat runs count


def test_the_committed_page_is_what_the_committed_records_make(tmp_path):
    """docs/validation.md is generated from docs/records/validation/ alone: made again
    here (no LIGGGHTS: an empty run cache and no budget), it is the same text."""
    records = Path(__file__).resolve().parents[1] / "docs" / "records" / "validation"
    request = ValidationRequest(
        zhou_csv=ZHOU_CSV,
        docs=tmp_path / "docs",
        runs_dir=tmp_path / "runs",
        jobs=1,
        records=records,
        budget_min=0.0,
        calibration_dir=tmp_path / "cal",
    )
    made = validate(request).read_text()
    committed = (records.parents[1] / "validation.md").read_text()
    assert made == committed, "run `make validate-page` and commit docs/validation.md"
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


def test_a_no_effect_claim_states_the_bound_its_seeds_support():
    from demcal.studies.validation.tables import Measured

    a = Measured("fit", 22.0, 1.0, 3, 3, 600.0)
    b = Measured("fit", 22.2, 1.0, 3, 3, 600.0)
    # |0.2| + t(0.975, 4) × √2 = 0.2 + 2.776 × 1.414 = 4.1°: 3 seeds cannot rule out 4°
    assert b.effect_bound(a) == "|Δβ| < 4.1° at 95 % (3 and 3 seeds)"
    many = Measured("fit", 22.2, 0.3, 12, 12, 600.0)
    assert many.effect_bound(Measured("fit", 22.0, 0.3, 12, 12, 600.0)).startswith("|Δβ| < 1.1°")
    # 1.6 ± 0.4° over 40 seeds each leaves out zero: an effect, said with its interval
    on, off = Measured("fit", 24.0, 0.3, 40, 40, 600.0), Measured("fit", 22.4, 0.3, 40, 40, 600.0)
    assert on.effect_bound(off) == "an effect: Δβ from +0.8 to +2.4° at 95 % (40 and 40 seeds)"


def test_the_readme_table_is_what_the_committed_records_make(tmp_path):
    """README.md's comparing table is made from docs/records/validation/ alone."""
    import shutil

    root = Path(__file__).resolve().parents[1]
    readme = tmp_path / "README.md"
    shutil.copyfile(root / "README.md", readme)
    request = ValidationRequest(
        zhou_csv=ZHOU_CSV,
        docs=tmp_path / "docs",
        runs_dir=tmp_path / "runs",
        jobs=1,
        records=root / "docs" / "records" / "validation",
        budget_min=0.0,
        calibration_dir=tmp_path / "cal",
        readme=readme,
    )
    validate(request)
    assert readme.read_text() == (root / "README.md").read_text(), "run `make validate-page`"
