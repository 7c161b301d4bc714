"""A record file: one JSON object that names what it is (``kind``), the schema it was
written in (``schema_version``) and is sealed by a checksum of the rest
(``content_sha256``). A reader knows what a folder holds before it trusts it, refuses
another schema in one line, and refuses a file edited after demcal wrote it.

Every summary a stage hands on (a calibration's ``calibration.json``, several targets'
``targets.json``, a study's ``study.json``) is such a file around a typed model.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from demcal.core.atomic import write_json_atomic
from demcal.core.errors import ReadError
from demcal.core.json_files import read_json_object, validation_refusal

SEAL = ("kind", "schema_version", "content_sha256")
Model = TypeVar("Model", bound=BaseModel)


def record_checksum(body: dict[str, Any]) -> str:
    """sha256 of a record without its own checksum (keys sorted)."""
    unsealed = {k: v for k, v in body.items() if k != "content_sha256"}
    return hashlib.sha256(json.dumps(unsealed, sort_keys=True).encode()).hexdigest()


def write_record(path: Path, kind: str, version: int, record: BaseModel) -> str:
    """Write ``record`` atomically as a sealed record of ``kind``; its checksum."""
    body = {"kind": kind, "schema_version": version, **record.model_dump(mode="json")}
    body["content_sha256"] = record_checksum(body)
    write_json_atomic(path, body)
    return str(body["content_sha256"])


def record_kind(path: Path) -> str | None:
    """The kind a record file names (None: no such file, or not a record)."""
    if not os.path.isfile(path):
        return None
    try:
        kind = read_json_object(path, "record").get("kind")
    except ReadError:
        return None
    return kind if isinstance(kind, str) else None


def read_record(
    path: Path,
    model: type[Model],
    kind: str | tuple[str, ...],
    version: int,
    what: str,
    *,
    unnamed_is: str | None = None,
) -> Model:
    """The record at ``path`` as ``model``: ReadError if it names another kind (than
    ``kind``, or one of them) or schema, was edited, or does not fit the model (the
    first bad key named). ``unnamed_is``: the kind a record of this file written
    before kinds were named holds (read as that kind, its seal otherwise checked)."""
    data = read_json_object(path, what)
    named = data.get("kind", unnamed_is)
    if named not in ((kind,) if isinstance(kind, str) else kind):
        raise ReadError(f"{path}: not {what} (it says it is {str(named)[:40]!r})")
    if data.get("schema_version") != version:
        raise ReadError(
            f"{path}: written by another demcal ({what} schema "
            f"{str(data.get('schema_version'))[:20]}, this demcal reads {version})"
        )
    if data.get("content_sha256") != record_checksum(data):
        raise ReadError(f"{path} was edited (its checksum does not match)")
    body = {k: v for k, v in data.items() if k not in SEAL}
    try:
        return model.model_validate(body)
    except ValidationError as err:
        raise validation_refusal(str(path), f"a demcal {what}", err) from None
    except RecursionError:  # pragma: no cover - read_json_object bounds the depth
        raise ReadError(f"{path}: {what} nested too deeply") from None
