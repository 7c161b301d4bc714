"""Deck lines a case asks for only when it needs them: soft particles, torsion, the
thesis's protocol, the settled bed's dump."""

import re

import pytest

from demcal.case import case_from_dict, load_case
from demcal.core.errors import CaseError
from demcal.scene.deck import render_deck
from demcal.scene.plan import plan_scene
from demcal.scene.scenes import render_case_run

from .conftest import CASES


def deck_of(data: dict) -> str:
    return render_deck(plan_scene(case_from_dict(data)))


@pytest.mark.parametrize(
    ("particle_pa", "wall_pa", "soft"),
    [(2.16e6, 2.16e6, True), (2.16e6, 7e10, True), (5e6, 5e6, False), (1e8, 2.16e6, True)],
)
def test_soft_particles_only_below_5e6_pa(particle_pa, wall_pa, soft):
    deck = deck_of(
        {
            "material": {"elastic": {"youngs_modulus_pa": particle_pa, "poisson_ratio": 0.3}},
            "wall": {"youngs_modulus_pa": wall_pa, "poisson_ratio": 0.3},
        }
    )
    assert ("\nsoft_particles  yes\n" in deck) == soft


def test_no_packaged_case_stiffer_than_5e6_pa_is_soft():
    for path in sorted(CASES.glob("*.yaml")):
        case = load_case(path)
        deck = render_case_run(case).deck
        softest = min(case.material.elastic.youngs_pa, case.wall.youngs_pa)
        assert ("soft_particles" in deck) == (softest < 5e6), path.name
    assert "soft_particles  yes" in render_deck(plan_scene(load_case("zhou2002")))


def test_torsion_torque_ends_the_pair_style_and_every_wall_line():
    rolling = {"convention": "liggghts", "pp": 0.05, "pw": 0.1, "torsion_torque": True}
    deck = deck_of({"material": {"rolling_friction": rolling}})
    lines = [ln for ln in deck.splitlines() if "rolling_friction epsd2" in ln]
    assert len(lines) == 7  # the pair style, five primitive walls and the mesh floor
    assert all(ln.endswith(" torsionTorque on") for ln in lines)
    plain = deck_of({"material": {"rolling_friction": {**rolling, "torsion_torque": False}}})
    assert "torsionTorque" not in plain


def test_the_thesis_protocol_renders_the_thesis_end_time_and_a_fixed_settle():
    for name, end in (("thesis_spheres", 7), ("forma2", 5), ("forma3", 5), ("forma4", 4)):
        case = load_case(name).with_values({"run.protocol": "thesis"})
        deck = render_deck(plan_scene(case))
        assert f"variable        out_of_time equal time>={end}\n" in deck, name
        assert "variable        still equal 0" not in deck  # no rest rule for the settle
        assert re.search(r"if +\"\$\{out_of_time\} > 0\" then \"jump SELF at_rest\"", deck)
        assert "jump            SELF rest_loop" in deck
        assert '"${quiet} >= ' not in deck
    at_rest = render_deck(plan_scene(load_case("thesis_spheres")))
    assert "variable        out_of_time equal time>=20\n" in at_rest
    assert '"${quiet} >= ' in at_rest


def test_the_thesis_protocol_needs_a_shape_the_thesis_ran():
    clump = [{"x_m": 0, "y_m": 0, "z_m": 0, "radius_m": 0.004}]
    with pytest.raises(CaseError, match=r"run\.protocol: thesis"):
        case_from_dict(
            {"particles": {"shape": "custom", "clump": clump}, "run": {"protocol": "thesis"}}
        )


def test_every_deck_dumps_the_settled_bed_just_before_the_gates_open():
    deck = render_deck(plan_scene(load_case("thesis_spheres")))
    dump = deck.index("write_dump      all custom dump/settled.dump")
    assert deck.index("# 2. settle") < dump < deck.index("# 3. open both gates")
