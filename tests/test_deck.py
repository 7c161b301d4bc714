import itertools
import math
import os
import re
from dataclasses import fields, is_dataclass

import pytest

from demcal.case import case_from_dict, load_case
from demcal.physics.contact_mechanics import STANDARD_GRAVITY_M_S2
from demcal.scene.deck import format_number, render_deck, render_run
from demcal.scene.plan import Scene, plan_scene
from demcal.scene.seeds import liggghts_seeds
from demcal.studies.fidelity import CAREFUL_SETTING

from .conftest import CASES

GOLDEN = CASES.parent / "tests" / "golden" / "glass_spheres.in.flowbox"
# The careful setting renders, byte for byte, the deck every run had before the faster
# defaults (pinned at 0d8fb84), with the settled bed's dump added on 2026-12-20 (the
# one line every deck gained then; it changes nothing of the trajectory).
CAREFUL_GOLDEN = CASES.parent / "tests" / "golden" / "glass_spheres_careful.in.flowbox"
CAREFUL = [f"{key}={value}" for key, value in CAREFUL_SETTING.items()]


def deck_of(data: dict) -> str:
    return render_deck(plan_scene(case_from_dict(data)))


def test_reference_deck_matches_golden_file():
    deck = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml")))
    if os.environ.get("DEMCAL_UPDATE_GOLDEN"):
        GOLDEN.write_text(deck)
    assert deck == GOLDEN.read_text(), "set DEMCAL_UPDATE_GOLDEN=1 to accept a deliberate change"


DAMPING = ["material.rolling_friction.viscous_damping.pp=0.3",
           "material.rolling_friction.viscous_damping.pw=0.2"]  # fmt: skip
ROLLING_MODELS = {
    "epsd2": [],
    "cdt": [],
    "epsd": DAMPING,
    "epsd3": [*DAMPING, "material.rolling_friction.stiffness=3"],
}


@pytest.mark.parametrize("model", ROLLING_MODELS)
def test_thesis_deck_under_each_rolling_model_matches_its_golden_file(model):
    overrides = [f"material.rolling_friction.model={model}", *ROLLING_MODELS[model]]
    deck = render_deck(plan_scene(load_case(CASES / "thesis_spheres.yaml", overrides)))
    golden = GOLDEN.parent / f"thesis_spheres_{model}.in.flowbox"
    if os.environ.get("DEMCAL_UPDATE_GOLDEN"):
        golden.write_text(deck)
    assert deck == golden.read_text(), "set DEMCAL_UPDATE_GOLDEN=1 to accept a deliberate change"
    # the EDEM RVD coefficients pass unchanged; only the chosen model's lines are there
    assert "coefficientRollingFriction peratomtypepair 2 0.05 0.1 0.1 0.1\n" in deck
    assert deck.count(f"rolling_friction {model} ") + deck.count(f"rolling_friction {model}\n") > 1
    assert ("coefficientRollingViscousDamping peratomtypepair 2 0.3 0.2 0.2 0.2" in deck) == (
        model in ("epsd", "epsd3")
    )
    assert ("rollingStiffness scalar 3\n" in deck) == (model == "epsd3")


def test_careful_setting_renders_the_earlier_reference_deck():
    deck = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml", CAREFUL)))
    assert deck == CAREFUL_GOLDEN.read_text()


def test_default_deck_rains_the_bed_settles_until_still_and_waits_for_the_heap():
    deck = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml")))
    # rained from 36 d at 2000 grains per second (the packed bed read 1.6° low)
    assert "nparticles 2000 particlerate 2000 insert_every" in deck
    fill_top = float(re.search(r"^region\s+fill block( \S+){5} (\S+) units box", deck, re.M)[2])
    assert fill_top == pytest.approx(0.36)  # the case's fill height, 36 d
    packed = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml", ["run.bed=pack"])))
    # a packed bed: every grain asked for in the first 0.05 s batch, into a low layer
    assert "nparticles 2000 particlerate 40000 insert_every" in packed
    top = float(re.search(r"^region\s+fill block( \S+){5} (\S+) units box", packed, re.M)[2])
    assert 0.15 < top < 0.30
    assert 'if              "${still} < 2 && $(step) < ${settle_until}"' in deck
    # 30 columns of 1 d across the 30 d plate, each watched against its window's start
    assert len(re.findall(r"^region\s+column\d+ block", deck, re.M)) == 30
    assert "+abs(v_column30-v_ref30)" in deck and "${moved_now}>2" in deck
    assert "calm equal" not in deck  # the kinetic rule's lines are left out
    careful = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml", CAREFUL)))
    assert "column1" not in careful and "settle_loop" not in careful


def test_heap_columns_are_capped_on_a_long_plate():
    deck = deck_of(
        {"geometry": {"box_length_d": 200, "plate_width_d": 190}, "particles": {"count": 4000}}
    )
    assert len(re.findall(r"^region\s+column\d+ block", deck, re.M)) == 48


def test_reference_deck_has_the_reference_numbers():
    deck = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml")))
    assert re.search(r"^timestep\s+4\.65\d*e-05$", deck, re.M)  # 0.5 × T_R 9.31e-5 s
    assert "youngsModulus peratomtype 216060000 216060000" in deck
    assert "coefficientFriction peratomtypepair 2 0.4 0.6 0.6 0.6" in deck
    assert "coefficientRollingFriction peratomtypepair 2 0.02 0.02 0.02 0.02" in deck
    assert "xplane -0.2" in deck and "xplane 0.2" in deck
    assert "yplane 0.04" in deck
    assert "nparticles 2000" in deck
    assert "processors" not in deck


def test_no_rolling_friction_model_when_mu_r_is_zero():
    deck = deck_of({"material": {"rolling_friction": {"convention": "length_m", "pp": 0, "pw": 0}}})
    assert "rolling_friction" not in deck
    assert "coefficientRollingFriction" not in deck
    assert "model hertz tangential history primitive" in deck


def test_mpi_ranks_split_the_long_axis():
    assert re.search(r"^processors\s+2 1 1$", deck_of({"mpi_ranks": 2}), re.M)
    # a thick box is split across its thickness too, never in z
    thick = {"mpi_ranks": 4, "geometry": {"box_thickness_d": 24}}
    assert re.search(r"^processors\s+2 2 1$", deck_of(thick), re.M)


def test_meshes_cover_plate_and_gates():
    run = render_run(plan_scene(case_from_dict({})))
    assert set(run.files) == {
        "in.flowbox",
        "meshes/plate.stl",
        "meshes/gate_left.stl",
        "meshes/gate_right.stl",
    }
    plate = run.files["meshes/plate.stl"]
    assert plate.count("facet normal 0 0 1") == 2
    assert "vertex -0.15 0.0 0.0" in plate and "vertex 0.15 0.04 0.0" in plate
    assert "vertex -0.2 0.0 0.0" in run.files["meshes/gate_left.stl"]


def test_seeds_are_distinct_primes_above_10000():
    for seed in (0, 1, 2, 999_999):
        triple = liggghts_seeds(seed)
        assert len(set(triple)) == 3
        assert all(p > 10000 and all(p % k for k in range(2, int(p**0.5) + 1)) for p in triple)
    assert liggghts_seeds(1) != liggghts_seeds(2)
    assert f"seed {liggghts_seeds(4)[2]}" in deck_of({"run": {"seed": 4}})


def _strings_in(value, path="scene"):
    if isinstance(value, str):
        yield path
    elif is_dataclass(value):
        for f in fields(value):
            yield from _strings_in(getattr(value, f.name), f"{path}.{f.name}")
    elif isinstance(value, (tuple, list)):
        for i, item in enumerate(value):
            yield from _strings_in(item, f"{path}[{i}]")


def test_scene_holds_numbers_only():
    # The deck context is the scene: with no string in it, no case text can reach a deck.
    scene = plan_scene(case_from_dict({"name": "x"}))
    assert isinstance(scene, Scene)
    assert list(_strings_in(scene)) == []


def test_case_strings_never_reach_the_deck():
    deck = deck_of({"name": "evil_name"})
    assert "evil_name" not in deck
    assert not re.search(r"^\s*(shell|include)\b", deck, re.M)


@pytest.mark.parametrize("bad", ["1; shell ls", None, True, float("nan"), float("inf")])
def test_number_filter_refuses_non_numbers(bad):
    with pytest.raises((TypeError, ValueError)):
        format_number(bad)


def test_number_filter_formats():
    assert format_number(2000) == "2000"
    assert format_number(0.0) == "0.0"
    assert format_number(-0.0) == "0.0"
    assert format_number(1.8617821607565516e-05) == "1.86178216076e-05"


def test_real_glass_stiffness_gets_hard_particles():
    stiff = render_deck(plan_scene(load_case(CASES / "stability" / "glass_stiff.yaml")))
    assert re.search(r"^hard_particles\s+yes$", stiff, re.M)
    reference = render_deck(plan_scene(load_case(CASES / "glass_spheres.yaml")))
    assert "hard_particles" not in reference


def test_packed_layer_holds_the_grains_at_the_pack_fraction():
    from demcal.scene.plan import PACK_FILL_FRACTION

    scene = plan_scene(load_case(CASES / "glass_spheres.yaml", ["run.bed=pack"]))
    f = scene.fill_region
    region = (f.x_max - f.x_min) * (f.y_max - f.y_min) * (f.z_max - f.z_min)
    grains = scene.count * math.pi / 6 * scene.diameter_m**3
    assert grains / region == pytest.approx(PACK_FILL_FRACTION)
    # a rained bed keeps the case's fill height
    rained = plan_scene(load_case(CASES / "glass_spheres.yaml"))
    assert rained.fill_region.z_max == pytest.approx(36 * scene.diameter_m)
    # never above the fill height either: a sparse bed packs no higher than it rains
    sparse = plan_scene(
        case_from_dict(
            {
                "particles": {"count": 3000},
                "geometry": {"box_height_d": 60, "fill_height_d": 30, "bed_height_d": 20},
                "run": {"bed": "pack"},
            }
        )
    )
    assert sparse.fill_region.z_max == pytest.approx(30 * scene.diameter_m)


def test_heap_columns_tile_the_plate_and_the_thresholds_scale_with_the_grain():
    scene = plan_scene(load_case(CASES / "glass_spheres.yaml"))
    columns = scene.heap_columns
    assert columns[0].x_min == pytest.approx(scene.box.plate_x_min)
    assert columns[-1].x_max == pytest.approx(scene.box.plate_x_max)
    assert all(a.x_max == pytest.approx(b.x_min) for a, b in itertools.pairwise(columns))
    m_g_d = scene.grain.mass_kg * STANDARD_GRAVITY_M_S2 * scene.diameter_m
    assert scene.stages.settle_ke_threshold_j == pytest.approx(1e-3 * m_g_d)
    assert scene.stages.heap_tolerance_spheres == 2
    wide = plan_scene(load_case(CASES / "glass_spheres.yaml", ["run.rest.column_width_d=3"]))
    assert len(wide.heap_columns) == 10
    kinetic = plan_scene(load_case(CASES / "glass_spheres.yaml", ["run.rest.rule=kinetic"]))
    assert kinetic.heap_columns == () and not kinetic.stages.heap_rule


@pytest.mark.parametrize("shape", ["sphere", "forma2", "forma4"])
@pytest.mark.parametrize("convention", ["length_m", "edem_standard", "edem_rvd"])
def test_the_calibration_bound_reaches_the_deck_as_the_liggghts_bound(shape, convention):
    # one radius converts both ways: the ladder's μr bound (LIGGGHTS 0.4, in the case's
    # convention) renders as 0.4 in the deck, for spheres and clumps alike
    from demcal.calibrate.inputs.friction_case import FrictionCase
    from demcal.calibrate.ladder.rungs import Point

    rolling = {"convention": convention, "pp": 0.05 if convention != "length_m" else 0.05e-3,
               "pw": 0.1 if convention != "length_m" else 0.1e-3}  # fmt: skip
    data = {"particles": {"shape": shape, "count": 1000}, "material": {"rolling_friction": rolling}}
    friction = FrictionCase(case_from_dict(data))
    top = friction.mu_r_bounds()[1]
    deck = render_deck(plan_scene(friction.case_at(Point.of(0.4, top))))
    assert "coefficientRollingFriction peratomtypepair 2 0.4 " in deck


@pytest.mark.parametrize("name", ["thesis_spheres", "glass_spheres"])
def test_each_plain_benchmark_deck_holds_its_cases_material(name):
    """`make bench` compares demcal with a hand-written deck of the same scene: the same
    materials, contact model, walls and grain (benchmarks/plain/<case>.in)."""
    plain = (CASES.parent / "benchmarks" / "plain" / f"{name}.in").read_text().splitlines()
    ours = render_deck(plan_scene(load_case(CASES / f"{name}.yaml"))).splitlines()

    def lines(deck, *words):
        return [" ".join(line.split()) for line in deck if any(w in line for w in words)]

    same = ("property/global", "pair_style", "particletemplate", "xplane", "yplane")
    assert lines(plain, *same) == lines(ours, *same)
