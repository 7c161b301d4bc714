"""A study folder's ``study.json``, typed: what `demcal study` writes and what
`demcal report` reads back. Strict and bounded like the calibration's summary: a forged
or damaged record is refused by key, in one line, before a page is drawn from it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from pydantic import ConfigDict, Field

from demcal.core.record_fields import MeasuredAngle, Seconds, StrictRecord, Text
from demcal.core.record_file import read_record

Scalar = str | int | float | bool | None


class StudyReference(StrictRecord):
    """The fidelity study's most careful setting: the columns the report quotes (the
    point's other columns are kept as they are)."""

    model_config = StrictRecord.model_config | ConfigDict(extra="allow")

    # None where the reference had no ok run (its mean was NaN, written as null)
    n_seeds: Annotated[int, Field(ge=0)]
    beta_mean: MeasuredAngle | None
    beta_stderr: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] | None
    beta_sd: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] | None
    wall_time_s: Seconds | None


class StudyRun(StrictRecord):
    """One run of a study, as study.json lists it."""

    key: Text
    value: Scalar | Annotated[list[Scalar], Field(max_length=1000)]
    seed: Annotated[int, Field(ge=0)]
    status: Annotated[str, Field(pattern=r"^[a-z_]{1,32}$")]
    beta: MeasuredAngle | None
    wall_time_s: Seconds | None
    cached: bool
    run_dir: Text | None
    # a shear-cell run's μ_eff (demcal.measure.shear), None for the flow box's
    shear_friction: Annotated[float, Field(ge=0, le=10, allow_inf_nan=False)] | None = None


STUDY_NAME = "study.json"
STUDY_KINDS = ("fidelity", "sweep", "sensitivity")
STUDY_SCHEMA_VERSION = 1


class StudyRecord(StrictRecord):
    """study.json: the case, every run and its directory, the fidelity reference (its
    kind, one of STUDY_KINDS, in the record's seal: `demcal.core.record_file`)."""

    case_name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")]
    case: dict[str, Any]
    reference: StudyReference | None
    conclusion: Text | None
    runs: Annotated[list[StudyRun], Field(max_length=1_000_000)]
    run_dirs: Annotated[list[Text], Field(max_length=1_000_000)]


def read_study_record(path: Path) -> StudyRecord:
    """A study folder's record, validated (ReadError naming the first bad key)."""
    return read_record(path, StudyRecord, STUDY_KINDS, STUDY_SCHEMA_VERSION, "study record")
