"""JSON files demcal wrote and reads back (summaries, study records): through the input
door, bounded in depth, and validated by a typed model with a one-line refusal."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from demcal.core.errors import ReadError
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.text import escaped

# No summary demcal writes nests deeper than four (valley → row → value).
MAX_JSON_DEPTH = 8


def json_depth(value: Any, limit: int = MAX_JSON_DEPTH) -> int:
    """How deep ``value`` nests (lists and objects), counted no further than ``limit``."""
    if limit < 0 or not isinstance(value, dict | list):
        return 0
    children = value.values() if isinstance(value, dict) else value
    return 1 + max((json_depth(child, limit - 1) for child in children), default=0)


def read_json_object(path: Path, what: str, max_bytes: int = MAX_TABLE_BYTES) -> dict[str, Any]:
    """A JSON object from ``path`` through the input door, at most `MAX_JSON_DEPTH` deep
    (ReadError naming the file otherwise)."""
    text = read_text(path, what, max_bytes)
    try:
        data = json.loads(text)
    except RecursionError:
        raise ReadError(f"{path}: {what} nested too deeply") from None
    except ValueError as err:
        raise ReadError(f"{path}: not JSON ({err})") from None
    if not isinstance(data, dict):
        raise ReadError(f"{path}: not a JSON object")
    if json_depth(data) > MAX_JSON_DEPTH:
        raise ReadError(f"{path}: {what} nests deeper than {MAX_JSON_DEPTH}")
    return data


def validation_refusal(where: str, what: str, err: ValidationError) -> ReadError:
    """One line naming the first bad key of ``where`` and what it held."""
    first = err.errors()[0]
    key = ".".join(str(part) for part in first["loc"]) or "kind"
    shown = escaped(repr(first.get("input")))[:60]
    return ReadError(f"{where}: not {what} ({key}: {first['msg']}; got {shown})")
