"""An append-only JSON-lines journal: one line per finished run, never rewritten.

Each line is written with a single ``write`` on a file opened in append mode and
flushed to disk, so a crash can leave at most one partial line, which `read`
skips. The first line is a header naming what the journal belongs to.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from demcal.core.errors import ReadError, SetupError
from demcal.core.inputs import read_text
from demcal.core.owned_files import open_owned, refuse_planted

# A journal line is a few hundred bytes; a million of them is no calibration's.
MAX_JOURNAL_BYTES = 500_000_000


@dataclass(frozen=True)
class RunRecord:
    """One finished run of a calibration, as its journal line holds it."""

    point: str
    mu_s: float
    mu_r: float
    seed: int
    status: str
    beta: float | None
    beta_fit_stderr: float | None
    message: str | None
    wall_time_s: float | None
    run_dir: str | None
    mpi_ranks: int | None
    cached: bool

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def simulated_wall_s(self) -> float:
        """The wall time this run cost when it ran now (nothing if it came cached)."""
        return 0.0 if self.cached else float(self.wall_time_s or 0.0)

    def line(self) -> dict[str, Any]:
        return {"kind": "run", **asdict(self)}

    @classmethod
    def of_line(cls, entry: dict[str, Any], where: Path) -> RunRecord:
        names = [f.name for f in fields(cls)]
        missing = [name for name in names if name not in entry]
        if missing:
            raise ReadError(f"{where}: a run line without {missing[0]}: not a demcal journal")
        return cls(**{name: entry[name] for name in names})


def betas_by_pair(records: list[RunRecord]) -> dict[tuple[float, float], tuple[float, ...]]:
    """β over the seeds of each friction pair of these runs (the ok ones), each run once
    (a seed run again, cached or on other ranks, is the same packing)."""
    seen: dict[tuple[float, float], dict[int, float]] = {}
    for r in records:
        if r.ok and r.beta is not None:
            seen.setdefault((r.mu_s, r.mu_r), {}).setdefault(r.seed, float(r.beta))
    return {pair: tuple(by_seed.values()) for pair, by_seed in seen.items()}


class Journal:
    """The journal of one calibration (or study) directory."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.skipped = 0

    def read(self) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
        """(header, records); a torn last line is skipped. A journal is a file demcal
        appends to: one planted as a link or a special file is refused before reading."""
        refuse_planted(self.path, "journal")
        if not os.path.lexists(self.path):
            return None, []
        header: dict[str, Any] | None = None
        records: list[dict[str, Any]] = []
        lines = read_text(self.path, "journal", MAX_JOURNAL_BYTES).splitlines()
        for number, line in enumerate(lines, start=1):
            try:
                entry = json.loads(line)
            except ValueError:
                # a line a crash was writing (sealed by the next append): that run is
                # simply not in the journal and will be measured again
                self.skipped += 1
                continue
            if not isinstance(entry, dict):
                raise ReadError(f"{self.path}: line {number} is not a JSON object")
            if entry.get("kind") == "header":
                header = entry
            else:
                records.append(entry)
        return header, records

    def runs(self) -> list[RunRecord]:
        """The finished runs the journal holds, in the order they finished."""
        _, records = self.read()
        return [RunRecord.of_line(r, self.path) for r in records if r.get("kind") == "run"]

    def append(self, entry: dict[str, Any]) -> None:
        """Append one entry as one line, flushed to disk (the journal is opened by
        `open_owned`: never through a link, never a FIFO or another special file)."""
        line = json.dumps(entry, sort_keys=True, allow_nan=False) + "\n"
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
