"""A calibration folder's one owner, as `demcal.run.rundir.RunDir` is a run's: its
layout, its lock, its journal and its typed, versioned, checksummed summary.

The folder holds ``journal.jsonl`` (one typed line per finished run and decision),
``calibration.json`` (the summary, `CalibrationSummary`), ``ladder.csv``,
``calibrated.yaml``, ``report.md`` with ``ladder.png``, ``valley.csv`` and
``valley.png``, and the material card (``material.json``, ``material.liggghts``).
Nothing else in demcal names these files.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from demcal.calibrate.record.journal import FinishedEntry, Journal, JournalHeader
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.core.errors import ReadError, UsageError
from demcal.core.json_files import read_json_object
from demcal.core.locks import LOCK_NAME, check_lock_free, folder_lock
from demcal.core.output_paths import output_folder_files
from demcal.core.owned_files import create_folder, refuse_planted
from demcal.core.record_file import read_record, write_record

JOURNAL_NAME = "journal.jsonl"
SUMMARY_NAME = "calibration.json"
# what demcal before this summary's schema wrote instead: recognised, never read
LEGACY_SUMMARY_NAME = "result.json"
SUMMARY_SCHEMA_VERSION = 1
SUMMARY_KIND = "calibration"
BUSY = "another demcal is running this calibration; wait for it"
OUTPUTS = (
    "ladder.csv",
    "calibrated.yaml",
    "report.md",
    "ladder.png",
    SUMMARY_NAME,
    "valley.csv",
    "valley.png",
    "material.json",
    "material.liggghts",
)


@dataclass(frozen=True)
class CalibrationDir:
    """One calibration's folder (it need not exist yet)."""

    path: Path

    @property
    def journal_path(self) -> Path:
        return self.path / JOURNAL_NAME

    @property
    def summary_path(self) -> Path:
        return self.path / SUMMARY_NAME

    def output(self, name: str) -> Path:
        """Where one of `OUTPUTS` lies."""
        assert name in OUTPUTS, name
        return self.path / name

    def journal(self) -> Journal:
        return Journal(self.journal_path)

    def holds_a_calibration(self) -> bool:
        return os.path.lexists(self.journal_path)

    def create(self) -> None:
        """Make the folder (`demcal.core.owned_files.create_folder`)."""
        create_folder(self.path, "calibration folder")

    def lock(self) -> contextlib.AbstractContextManager[None]:
        """The folder's lock: one calibration at a time (another is refused at once)."""
        return folder_lock(self.path, 0.0, BUSY)

    def preflight(self, header: JournalHeader, fresh: bool) -> list[Any]:
        """What a calibration checks of its folder before it writes, deletes or runs
        anything: no file it will write is a folder, link or special file, no other
        demcal holds it, its journal can be read, and (unless ``fresh``) is this
        calibration's. The journal's entries it will resume from (none when ``fresh``)."""
        output_folder_files(self.path, (*OUTPUTS, LEGACY_SUMMARY_NAME), "calibration output")
        refuse_planted(self.journal_path, "journal")
        refuse_planted(self.path / LOCK_NAME, "lock file")
        check_lock_free(self.path, BUSY)
        old, entries = self.journal().read()  # one demcal cannot read is refused, fresh too
        if fresh:
            return []
        if old is not None:
            self._same_calibration(old, header)
        return entries

    def _same_calibration(self, old: JournalHeader, header: JournalHeader) -> None:
        if (
            old.case_sha256 != header.case_sha256
            or f"{old.target:.6g}" != f"{header.target:.6g}"
            or old.second != header.second
        ):
            raise UsageError(
                f"{self.journal_path} belongs to another calibration (target {old.target:g}°, "
                "or another case); pass --fresh to start over or choose another --out"
            )

    def open_journal(self, header: JournalHeader, fresh: bool) -> Journal:
        """The journal, started or resumed (``fresh``: the old one and every output go
        first); a journal of another calibration is refused."""
        journal = self.journal()
        if fresh:
            self.journal_path.unlink(missing_ok=True)
            for name in (*OUTPUTS, LEGACY_SUMMARY_NAME):
                (self.path / name).unlink(missing_ok=True)
        old, _ = journal.read()
        if old is None:
            journal.append(header)
        else:
            self._same_calibration(old, header)
        return journal

    def write_summary(self, summary: CalibrationSummary, settings_sha256: str) -> None:
        """Write calibration.json atomically, versioned and sealed; then journal that the
        calibration finished under these settings (`finished`)."""
        sealed = write_record(self.summary_path, SUMMARY_KIND, SUMMARY_SCHEMA_VERSION, summary)
        self.journal().append(FinishedEntry(settings_sha256=settings_sha256, summary_sha256=sealed))

    def finished(self, entries: list[Any], settings_sha256: str) -> CalibrationSummary | None:
        """The summary of a calibration that finished under these settings and has not
        changed since: the journal's last entry (of ``entries``, as `preflight` read them)
        says so and calibration.json is the one it names. None otherwise (resume, or a
        budget or tolerance changed since)."""
        last = entries[-1] if entries else None
        if not isinstance(last, FinishedEntry) or last.settings_sha256 != settings_sha256:
            return None
        if not os.path.lexists(self.summary_path):
            return None
        try:
            data = read_json_object(self.summary_path, "calibration summary")
            if data.get("content_sha256") != last.summary_sha256:
                return None
            return self.read_summary()
        except ReadError:  # edited or damaged since: the calibration replays and rewrites it
            return None

    def read_summary(self) -> CalibrationSummary:
        """The summary, re-validated: ReadError if it is missing (the calibration has not
        finished), of another schema, edited after demcal wrote it, or not a summary."""
        path = self.summary_path
        if not os.path.lexists(path):
            if os.path.lexists(self.path / LEGACY_SUMMARY_NAME):
                raise ReadError(
                    f"{self.path}: its summary was written by an older demcal; run the same "
                    "demcal calibrate command again to rewrite it (no run is repeated)"
                )
            raise ReadError(
                f"{path}: missing: the calibration has not finished; run the same "
                "demcal calibrate command again to resume it"
            )
        # a summary written before records named their kind is a calibration's
        return read_record(
            path,
            CalibrationSummary,
            SUMMARY_KIND,
            SUMMARY_SCHEMA_VERSION,
            "calibration summary",
            unnamed_is=SUMMARY_KIND,
        )
