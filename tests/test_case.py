from pathlib import Path

import pytest

from demcal.case import Case, case_from_dict, load_case
from demcal.case.overrides import apply_override
from demcal.case.yaml_io import parse_yaml
from demcal.core.errors import CaseError

from .conftest import CASES, write


def error_of(data: dict) -> str:
    with pytest.raises(CaseError) as info:
        case_from_dict(data, "c.yaml")
    message = str(info.value)
    assert "\n" not in message
    return message


def test_defaults_are_the_reference_scene():
    case = Case()
    assert case.particles.count == 2000
    assert case.particles.diameter_m == 0.010
    assert case.material.elastic.youngs_pa == pytest.approx(2.16e8, rel=1e-3)
    assert case.material.static_friction.pp == 0.4
    assert case.material.static_friction.pw == 0.6
    assert case.material.rolling_friction.convention == "length_m"
    assert case.geometry.box_length_d == 40
    assert case.geometry.plate_width_d == 30
    # the fast defaults the fidelity studies chose (docs/fidelity_*.md)
    assert case.run.time_step_fraction == 0.5
    assert (case.run.bed, case.run.settle, case.run.rest.rule) == ("rain", "still", "heap")
    assert case.run.settle_time_s == 1.0


def test_reference_case_file_is_the_reference_scene():
    case = load_case(CASES / "glass_spheres.yaml")
    assert case.model_dump(exclude={"name"}) == Case().model_dump(exclude={"name"})


def test_shipped_cases_load():
    for path in CASES.glob("*.yaml"):
        assert load_case(path).name


@pytest.mark.parametrize(
    ("data", "key", "hint"),
    [
        (
            {"material": {"elastic": {"poisson_ratio": 0.5}}},
            "material.elastic.poisson_ratio",
            "0.5",
        ),
        ({"material": {"elastic": {"poisson_ratio": 0.0}}}, "material.elastic.poisson_ratio", "0"),
        ({"material": {"static_friction": {"pp": -0.1}}}, "material.static_friction.pp", "0"),
        ({"particles": {"count": 0}}, "particles.count", "1"),
        ({"particles": {"count": 2.5}}, "particles.count", "integer"),
        ({"particles": {"diameter_m": "10 mm"}}, "particles.diameter_m", "number"),
        ({"particles": {"diameter_m": float("nan")}}, "particles.diameter_m", "finite"),
        ({"run": {"time_step_fraction": 1.0}}, "run", "Rayleigh"),
        ({"run": {"time_step_fraction": 0}}, "run.time_step_fraction", "0"),
        ({"material": {"restitution": {"pp": 0}}}, "material.restitution.pp", "0"),
        ({"material": {"restitution": {"pw": 1.2}}}, "material.restitution.pw", "1"),
        ({"particles": {"colour": "red"}}, "particles.colour", "count, density_kg_m3, diameter_m"),
        ({"partciles": {}}, "partciles", "particles"),
        ({"material": {"rolling_friction": {"pp": 0.1, "pw": 0.1}}}, "convention", "required"),
        (
            {"material": {"rolling_friction": {"convention": "mm", "pp": 0.1, "pw": 0.1}}},
            "material.rolling_friction.convention",
            "length_m",
        ),
        ({"geometry": {"plate_width_d": 40}}, "geometry", "box_length_d"),
        ({"particles": {"count": 5000}}, "particles.count", "bed_height_d"),
        ({"material": {"elastic": {"youngs_modulus_pa": 5e4}}}, "material.elastic", "1e+05"),
        (
            {"material": {"elastic": {"youngs_modulus_pa": 1e8, "shear_modulus_pa": 4e7}}},
            "material.elastic",
            "not both",
        ),
        ({"run": {"max_time_s": 2.0}}, "run", "max_time_s"),
        ({"measure": {"band": [0.8, 0.2]}}, "measure", "low < high"),
        ({"name": "../etc"}, "name", "letters, digits"),
        ({"mpi_ranks": 0}, "mpi_ranks", "1"),
    ],
)
def test_invalid_values_name_the_key(data, key, hint):
    message = error_of(data)
    assert message.startswith("c.yaml: ")
    assert key in message
    assert hint in message


def _rolling(**values):
    return {"material": {"rolling_friction": {"convention": "edem_rvd", "pp": 0.05, "pw": 0.1,
                                              **values}}}  # fmt: skip


def test_bare_edem_convention_is_refused_naming_both_edem_models():
    message = error_of(_rolling(convention="edem"))
    assert "material.rolling_friction.convention" in message
    assert "edem_rvd" in message and "edem_standard" in message and "thesis" in message
    assert message.count("\n") == 0


@pytest.mark.parametrize(
    ("values", "hint"),
    [
        ({"model": "epsd"}, "needs viscous_damping"),
        ({"model": "epsd3"}, "needs viscous_damping"),
        ({"model": "epsd2", "viscous_damping": {"pp": 0.3, "pw": 0.3}}, "only for the epsd"),
        ({"model": "cdt", "viscous_damping": {"pp": 0.3, "pw": 0.3}}, "only for the epsd"),
        ({"model": "epsd", "viscous_damping": {"pp": 0.3, "pw": 0.3}, "stiffness": 3},
         "only for the epsd3"),
        ({"model": "epsd3", "viscous_damping": {"pp": 0.3, "pw": 0.3}, "stiffness": 0.5}, "1"),
        ({"model": "epsd3", "viscous_damping": {"pp": 1.3, "pw": 0.3}}, "1"),
        ({"model": "luding"}, "epsd2"),
    ],
)  # fmt: skip
def test_rolling_model_coefficients_are_required_and_refused_by_model(values, hint):
    message = error_of(_rolling(**values))
    assert "material.rolling_friction" in message
    assert hint in message


def test_rolling_model_defaults_to_epsd2_and_epsd3_stiffness_to_epsd_value():
    assert case_from_dict(_rolling()).material.rolling_friction.model == "epsd2"
    damped = _rolling(model="epsd3", viscous_damping={"pp": 0.3, "pw": 0.2})
    assert case_from_dict(damped).material.rolling_friction.rolling_stiffness == 2.25


def test_unsafe_time_step_is_opt_in():
    case = case_from_dict({"run": {"time_step_fraction": 5.0, "unsafe_time_step": True}})
    assert case.run.time_step_fraction == 5.0


def test_case_is_immutable():
    case = Case()
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        case.particles.count = 3  # type: ignore[misc]


def test_yaml_reads_exponents_as_floats():
    assert parse_yaml("a: 1e-4\nb: 5.0e-5\nc: -2E3", "t") == {"a": 1e-4, "b": 5e-5, "c": -2000.0}


@pytest.mark.parametrize(
    ("text", "hint"),
    [
        ("a: 1\na: 2\n", "duplicate key 'a'"),
        ("a: [1, 2\n", "not valid YAML"),
        ("a: !!python/object/apply:os.system ['echo hi']\n", "not valid YAML"),
    ],
)
def test_bad_yaml(text, hint):
    with pytest.raises(CaseError, match=hint):
        parse_yaml(text, "t.yaml")


def test_non_mapping_document(tmp_path: Path):
    path = write(tmp_path / "list.yaml", "- 1\n- 2\n")
    with pytest.raises(CaseError, match="must be a mapping"):
        load_case(path)


def test_missing_file(tmp_path: Path):
    with pytest.raises(CaseError, match="cannot read case file"):
        load_case(tmp_path / "nope.yaml")


def test_overrides_apply_and_validate(tmp_path: Path):
    path = write(tmp_path / "c.yaml", "particles: {count: 300}\n")
    case = load_case(
        path, ["material.static_friction.pp=0.9", "run.seed=7", "measure.band=[0.1, 0.9]"]
    )
    assert case.material.static_friction.pp == 0.9
    assert case.run.seed == 7
    assert case.measure.band == (0.1, 0.9)
    assert case.particles.count == 300
    with pytest.raises(CaseError, match=r"material\.static_friction\.pp"):
        load_case(path, ["material.static_friction.pp=-1"])


@pytest.mark.parametrize(
    ("assignment", "hint"),
    [
        ("material.static_friction.pp", "key.path=value"),
        ("Material..pp=1", "dot-separated"),
        ("particles=3", "with keys: clump, count"),
        ("particles.count.x=3", "not a section"),
        ("particles.count={a: 1}", "not a mapping"),
    ],
)
def test_malformed_overrides(assignment, hint):
    with pytest.raises(CaseError, match=hint):
        case_from_dict(apply_override({"particles": {"count": 5}}, assignment), "c")


def test_with_values_is_a_typed_edit_that_validates_again():
    base = load_case(CASES / "smoke.yaml")
    changed = base.with_values({"material.static_friction.pp": 0.6, "run.seed": 7})
    assert changed.material.static_friction.pp == 0.6 and changed.run.seed == 7
    assert base.material.static_friction.pp == 0.4 and base.run.seed == 1  # base untouched
    assert changed.with_values({"material.static_friction.pp": 0.4, "run.seed": 1}) == base
    section = base.with_values(
        {"material.rolling_friction": {"convention": "liggghts", "pp": 0.05, "pw": 0.1}}
    )
    assert section.material.rolling_friction.convention == "liggghts"
    with pytest.raises(CaseError, match=r"material\.static_friction\.pp: .*greater than or equal"):
        base.with_values({"material.static_friction.pp": -1.0})
    with pytest.raises(CaseError, match=r"material\.nope: not a section"):
        base.with_values({"material.nope.pp": 1.0})
    with pytest.raises(CaseError, match="unknown key"):
        base.with_values({"material.static_friction.pq": 1.0})


def test_the_default_view_dumps_as_before_the_view_existed():
    # journal headers and run records hash the dumped case: the walls view leaves no key
    case = load_case("smoke")
    assert "view" not in case.model_dump(mode="json")["measure"]
    outline = case.with_values({"measure.view": "outline"})
    assert outline.model_dump(mode="json")["measure"]["view"] == "outline"
    assert outline.measure.view == "outline" and case.measure.view == "walls"
