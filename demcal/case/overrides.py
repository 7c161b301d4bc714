"""The ``--set key.path=value`` language of the command line: text in, a changed
case mapping out. Only the command line's edge speaks it; the library edits cases
with `Case.with_values`."""

from __future__ import annotations

import re
from typing import Any

from demcal.case.yaml_io import parse_yaml
from demcal.core.errors import CaseError
from demcal.core.numbers import MAX_GRID_VALUES

_KEY_PATH = re.compile(r"^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)*$")
# The deepest key of a case is four names deep (material.cohesion.surface_energy_j_m2.pp).
MAX_KEY_DEPTH = 6
MAX_VALUE_CHARS = 10_000


def apply_override(data: dict[str, Any], assignment: str) -> dict[str, Any]:
    """Return a copy of ``data`` with one ``key.path=value`` override applied.

    The value is read as a YAML scalar or flow list (``0.6``, ``1e-4``, ``[0.1, 0.9]``).
    """
    if "=" not in assignment:
        raise CaseError(f"--set {assignment!r}: expected key.path=value")
    path, _, raw = assignment.partition("=")
    path = path.strip()
    if path.count(".") >= MAX_KEY_DEPTH:
        raise CaseError(
            f"--set {path[:60]}…: a key path is at most {MAX_KEY_DEPTH} names deep "
            "(the deepest case key has four)"
        )
    if len(raw) > MAX_VALUE_CHARS:
        raise CaseError(f"--set {path}: the value is longer than {MAX_VALUE_CHARS} characters")
    if not _KEY_PATH.match(path):
        raise CaseError(
            f"--set {assignment!r}: key path must be dot-separated lower-case names, "
            "e.g. material.static_friction.pp"
        )
    value = parse_yaml(raw, f"--set {path}")
    if isinstance(value, dict):
        raise CaseError(f"--set {path}: give one value, not a mapping")
    result = _deep_copy(data)
    node = result
    keys = path.split(".")
    for depth, key in enumerate(keys[:-1]):
        child = node.setdefault(key, {})
        if not isinstance(child, dict):
            raise CaseError(f"--set {path}: {'.'.join(keys[: depth + 1])} is not a section")
        node = child
    node[keys[-1]] = value
    return result


def _deep_copy(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _deep_copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_deep_copy(v) for v in data]
    return data


def parse_vary(text: str) -> tuple[str, list[Any]]:
    """``KEY=V1,V2,...`` (``--vary``, ``--knob``) into the key and its values, each read
    as YAML (``0.4``, ``1e-4``, ``null``)."""
    if "=" not in text:
        raise CaseError(f"--vary {text!r}: expected KEY=V1,V2,...")
    key, _, raw = text.partition("=")
    key = key.strip()
    parts = [v.strip() for v in raw.split(",")]
    if not raw.strip() or any(not v for v in parts):
        raise CaseError(f"--vary {text!r}: give values separated by single commas (V1,V2)")
    if len(parts) > MAX_GRID_VALUES:
        raise CaseError(f"--vary {key}: at most {MAX_GRID_VALUES} values, got {len(parts)}")
    return key, [parse_yaml(v, f"--vary {key}") for v in parts]
