"""`Case`: one flow-box experiment, validated whole, and its one typed edit.

`Case.with_values({"material.static_friction.pp": 0.6, "run.seed": 2})` sets values
by key path and validates the result again; it is how the library changes a case
(a calibration point, a study setting). Text (``key=value``) is parsed only at the
command line's edge (`demcal.case.overrides`).
"""

from __future__ import annotations

import reprlib
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, ValidationError, model_serializer, model_validator

from demcal.case.calibration_settings import Calibration
from demcal.case.cost import COST_KEYS, MAX_GRAINS, grain_shape, least_heap_grains, run_cost
from demcal.case.sections import (
    THESIS_END_TIME_S,
    Elastic,
    Geometry,
    Material,
    Measure,
    Particles,
    Run,
    _Strict,
)
from demcal.case.shear_cell import ShearCell, default_dropped
from demcal.core.errors import CaseError
from demcal.core.text import escaped

# Random close packing of monodisperse spheres.
RANDOM_CLOSE_PACKING = 0.64


MAX_MPI_RANKS = 256  # the most MPI ranks one run may use


Scene = Literal["flow_box", "shear_cell"]


class Case(_Strict):
    """One experiment on one material. Immutable; ``model_dump()`` gives the resolved case.

    ``scene`` picks the test: ``flow_box`` (the default, the angle of repose) or
    ``shear_cell`` (a ring shear cell unrolled, ``shear``; docs/shear_cell.md), whose grain count
    follows from the cell (``particles.count`` is the flow box's).
    """

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")] = "case"
    particles: Particles = Particles()
    material: Material = Material()
    wall: Elastic = Elastic()
    geometry: Geometry = Geometry()
    run: Run = Run()
    measure: Measure = Measure()
    calibration: Calibration = Calibration()
    mpi_ranks: Annotated[int, Field(ge=1, le=MAX_MPI_RANKS)] = 1
    scene: Scene = "flow_box"
    shear: ShearCell = ShearCell()

    @model_serializer(mode="wrap")
    def _flow_box_dumps_as_before(self, handler: Any) -> Any:
        data = default_dropped(handler(self), "scene", "flow_box")
        return default_dropped(data, "shear", ShearCell().model_dump(mode="json"))

    @property
    def in_flow_box(self) -> bool:
        """Whether this case runs the flow box (the angle of repose)."""
        return self.scene == "flow_box"

    @property
    def bed_volume_m3(self) -> float:
        """The bed region, box length × thickness × bed height (m³)."""
        g = self.geometry
        return g.box_length_d * g.box_thickness_d * g.bed_height_d * self.particles.diameter_m**3

    @model_validator(mode="after")
    def _affordable(self) -> Case:
        if self.particles.count > MAX_GRAINS:
            cost = run_cost(self)
            raise ValueError(
                f"particles.count: {self.particles.count} grains would need about "
                f"{cost.memory_gb:.3g} GB of memory and {cost.cpu_hours:.3g} CPU-hours per run "
                f"(up to run.max_time_s); demcal takes at most {MAX_GRAINS}"
            )
        why = run_cost(self).refusal()
        if why is not None:
            raise ValueError(f"this run would need {why}; lower the cost through {COST_KEYS}")
        return self

    @model_validator(mode="after")
    def _thesis_knows_the_shape(self) -> Case:
        if self.run.protocol == "thesis" and self.particles.shape not in THESIS_END_TIME_S:
            raise ValueError(
                f"run.protocol: thesis has an end time for {sorted(THESIS_END_TIME_S)}, not "
                f"for shape {self.particles.shape}; use run.rest.rule: fixed_time with "
                "run.max_time_s"
            )
        return self

    @model_validator(mode="after")
    def _can_leave_a_heap(self) -> Case:
        if not self.in_flow_box:
            return self
        least = least_heap_grains(self)
        if self.particles.count < least:
            raise ValueError(
                f"particles.count: {self.particles.count} grains cannot leave a measurable "
                f"heap on the {self.geometry.plate_width_d:g} d plate (at least {least})"
            )
        return self

    @model_validator(mode="after")
    def _bed_fits(self) -> Case:
        # More grains than random close packing cannot lie in the bed, whatever the
        # insertion does.
        if not self.in_flow_box:
            return self
        g = self.geometry
        grain_volume = grain_shape(self.particles).volume_m3 * self.particles.count
        fraction = grain_volume / self.bed_volume_m3
        if fraction > RANDOM_CLOSE_PACKING:
            raise ValueError(
                f"particles.count: {self.particles.count} grains need a solid fraction of "
                f"{fraction:.2f} in the "
                f"{g.box_length_d:g} d × {g.box_thickness_d:g} d × {g.bed_height_d:g} d bed; "
                "random close packing is 0.64: raise geometry.bed_height_d or lower "
                "particles.count"
            )
        return self

    def with_values(self, values: Mapping[str, Any], source: str | None = None) -> Case:
        """This case with each ``key.path`` set to its value, validated again (CaseError
        naming the key path and ``source``). A value may be a whole section (a mapping).

        The edit starts from the resolved case, so the result is the same whether this
        case came from a short file or a long one.
        """
        data = self.model_dump(mode="json")
        for name in type(self).model_fields:  # the sections a dump leaves out at their default
            data.setdefault(name, _plain(getattr(self, name)))
        for path, value in values.items():
            node = data
            keys = path.split(".")
            for depth, key in enumerate(keys[:-1]):
                child = node.get(key)
                if not isinstance(child, dict):
                    raise CaseError(f"{'.'.join(keys[: depth + 1])}: not a section of a case")
                node = child
            node[keys[-1]] = _plain(value)
        where = source or f"{self.name} with " + ", ".join(
            f"{path} {value!r}" for path, value in values.items()
        )
        return case_from_dict(data, where)


def _plain(value: Any) -> Any:
    """A value as the JSON dump of a case holds it (tuples as lists, models as dicts)."""
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


# What a key's unit suffix means, said beside a refused value (longest suffix first).
UNIT_WORDS = (
    ("_kg_m3", "kg/m³"),
    ("_pa", "Pa"),
    ("_deg", "degrees"),
    ("_m", "metres"),
    ("_s", "seconds"),
)


def _describe_error(error: Mapping[str, Any]) -> str:
    loc = ".".join(str(part) for part in error["loc"])
    kind = error["type"]
    if kind == "extra_forbidden":
        valid = _valid_keys(error["loc"][:-1])
        return f"{loc}: unknown key; valid keys here: {', '.join(valid)}"
    if kind == "string_pattern_mismatch" and error["loc"] == ("name",):
        return (
            f"name: use letters, digits, '_', '.' and '-' (at most 64, not starting with '.'), "
            f"got {_shown(error['input'])}"
        )
    if kind in ("model_type", "dict_type"):
        valid = _valid_keys(error["loc"])
        return f"{loc}: must be a section (a mapping) with keys: {', '.join(valid)}"
    message = error["msg"]
    if message.startswith("Value error, "):
        message = message[len("Value error, ") :]
    unit = next((u for suffix, u in UNIT_WORDS if loc.endswith(suffix)), None)
    prefix = (f"{loc} (in {unit}): " if unit else f"{loc}: ") if loc else ""
    if "input" in error and kind != "missing" and not isinstance(error["input"], dict):
        return f"{prefix}{message} (got {_shown(error['input'])})"
    return f"{prefix}{message}"


# A message shows this much of a bad value (a 10 000-sphere clump is no one-liner).
MAX_SHOWN_CHARS = 80
# Errors named in one message; more are counted.
MAX_ERRORS_SHOWN = 3


# repr that stops early: a value built from YAML aliases may hold millions of leaves, and
# a full repr of it would hang the message before it is cut
_SHORT_REPR = reprlib.Repr()  # (keyword arguments only from Python 3.12)
_SHORT_REPR.maxlevel = 4
_SHORT_REPR.maxlist = _SHORT_REPR.maxtuple = _SHORT_REPR.maxdict = 8
_SHORT_REPR.maxstring = _SHORT_REPR.maxother = 60


def _shown(value: Any) -> str:
    text = escaped(_SHORT_REPR.repr(value))
    return text if len(text) <= MAX_SHOWN_CHARS else text[: MAX_SHOWN_CHARS - 1] + "…"


def _valid_keys(loc: tuple[Any, ...]) -> list[str]:
    model: Any = Case
    for part in loc:
        field = getattr(model, "model_fields", {}).get(part)
        if field is None:
            return []
        annotation = field.annotation
        candidates = [annotation, *getattr(annotation, "__args__", ())]
        model = next(
            (c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), None
        )
        if model is None:
            return []
    return sorted(model.model_fields)


def case_from_dict(data: Any, source: str = "case") -> Case:
    """Validate a parsed case mapping; raise CaseError naming the first bad key path."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise CaseError(f"{source}: a case must be a mapping of keys, got {type(data).__name__}")
    try:
        return Case.model_validate(data)
    except ValidationError as err:
        errors = err.errors()
        named = "; ".join(_describe_error(e) for e in errors[:MAX_ERRORS_SHOWN])
        rest = len(errors) - MAX_ERRORS_SHOWN
        more = f"; and {rest} more" if rest > 0 else ""
        raise CaseError(f"{source}: {named}{more}") from None
