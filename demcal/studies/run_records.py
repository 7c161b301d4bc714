"""Run records: what a validation (or a benchmark) relies on, kept in the repository.

A run folder is a cache on one machine; a fresh clone starts without it. A record is
the small part of a run a page quotes — its run key (the sha256 of the rendered deck
and meshes, seed included), the LIGGGHTS version, every reading, the bed's numbers,
the wall time, the cores and the machine's load when it ran, the date — one JSON line
per run in an append-only file per part (``docs/records/validation/shapes.jsonl``).
No dump travels: what a page draws from a run's dumps (β over time) is measured when
the record is made and kept in it.

A record is found by the key the case renders to now: a case whose deck changed finds
no record (its old records are *stale*, named so on the page, never reused), and a
record is never rewritten. Reading is strict and bounded like every file demcal reads
back (`demcal.core.record_fields`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated

from pydantic import Field, ValidationError

from demcal.case import Case
from demcal.core.errors import ReadError, SetupError
from demcal.core.folders import make_folder
from demcal.core.inputs import read_text
from demcal.core.json_files import validation_refusal
from demcal.core.owned_files import open_owned
from demcal.core.record_fields import StrictRecord, Text
from demcal.run.result import RunResult
from demcal.run.rundir import run_key
from demcal.scene.scenes import render_case_run

RECORD_VERSION = 1
MAX_RECORDS_BYTES = 50_000_000
Key = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]


class SeriesRecord(StrictRecord):
    """β over time of a run with snapshots: seconds after the gates opened, and β in
    every reading at each (demcal.studies.validation.series.Series)."""

    gates_s: float
    times_s: Annotated[list[float], Field(max_length=10_000)]
    betas: Annotated[list[dict[str, float]], Field(max_length=10_000)]


class RunRecordLine(StrictRecord):
    """One recorded run."""

    record_version: int = RECORD_VERSION
    part: Annotated[str, Field(pattern=r"^[a-z_]{1,32}$")]
    name: Text
    seed: Annotated[int, Field(ge=0)]
    run_key: Key
    recorded_at: Text
    cores: Annotated[int, Field(ge=1)]
    load_1min: Annotated[float, Field(ge=0)] | None
    result: RunResult
    series: SeriesRecord | None = None


def case_key(case: Case) -> str:
    """The run key ``case`` renders to now (the run folder's name is its first 12)."""
    return run_key(render_case_run(case))


@dataclass
class RunRecords:
    """The records of one set (a folder of ``PART.jsonl`` files)."""

    folder: Path
    lines: dict[str, RunRecordLine] = field(default_factory=dict)  # by run key
    by_name: dict[tuple[str, int], list[str]] = field(default_factory=dict)  # keys

    @classmethod
    def read(cls, folder: Path) -> RunRecords:
        """Every record under ``folder`` (none if it does not exist); ReadError naming
        the file and line of one that is not a record."""
        out = cls(folder)
        if not folder.is_dir():
            return out
        for path in sorted(folder.glob("*.jsonl")):
            text = read_text(path, "run records", MAX_RECORDS_BYTES)
            for number, line in enumerate(text.splitlines(), start=1):
                if line.strip():
                    out._add(_parse(line, f"{path}: line {number}"))
        return out

    def _add(self, line: RunRecordLine) -> None:
        self.lines.setdefault(line.run_key, line)
        keys = self.by_name.setdefault((line.name, line.seed), [])
        if line.run_key not in keys:
            keys.append(line.run_key)

    def result(self, key: str) -> RunResult | None:
        """The recorded result of the run key ``key`` (`case_key`), marked cached."""
        line = self.lines.get(key)
        return None if line is None else line.result.model_copy(update={"cached": True})

    def series(self, result: RunResult) -> SeriesRecord | None:
        line = self.lines.get(result.run_key)
        return None if line is None else line.series

    def stale(self, name: str, seed: int, key: str) -> bool:
        """Whether (name, seed) has records, none of them of the deck it renders to now."""
        keys = self.by_name.get((name, seed), [])
        return bool(keys) and key not in keys

    def append(
        self, part: str, name: str, result: RunResult, series: SeriesRecord | None
    ) -> RunRecordLine:
        """Record a finished run in ``PART.jsonl`` (appended in one write, flushed)."""
        line = RunRecordLine(
            part=part,
            name=name,
            seed=result.seed,
            run_key=result.run_key,
            recorded_at=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            cores=os.cpu_count() or 1,
            load_1min=round(os.getloadavg()[0], 2),
            result=result.model_copy(update={"heap": None, "run_dir": ""}),
            series=series,
        )
        make_folder(self.folder, "run records folder")
        text = json.dumps(line.model_dump(mode="json"), sort_keys=True, allow_nan=False) + "\n"
        path = self.folder / f"{part}.jsonl"
        fd = open_owned(path, "run records", os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        try:
            os.write(fd, text.encode("utf-8"))
            os.fsync(fd)
        except OSError as err:
            raise SetupError(f"{path}: cannot append the record ({err.strerror})") from None
        finally:
            os.close(fd)
        self._add(line)
        return line


def _parse(text: str, where: str) -> RunRecordLine:
    try:
        data = json.loads(text)
    except ValueError:
        raise ReadError(f"{where} is not JSON: not a run record") from None
    if not isinstance(data, dict) or data.get("record_version") != RECORD_VERSION:
        raise ReadError(f"{where}: not a run record of version {RECORD_VERSION}")
    try:
        return RunRecordLine.model_validate_json(text)  # JSON mode: lists are tuples
    except ValidationError as err:
        raise validation_refusal(where, "a run record", err) from None
