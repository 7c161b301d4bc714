"""A calibration to several targets, typed (``targets.json``): the material, the targets
in the order they ran, each target's own summary (its ``calibration.json``) and the
runs and wall time together. Sealed like every record (`demcal.core.record_file`)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from demcal.calibrate.record.summary import CalibrationSummary
from demcal.core.record_fields import Angle, Count, Seconds, StrictRecord, Text

TARGETS_KIND = "targets"
TARGETS_SCHEMA_VERSION = 1


class TargetsSummary(StrictRecord):
    """The answers of one material to several targets, one run cache between them."""

    case: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")]
    targets: Annotated[list[Angle], Field(min_length=1, max_length=100)]
    target_source: Text
    runs: Count
    wall_time_s: Seconds
    directory: Text
    answers: Annotated[list[CalibrationSummary], Field(max_length=100)]

    @property
    def converged(self) -> bool:
        return all(a.status == "converged" for a in self.answers)
