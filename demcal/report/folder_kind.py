"""What a folder holds, as its record says (`demcal.core.record_file`): the kind its
calibration summary, several targets' summary or study record names, a calibration
that has not finished yet (its journal), or a run (its result). `demcal report` draws
the page of that kind."""

from __future__ import annotations

from pathlib import Path

from demcal.calibrate.drivers.many import TARGETS_JSON
from demcal.calibrate.record.folder import SUMMARY_KIND, CalibrationDir
from demcal.core.errors import ReadError
from demcal.core.record_file import record_kind
from demcal.run.rundir import RunDir
from demcal.studies.record import STUDY_KINDS, STUDY_NAME

KINDS = (SUMMARY_KIND, "targets", *STUDY_KINDS, "run")


def folder_kind(folder: Path) -> str:
    """One of KINDS (ReadError when the folder holds no record demcal knows)."""
    calibration = CalibrationDir(folder)
    for path in (calibration.summary_path, folder / TARGETS_JSON, folder / STUDY_NAME):
        kind = record_kind(path)
        if kind in KINDS:
            return kind
    if calibration.holds_a_calibration():  # begun, not finished: its journal says so
        return SUMMARY_KIND
    if RunDir(folder).result_path.exists():
        return "run"
    raise ReadError(
        f"{folder}: holds no record demcal knows: no calibration summary or journal, no "
        f"targets summary ({TARGETS_JSON}), no study record ({STUDY_NAME}) and no run result"
    )
