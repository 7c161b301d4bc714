"""Decks hold only what their scene needs: spheres, clumps, cohesion, size distributions."""

import math

import pytest

from demcal.case import case_from_dict
from demcal.core.errors import CaseError
from demcal.physics.contact_mechanics import (
    cohesion_energy_density,
    effective_youngs_modulus,
    jkr_pull_off_force,
)
from demcal.scene.deck import render_deck
from demcal.scene.grain import normal_size_classes
from demcal.scene.plan import plan_scene

COHESIVE = {"cohesion": {"surface_energy_j_m2": {"pp": 0.15, "pw": 0.01}}}


def deck_of(data: dict) -> str:
    return render_deck(plan_scene(case_from_dict(data)))


def test_sphere_deck_has_no_clump_or_cohesion_lines():
    deck = deck_of({})
    for absent in ("multisphere", "cohesion", "cohesionEnergyDensity", " mol ", "numberbased"):
        assert absent not in deck
    assert "particletemplate/sphere" in deck and "nve/sphere" in deck


@pytest.mark.parametrize("shape", ["forma2", "forma3", "forma4"])
def test_clump_deck(shape):
    deck = deck_of({"particles": {"shape": shape, "count": 1000}})
    n = int(shape[-1])
    assert "particletemplate/multisphere" in deck and f"nspheres {n} " in deck
    assert "particletemplate/sphere" not in deck
    assert "fix             integrate all multisphere allow_group_and_set yes" in deck
    assert "delete_atoms    region drained mol yes" in deck
    assert "custom dump/final.dump id type mol x y z" in deck
    assert f"DEMCAL inserted $(count(all)) of {1000 * n}" in deck  # atoms, n per clump
    assert "nparticles 1000 " in deck  # clumps


def test_forma1_is_a_plain_sphere():
    deck = deck_of({"particles": {"shape": "forma1"}})
    assert "multisphere" not in deck and "radius constant 0.005" in deck


def test_cohesive_deck():
    deck = deck_of({"material": COHESIVE})
    assert (
        "pair_style      gran model hertz tangential history cohesion sjkr rolling_friction epsd2"
        in deck
    )
    assert "cohesionEnergyDensity peratomtypepair 2 611" in deck
    assert deck.count("cohesion sjkr") == 7  # the pair style and six walls
    sjkr2 = deck_of({"material": {"cohesion": {"model": "sjkr2", **COHESIVE["cohesion"]}}})
    assert "cohesion sjkr2" in sjkr2
    direct = deck_of(
        {"material": {"cohesion": {"energy_density_j_m3": {"pp": 3.0e5, "pw": 1.0e5}}}}
    )
    assert "cohesionEnergyDensity peratomtypepair 2 300000 100000 100000 100000" in direct


def test_size_distribution_deck_and_time_step():
    scene = plan_scene(case_from_dict({"particles": {"size_sd_fraction": 0.05}}))
    deck = render_deck(scene)
    assert "particledistribution/discrete/numberbased" in deck
    assert deck.count("particletemplate/sphere") == 7
    fractions = [w for _, w in scene.grain.size_classes]
    assert sum(fractions) == pytest.approx(1.0)
    radii = [r for r, _ in scene.grain.size_classes]
    assert min(radii) == pytest.approx(0.005 * (1 - 0.05 * 3 * 6 / 7))
    mono = plan_scene(case_from_dict({}))
    # the time step follows the smallest class
    assert scene.time_step_s == pytest.approx(mono.time_step_s * min(radii) / 0.005)


def test_normal_classes_are_symmetric_and_weighted():
    classes = normal_size_classes(1.0, 0.1)
    weights = [w for _, w in classes]
    assert weights == pytest.approx(weights[::-1])
    assert max(weights) == weights[len(weights) // 2]
    mean = sum(r * w for r, w in classes)
    assert mean == pytest.approx(1.0)
    sd = math.sqrt(sum(w * (r - mean) ** 2 for r, w in classes))
    assert sd == pytest.approx(0.1, rel=0.1)


def test_clump_time_step_is_that_of_its_smallest_sphere():
    # shapes.csv gives 5.59e-5 s for Forma 2 and 3: the Rayleigh time of their 3 mm spheres
    for shape in ("forma2", "forma3"):
        scene = plan_scene(case_from_dict({"particles": {"shape": shape, "count": 1000}}))
        assert scene.rayleigh_time_s == pytest.approx(5.59e-5, rel=2e-3)


def test_cohesion_mapping_matches_the_jkr_pull_off_at_the_hertz_overlap():
    gamma, r_eff = 0.15, 0.0025
    e_eff = effective_youngs_modulus(2.16e8, 0.3, 2.16e8, 0.3)
    k = cohesion_energy_density(gamma, r_eff, e_eff)
    pull_off = jkr_pull_off_force(gamma, r_eff)
    # at δ0 the Hertz force equals the pull-off force, and so does SJKR's k π R* δ0
    delta0 = (3 * pull_off / (4 * e_eff * math.sqrt(r_eff))) ** (2 / 3)
    assert k * math.pi * r_eff * delta0 == pytest.approx(pull_off, rel=1e-9)
    assert 5e5 < k < 7e5
    assert cohesion_energy_density(0.0, r_eff, e_eff) == 0.0


@pytest.mark.parametrize(
    ("particles", "hint"),
    [
        ({"shape": "custom"}, "needs clump"),
        (
            {"shape": "sphere", "clump": [{"x_m": 0, "y_m": 0, "z_m": 0, "radius_m": 0.004}]},
            "only for shape custom",
        ),
        (
            {"shape": "custom", "clump": [{"x_m": 0.004, "y_m": 0, "z_m": 0, "radius_m": 0.002}]},
            "outside the envelope",
        ),
        (
            {"shape": "custom", "clump": [{"x_m": 0, "y_m": 0, "z_m": 0, "radius_m": -1}]},
            "radius_m",
        ),
        ({"shape": "forma2", "size_sd_fraction": 0.05}, "spheres only"),
        ({"shape": "cube"}, "particles.shape"),
    ],
)
def test_bad_shapes(particles, hint):
    with pytest.raises(CaseError, match=hint):
        case_from_dict({"particles": particles})


def test_clumps_split_over_mpi_ranks_like_spheres():
    # fix multisphere keeps its bodies' data on every process (LIGGGHTS docs); the
    # deck splits the box along x as for spheres
    case = case_from_dict({"particles": {"shape": "forma3", "count": 1000}, "mpi_ranks": 2})
    deck = render_deck(plan_scene(case))
    assert "processors      2 1 1" in deck and "fix             integrate all multisphere" in deck


def test_cohesion_needs_one_form():
    with pytest.raises(CaseError, match="one of them"):
        case_from_dict({"material": {"cohesion": {"model": "sjkr"}}})


def test_custom_clump_deck():
    clump = [
        {"x_m": -0.002, "y_m": 0.0, "z_m": 0.0, "radius_m": 0.003},
        {"x_m": 0.002, "y_m": 0.0, "z_m": 0.0, "radius_m": 0.002},
    ]
    deck = deck_of({"particles": {"shape": "custom", "clump": clump, "count": 1000}})
    assert "nspheres 2 ntry 1000000 spheres -0.002 0.0 0.0 0.003 0.002 0.0 0.0 0.002 type 1" in deck


def test_fixed_end_time_deck():
    deck = deck_of({"run": {"rest": {"rule": "fixed_time"}, "max_time_s": 7.0}})
    assert 'if              "${out_of_time} > 0" then "jump SELF at_rest"' in deck
    assert '"${quiet} >=' not in deck


def test_fixed_end_knob_of_the_fidelity_study():
    from demcal.studies.fidelity import knob_case

    base = case_from_dict({})
    case = knob_case(base, "fixed_end_s", 7)
    assert case.run.rest.rule == "fixed_time" and case.run.max_time_s == 7.0
    assert knob_case(base, "fixed_end_s", None) == base
