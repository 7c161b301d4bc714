"""One heap read several ways (docs/flowbox.md, 'The reading changes the number'): the
seven angles of each reading, typed, or why that reading could not read this heap.
Every run result carries them (`RunResult.readings`), by reading name."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from demcal.core.errors import MeasureError
from demcal.measure.repose import ANGLE_KEYS, Frame, Reading, measure_heap, reading_name


class Angles(BaseModel):
    """The four flank angles, their means and β (°), and β's flank-fit error."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    beta: float | None = None
    beta_left: float | None = None
    beta_right: float | None = None
    beta_left_front: float | None = None
    beta_left_back: float | None = None
    beta_right_front: float | None = None
    beta_right_back: float | None = None
    beta_fit_stderr: float | None = None

    def angles(self) -> dict[str, float | None]:
        """The seven angles by name (beta, beta_left, ..., beta_right_back)."""
        return {key: getattr(self, key) for key in ANGLE_KEYS}


class ReadingAngles(Angles):
    """One comparison reading of a heap: its angles, or why it could not read it."""

    error: str | None = None


def compare_readings(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    frame: Frame,
    readings: list[Reading],
    body: np.ndarray | None = None,
) -> dict[str, ReadingAngles]:
    """β and the four flank angles of one heap under each reading, by reading name; a
    reading that cannot measure this heap says why (``error``) instead."""
    out: dict[str, ReadingAngles] = {}
    for reading in readings:
        try:
            heap = measure_heap(x, y, z, radius, frame, reading, body)
        except MeasureError as err:
            out[reading_name(reading)] = ReadingAngles(error=str(err))
            continue
        out[reading_name(reading)] = ReadingAngles(
            **{k: getattr(heap, k) for k in ANGLE_KEYS}, beta_fit_stderr=heap.beta_fit_stderr
        )
    return out
