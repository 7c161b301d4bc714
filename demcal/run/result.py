"""`RunResult`: what one run produced, typed, frozen, with a JSON round trip.

It is the one shape a run takes inside demcal: `runner.run_case` returns it,
`rundir.RunDir` writes it as ``result.json`` and loads it back (re-validated, its
schema version and checksum checked), and every reader — report, render, export,
check, the calibration and the studies — takes it from there. The measured heap
travels in it (`heap`, with both wall profiles and the four flank fits), so nothing
has to measure a heap twice.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from demcal.case import Case
from demcal.core.errors import Failure
from demcal.measure.bed import BedNumbers
from demcal.measure.flow import FlowNumbers
from demcal.measure.readings import Angles, ReadingAngles
from demcal.measure.repose import Frame, Reading, ReposeResult
from demcal.measure.shear import ShearNumbers
from demcal.scene.checks import Check

# Raised whenever a field is added, removed or changes its meaning; a result written
# under another version is never reused (the run is simply run again).
# 2: the settled bed's dump and the run's other numbers (``bed``)
RESULT_SCHEMA_VERSION: Literal[2] = 2

Status = Literal["ok", "failed", "unstable", "not_settled"]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


def stored_checksum(stored: dict[str, object]) -> str:
    """sha256 of a stored result's canonical JSON, without its checksum field. A file is
    checked on the JSON it holds, so a field a later demcal adds with a default does not
    make an untouched result look edited."""
    body = {k: v for k, v in stored.items() if k != "content_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


class RollingFrictionValues(_Frozen):
    """Rolling friction as the case gave it and as it reached the deck."""

    convention: str
    pp: float
    pw: float
    liggghts_pp: float
    liggghts_pw: float
    model: str = "epsd2"


class Versions(_Frozen):
    demcal: str
    liggghts: str | None


class RunResult(Angles):
    """One run (see the module docstring). Angles in degrees, times in seconds.

    Only an ``ok`` flow-box run carries angles, a heap and readings; an ``ok`` shear-cell
    run carries ``shear`` instead. ``cached`` and
    ``remeasured`` describe this call, not the run, and are not stored.
    """

    schema_version: Literal[2] = RESULT_SCHEMA_VERSION
    status: Status
    message: str
    # why a ``failed`` run has no angle (None otherwise; see demcal.core.errors.Failure)
    failure: Failure | None = None
    heap: ReposeResult | None = None
    readings: dict[str, ReadingAngles] | None = None
    # retained grains, the bed's and the heap's bulk density and porosity
    bed: BedNumbers | None = None
    # the box's drain after the gates open (demcal.measure.flow; None before it was read)
    flow: FlowNumbers | None = None
    # a shear cell's τ/σn and μ_eff (demcal.measure.shear; scene shear_cell only)
    shear: ShearNumbers | None = None
    measure_version: int
    checks_before: tuple[Check, ...] | None = None
    checks: tuple[Check, ...] | None = None
    n_particles: int | None
    n_requested: int
    n_on_plate: int | None
    shape: str
    spheres_per_grain: int
    simulated_time_s: float | None
    wall_time_s: float
    liggghts_wall_s: float
    time_step_s: float
    rayleigh_time_s: float
    hertz_time_s: float
    seed: int
    mpi_ranks: int
    rolling_friction: RollingFrictionValues
    run_dir: str
    frame: Frame | None  # the flow box's measurement frame (None in the shear cell)
    exit_code: int | None
    warnings: tuple[str, ...] = ()
    case: Case
    versions: Versions
    run_key: str
    files: tuple[str, ...]
    rerun_because: str | None = None
    # LIGGGHTS ran the deck to its end (exit 0, final state written): the same deck and
    # seed give the same outcome, so the cache reuses even a failure of such a run (no
    # heap, not at rest, unstable). A crash, a kill or a time-out is run again.
    reproducible: bool = False
    final_dump_sha256: str | None = None
    settled_dump_sha256: str | None = None
    content_sha256: str = ""
    cached: bool = Field(default=False, exclude=True)
    remeasured: bool = Field(default=False, exclude=True)

    @model_validator(mode="before")
    @classmethod
    def _failure_of_an_older_result(cls, data: Any) -> Any:
        """A result written before ``failure`` was a field says it only in its message:
        read once here (the words demcal.measure.repose and demcal.run.status wrote), so
        that nothing downstream reads a message."""
        if not isinstance(data, dict) or "failure" in data or data.get("status") != "failed":
            return data
        message = str(data.get("message", ""))
        if message.startswith("measurement: no heap"):
            failure = "did_not_flow" if "did not flow off" in message else "no_heap"
        elif message.startswith("measurement:"):
            failure = "measurement"
        else:
            failure = "simulation"
        return {**data, "failure": failure}

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def path(self) -> Path:
        return Path(self.run_dir)

    @property
    def reading(self) -> Reading | None:
        """How the angles were read (None without a heap)."""
        return self.heap.reading if self.heap is not None else None

    def stored(self) -> dict[str, object]:
        """The JSON object result.json holds (strict JSON: no NaN)."""
        return self.model_dump(mode="json")

    def checksum(self) -> str:
        """sha256 of the stored object's canonical JSON, without the checksum field."""
        return stored_checksum(self.stored())

    def sealed(self) -> RunResult:
        """This result with its checksum filled in, ready to be written."""
        return self.model_copy(update={"content_sha256": self.checksum()})
