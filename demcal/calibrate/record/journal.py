"""An append-only JSON-lines journal: one line per finished run (and per decision the
calibration must repeat when it resumes), never rewritten.

Each line is written with a single ``write`` on a file opened in append mode and
flushed to disk, so a crash can leave at most one partial line, which `read` skips
(the next append seals it with a newline). The first line is a header naming what the
journal belongs to.

Every line is a typed entry (`JournalEntry`, told by its ``kind``), validated as it is
read: strict types (no string where a number goes), finite values in their ranges, at
most `MAX_LINE_BYTES` a line and `MAX_DEPTH` deep. A forged or damaged line is refused
with its line number before the calibration uses it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from demcal.calibrate.inputs.point import Point, group_by_point
from demcal.calibrate.surrogate.valley import ValleyPoint
from demcal.core.errors import ReadError, SetupError
from demcal.core.inputs import read_text
from demcal.core.json_files import json_depth, validation_refusal
from demcal.core.owned_files import open_owned, refuse_planted
from demcal.core.record_fields import (
    Angle,
    Count,
    Degrees,
    Friction,
    MeasuredAngle,
    Seconds,
    StrictRecord,
    Text,
)

# A journal line is a few hundred bytes; a million of them is no calibration's.
MAX_JOURNAL_BYTES = 500_000_000
MAX_LINE_BYTES = 1_000_000  # a valley line of a few hundred points is ~50 kB
MAX_DEPTH = 8  # the deepest entry (valley → points → point) is three

Seed = Annotated[int, Field(ge=0, le=100_000_000)]
PointKey = Annotated[str, Field(pattern=r"^[0-9.e+-]{1,24}/[0-9.e+-]{1,24}$")]


class JournalHeader(StrictRecord):
    """What the journal belongs to: the case (its hash, without the calibration's
    settings) and the target."""

    kind: Literal["header"] = "header"
    case_sha256: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
    target: Angle
    # a second target (`demcal.calibrate.joint.model`), as "observable value"; None for β alone
    second: Annotated[str, Field(max_length=80)] | None = None


class RunRecord(StrictRecord):
    """One finished run of a calibration, as its journal line holds it."""

    kind: Literal["run"] = "run"
    point: PointKey
    mu_s: Friction
    mu_r: Friction
    seed: Seed
    status: Annotated[str, Field(pattern=r"^[a-z_]{1,32}$")]
    beta: MeasuredAngle | None
    beta_fit_stderr: Degrees | None
    message: Text | None
    wall_time_s: Seconds | None
    run_dir: Text | None
    mpi_ranks: Annotated[int, Field(ge=1, le=100_000)] | None
    cached: bool
    # the run's other numbers (demcal.measure.bed), for a calibration to two targets;
    # absent from journals written before them
    bed_bulk_density_kg_m3: Annotated[float, Field(ge=0, le=30_000, allow_inf_nan=False)] | None = (
        None
    )
    bed_porosity: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)] | None = None
    retained_fraction: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def simulated_wall_s(self) -> float:
        """The wall time this run cost when it ran now (nothing if it came cached)."""
        return 0.0 if self.cached else float(self.wall_time_s or 0.0)


class StartEntry(StrictRecord):
    """Where the ladder started (kept, so that a resumed calibration starts there)."""

    kind: Literal["start"] = "start"
    mu_s: Friction
    mu_r: Friction
    source: Literal["case", "surrogate"] = Field(alias="from")

    model_config = StrictRecord.model_config | ConfigDict(populate_by_name=True)


class ProposalEntry(StrictRecord):
    """The surrogate's proposal between two pairs: the fraction t of the way, or none."""

    kind: Literal["proposal"] = "proposal"
    a: PointKey
    b: PointKey
    t: Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)] | None


class LocalEntry(StrictRecord):
    """The local model's β at a pair (the surrogate's posterior over the runs so far):
    its mean, sd and the runs it rests on, or none; kept, so that a resumed calibration,
    whose surrogate would also see later runs, decides the same."""

    kind: Literal["local"] = "local"
    point: PointKey
    beta: MeasuredAngle | None
    sd: Degrees | None
    runs: Count | None


class ActionEntry(StrictRecord):
    """Something the evaluation did about a run (a retry with a new seed)."""

    kind: Literal["action"] = "action"
    point: PointKey
    seed: Seed
    action: Text
    because: Text
    message: Text | None


class ValleyEntry(StrictRecord):
    """The valley as first traced (kept, so that a rerun checks the same points)."""

    kind: Literal["valley"] = "valley"
    points: Annotated[list[ValleyPoint], Field(max_length=10_000)]


class FinishedEntry(StrictRecord):
    """The calibration wrote its summary (its checksum) under these settings: asked again
    with the same settings, it is finished, and nothing is run or written."""

    kind: Literal["finished"] = "finished"
    settings_sha256: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
    summary_sha256: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]


JournalEntry = Annotated[
    JournalHeader
    | RunRecord
    | StartEntry
    | ProposalEntry
    | LocalEntry
    | ActionEntry
    | ValleyEntry
    | FinishedEntry,
    Field(discriminator="kind"),
]
_ENTRY: TypeAdapter[Any] = TypeAdapter(JournalEntry)
E = TypeVar("E")


def run_betas_by_point(records: list[RunRecord]) -> dict[Point, tuple[float, ...]]:
    """β over the seeds of each friction pair of these runs (the ok ones), each run once
    (a seed run again, cached or on other ranks, is the same packing)."""
    measured = [(r, r.beta) for r in records if r.ok and r.beta is not None]
    by_point = group_by_point(
        measured, lambda m: Point.of(m[0].mu_s, m[0].mu_r), lambda m: (m[0].seed, m[1])
    )
    # the first β of each seed, in the order the seeds came
    out = {}
    for point, seeded in by_point.items():
        first: dict[int, float] = {}
        for seed, beta in seeded:
            first.setdefault(seed, beta)
        out[point] = tuple(first.values())
    return out


class Journal:
    """The journal of one calibration (or study) directory."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.skipped = 0

    def read(self) -> tuple[JournalHeader | None, list[Any]]:
        """(header, entries); a torn line is skipped, any other bad line refused.

        A journal is a file demcal appends to: one planted as a link or a special file
        is refused before reading."""
        refuse_planted(self.path, "journal")
        if not os.path.lexists(self.path):
            return None, []
        header: JournalHeader | None = None
        entries: list[Any] = []
        lines = read_text(self.path, "journal", MAX_JOURNAL_BYTES).splitlines()
        for number, line in enumerate(lines, start=1):
            entry = self._entry(line, number)
            if entry is None:
                continue
            if isinstance(entry, JournalHeader):
                header = entry
            else:
                entries.append(entry)
        return header, entries

    def _entry(self, line: str, number: int) -> Any:
        where = f"{self.path}: line {number}"
        if len(line.encode("utf-8")) > MAX_LINE_BYTES:
            raise ReadError(f"{where} is over {MAX_LINE_BYTES} bytes: not a demcal journal")
        try:
            data = json.loads(line)
        except RecursionError:
            raise ReadError(f"{where} is nested too deeply: not a demcal journal") from None
        except ValueError:
            # a line a crash was writing (sealed by the next append): that run is
            # simply not in the journal and will be measured again
            self.skipped += 1
            return None
        if not isinstance(data, dict):
            raise ReadError(f"{where} is not a JSON object")
        if json_depth(data, MAX_DEPTH) > MAX_DEPTH:
            raise ReadError(f"{where} nests deeper than {MAX_DEPTH}: not a demcal journal")
        try:
            return _ENTRY.validate_python(data)
        except ValidationError as err:
            raise validation_refusal(where, "a demcal journal entry", err) from None

    def runs(self) -> list[RunRecord]:
        """The finished runs the journal holds, in the order they finished."""
        return self.of_kind(RunRecord)

    def of_kind(self, kind: type[E]) -> list[E]:
        """The entries of one kind (`StartEntry`, `ProposalEntry`, ...), in order."""
        return [entry for entry in self.read()[1] if isinstance(entry, kind)]

    def append(self, entry: BaseModel) -> None:
        """Append one typed entry as one line, flushed to disk (the journal is opened by
        `open_owned`: never through a link, never a FIFO or another special file)."""
        data = entry.model_dump(mode="json", by_alias=True)
        line = json.dumps(data, sort_keys=True, allow_nan=False) + "\n"
        fd = open_owned(self.path, "journal", os.O_RDWR | os.O_APPEND | os.O_CREAT)
        try:
            size = os.fstat(fd).st_size
            if size and os.pread(fd, 1, size - 1) != b"\n":
                os.write(fd, b"\n")  # seal a line torn by an earlier crash
            os.write(fd, line.encode("utf-8"))
            os.fsync(fd)
        except OSError as err:
            raise SetupError(
                f"{self.path}: cannot append to the journal ({err.strerror}); the lines "
                "already written and the finished runs are kept"
            ) from None
        finally:
            os.close(fd)
