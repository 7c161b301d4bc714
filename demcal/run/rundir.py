"""A run directory's one owner: its layout, its key, the cache check, the lock, the
atomic result write, and `RunDir.load` returning a `RunResult`.

One folder per run, named by a hash of every rendered file (the deck holds the seeds
and the MPI grid; signac-style: the spec is the name, and it is re-checked on load).
Nothing outside this module opens a run's ``result.json``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from demcal.case import Case
from demcal.core.atomic import write_json_atomic, write_text_atomic
from demcal.core.claims import folder_claim
from demcal.core.errors import ReadError, SetupError
from demcal.core.folders import absolute, make_folder
from demcal.core.inputs import MAX_DUMP_BYTES, MAX_TABLE_BYTES, read_text, sha256_of
from demcal.core.locks import folder_lock
from demcal.core.owned_files import create_folder, refuse_link, refuse_planted
from demcal.run.launch import SCREEN_NAME
from demcal.run.result import RESULT_SCHEMA_VERSION, RunResult, stored_checksum
from demcal.scene.deck import RenderedRun
from demcal.scene.scenes import render_case_run

RESULT_NAME = "result.json"
LOG_NAME = "log.liggghts"
DUMP_FOLDER = "dump"
FINAL_DUMP = f"{DUMP_FOLDER}/final.dump"
SETTLED_DUMP = f"{DUMP_FOLDER}/settled.dump"  # the bed just before the gates open
SERIES_DUMPS = f"{DUMP_FOLDER}/series.*.dump"
# LIGGGHTS writes this when it is killed mid-run; a rerun must not find it.
RESTART_LEFTOVERS = "restart_forced_liggghts_*.data"
HASH_LENGTH = 12
# A result.json is a few hundred kB at most (two wall profiles); more is not ours.
MAX_RESULT_BYTES = 20_000_000


def run_key(rendered: RenderedRun) -> str:
    """sha256 over every rendered file (path and text), in path order."""
    digest = hashlib.sha256()
    for path in sorted(rendered.files):
        digest.update(path.encode())
        digest.update(b"\0")
        digest.update(rendered.files[path].encode())
        digest.update(b"\0")
    return digest.hexdigest()


def file_sha256(path: Path) -> str | None:
    """sha256 of a file's bytes through the input door (None if it cannot be read, or is
    no regular file: a FIFO planted as the final dump cannot hang the cache check)."""
    try:
        return sha256_of(path, "dump", MAX_DUMP_BYTES)
    except ReadError:
        return None


@dataclass(frozen=True)
class RunDir:
    """One run's folder (it need not exist yet)."""

    path: Path

    @classmethod
    def of(cls, rendered: RenderedRun, runs_dir: str | Path) -> RunDir:
        return cls(absolute(runs_dir) / run_key(rendered)[:HASH_LENGTH])

    @classmethod
    def of_case(cls, case: Case, runs_dir: str | Path = "runs") -> RunDir:
        """Where ``case`` runs under ``runs_dir``."""
        return cls.of(render_case_run(case), runs_dir)

    @property
    def result_path(self) -> Path:
        return self.path / RESULT_NAME

    @property
    def log_path(self) -> Path:
        return self.path / LOG_NAME

    @property
    def final_dump(self) -> Path:
        return self.path / FINAL_DUMP

    @property
    def settled_dump(self) -> Path:
        return self.path / SETTLED_DUMP

    @property
    def screen(self) -> Path:
        return self.path / SCREEN_NAME

    def series_dumps(self) -> list[Path]:
        return sorted(self.path.glob(SERIES_DUMPS))

    def create(self) -> None:
        """Make the folder (`demcal.core.owned_files.create_folder`)."""
        create_folder(self.path, "run folder")

    def lock(
        self, wait_s: float, on_wait: Callable[[str], None] | None = None
    ) -> contextlib.AbstractContextManager[None]:
        """An exclusive lock. Another demcal running the same case (two calibrations
        sharing the cache) is waited for, so that its finished run is reused; ``on_wait``
        hears whom it waits for and how long it will. Both a `flock` and a claim
        (`demcal.core.claims`), which holds on a shared file system that ignores flock."""
        busy = (
            f"another demcal process has been running this case for over {wait_s:g} s; "
            "try again when it has finished"
        )
        return _locked_and_claimed(self.path, wait_s, busy, on_wait)

    def _files_key(self, names: tuple[str, ...]) -> str | None:
        """The run key over the files as they are on disk (None if one is missing)."""
        try:
            files = {
                name: read_text(self.path / name, "run file", MAX_TABLE_BYTES) for name in names
            }
        except ReadError:
            return None
        return run_key(RenderedRun(files=files))

    def cached(self, key: str) -> tuple[RunResult | None, str | None]:
        """(result, None) for a finished run whose files all check out and that is
        ``ok`` or ``reproducible`` (a failure of a run that went to its end), else (None,
        why it cannot be reused) — None as the reason when there is simply no result, or
        a crash, kill or time-out (run again).

        Re-checked on every load: the schema version, the result's own checksum, the
        rendered files against the run key, and the final and settled dumps against
        their checksums.
        """
        if not self.result_path.exists():
            return None, None
        try:
            result, intact = self._load()
        except ReadError as err:
            return None, str(err)
        if not (result.ok or result.reproducible):
            return None, None
        if not intact:
            return None, f"{self.result_path} was edited (its checksum does not match)"
        if result.run_key != key or self._files_key(result.files) != key:
            return None, f"the deck or meshes in {self.path} were edited"
        kept_dump = result.ok or result.final_dump_sha256 is not None
        if kept_dump and file_sha256(self.final_dump) != result.final_dump_sha256:
            return None, f"{self.final_dump} is missing or was changed"
        settled = result.settled_dump_sha256
        if settled is not None and file_sha256(self.settled_dump) != settled:
            return None, f"{self.settled_dump} is missing or was changed"
        # where the run is now: a runs folder copied or moved keeps its results usable
        return result.model_copy(update={"run_dir": str(self.path)}), None

    def prepare(self, rendered: RenderedRun) -> None:
        """Clear what an earlier attempt left (its log, screen, dumps, restart files)
        and write the rendered files. An earlier result.json stays until the new one
        replaces it whole (`write`); a folder, link or special file planted at its name
        is refused here, before LIGGGHTS starts, not after the run."""
        refuse_planted(self.result_path, "run result")
        try:
            # LIGGGHTS opens its log and dumps without care for links: whatever stands at
            # those names goes (a link is removed, never followed) before it starts
            for name in (LOG_NAME, SCREEN_NAME):
                _remove(self.path / name)
            for leftover in self.path.glob(RESTART_LEFTOVERS):
                _remove(leftover)
            _remove(self.path / DUMP_FOLDER)
            (self.path / DUMP_FOLDER).mkdir()
            for name, text in rendered.files.items():
                target = self.path / name
                refuse_link(target.parent, "run folder's sub-folder")
                make_folder(target.parent, "run folder's sub-folder")
                write_text_atomic(target, text)
        except OSError as err:
            raise SetupError(f"{self.path}: cannot write the run files ({err.strerror})") from None

    def write(self, result: RunResult) -> RunResult:
        """Seal and write result.json atomically; the earlier one, if any, is untouched
        when the write fails (SetupError)."""
        sealed = result.sealed()
        try:
            write_json_atomic(self.result_path, sealed.stored())
        except OSError as err:
            raise SetupError(
                f"{self.result_path}: cannot write the result ({err.strerror}); "
                "earlier results are untouched"
            ) from None
        return sealed

    def load(self) -> RunResult:
        """The run's result, re-validated (ReadError if it is missing, unreadable, of
        another schema version, or not a demcal run result)."""
        return self._load()[0]

    def load_intact(self) -> RunResult:
        """The run's result as `load`, and ReadError too if it was edited after demcal
        wrote it (its checksum does not match): a result a calibration aims at."""
        result, intact = self._load()
        if not intact:
            raise ReadError(f"{self.result_path} was edited (its checksum does not match)")
        return result

    def _load(self) -> tuple[RunResult, bool]:
        """(the result, whether the file's checksum matches the JSON it holds)."""
        path = self.result_path
        if not os.path.lexists(path):
            raise ReadError(f"{self.path}: not a run directory (no {RESULT_NAME})")
        text = read_text(path, "run result", MAX_RESULT_BYTES)
        try:
            data = json.loads(text)
        except ValueError as err:
            raise ReadError(f"{path}: unreadable or truncated ({err})") from None
        if not isinstance(data, dict) or "case" not in data:
            raise ReadError(f"{path}: not a demcal run result (no case in it)")
        if data.get("schema_version") != RESULT_SCHEMA_VERSION:
            raise ReadError(
                f"{path}: written by another demcal (result schema "
                f"{data.get('schema_version')}, this demcal reads {RESULT_SCHEMA_VERSION})"
            )
        try:
            result = RunResult.model_validate(data)
        except ValidationError as err:
            first = err.errors()[0]
            where = ".".join(str(part) for part in first["loc"])
            raise ReadError(f"{path}: not a demcal run result ({where}: {first['msg']})") from None
        return result, data.get("content_sha256") == stored_checksum(data)


def _remove(path: Path) -> None:
    """Remove a file, a link (not what it points to) or a folder; nothing if absent."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif os.path.lexists(path):
        path.unlink()


def load_run(run_dir: str | Path) -> RunResult:
    """The result of a run directory (see `RunDir.load`)."""
    return RunDir(Path(run_dir)).load()


def finished_runs(runs_dir: str | Path) -> list[RunResult]:
    """Every ``ok`` result in a folder of run directories (the run cache); folders whose
    result cannot be read by this demcal are passed over."""
    found = []
    for path in sorted(Path(runs_dir).glob(f"*/{RESULT_NAME}")):
        with contextlib.suppress(ReadError):
            result = RunDir(path.parent).load()
            if result.ok:
                found.append(result)
    return found


@contextlib.contextmanager
def _locked_and_claimed(
    folder: Path, wait_s: float, busy: str, on_wait: Callable[[str], None] | None
) -> Iterator[None]:
    started = time.monotonic()
    with folder_lock(folder, wait_s, busy, on_wait):
        left = max(0.0, wait_s - (time.monotonic() - started))
        with folder_claim(folder, left, busy, on_wait):
            yield
