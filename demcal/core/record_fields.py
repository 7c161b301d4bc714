"""The typed fields of the records demcal writes and reads back (journal lines, the
calibration summary, study records): one strict base and one definition of each field,
so that every file bounds a friction, an angle or a count the same way."""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field


class StrictRecord(BaseModel):
    """Frozen, no unknown key, no string where a number goes, every float finite."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


Friction = Annotated[float, Field(ge=0.0, le=10.0, allow_inf_nan=False)]
Angle = Annotated[float, Field(ge=0.0, le=90.0, allow_inf_nan=False)]  # a target (°)
# a measured angle (°): a flank that leans the other way reads below zero
MeasuredAngle = Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False)]
Degrees = Annotated[float, Field(ge=0.0, le=1e3, allow_inf_nan=False)]  # an error, an sd
Seconds = Annotated[float, Field(ge=0.0, le=1e9, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=0, le=10_000_000)]
Text = Annotated[str, Field(max_length=20_000)]


def finite_or_none(value: float | None) -> float | None:
    """A number as a strict record holds it: NaN and infinity (nothing measured or
    predicted) as None."""
    return value if value is not None and math.isfinite(value) else None
