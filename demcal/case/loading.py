"""Case files: read (size-limited, UTF-8), parsed as YAML, ``--set`` overrides
applied, validated into a `Case`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from demcal.case.model import Case, case_from_dict
from demcal.case.overrides import apply_override
from demcal.case.yaml_io import parse_yaml
from demcal.errors import CaseError

MAX_CASE_BYTES = 1_000_000


def read_case_data(path: str | Path) -> dict[str, Any]:
    """Read a case file into a plain mapping (not yet validated)."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as err:
        raise CaseError(f"{path}: cannot read case file ({err.strerror})") from None
    if size > MAX_CASE_BYTES:
        raise CaseError(f"{path}: case file is {size} bytes; a case is at most {MAX_CASE_BYTES}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(f"{path}: cannot read case file ({err})") from None
    data = parse_yaml(text, str(path))
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise CaseError(f"{path}: a case must be a mapping of keys, got {type(data).__name__}")
    return data


def load_case(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Load, override (``key.path=value`` strings) and validate a case file."""
    data = read_case_data(path)
    for assignment in overrides:
        data = apply_override(data, assignment)
    return case_from_dict(data, str(path))
