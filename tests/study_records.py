"""A study folder's study.json as demcal seals it (`demcal.core.record_file`), with
changes a test makes: the folder is then known by its record, whatever is wrong with
the rest of it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from demcal.core.record_file import record_checksum


def sealed_study(folder: Path, kind: str, **changes: Any) -> None:
    record = {"kind": kind, "schema_version": 1, "case_name": "smoke", "case": {},
              "reference": None, "conclusion": None, "runs": [], "run_dirs": []}  # fmt: skip
    record |= changes
    record["content_sha256"] = record_checksum(record)
    (folder / "study.json").write_text(json.dumps(record))
