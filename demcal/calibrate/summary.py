"""A calibration's summary (``calibration.json`` of a calibration folder), typed: what
`demcal calibrate` writes and what `demcal report` and a multi-target calibration read.

The model is strict (no string where a number goes), every number finite and in its
range, every list bounded: a forged or damaged summary is refused by key, in one line,
before a report is drawn from it.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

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


class ValleyRecord(StrictRecord):
    """One row of the valley (see `demcal.calibrate.valley_report.ValleyRow`)."""

    mu_s_pp: Friction
    mu_r_pp: Friction
    mu_s_pw: Friction
    mu_r_pw: Friction
    predicted_beta_sd_deg: Degrees | None
    mu_r_pp_low: Friction | None
    mu_r_pp_high: Friction | None
    role: Literal["answer", "valley"]
    check: Literal["confirmed", "refuted", "no angle", "not run"]
    measured_beta_deg: MeasuredAngle | None = None
    measured_stderr_deg: Degrees | None = None
    seeds: Count = 0


class CalibrationSummary(StrictRecord):
    """The answer of one calibration: its status, β with its error, the four frictions,
    the runs it took and where its outputs are."""

    status: Literal["converged", "unreachable", "budget_exhausted", "failed"]
    message: Text
    case: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")]
    target: Angle
    target_source: Text
    tolerance_deg: Degrees | None
    beta: MeasuredAngle | None
    beta_stderr: Degrees | None
    beta_fit_error: Degrees | None
    beta_error: Degrees | None
    n_seeds: Count
    mu_s_pp: Friction
    mu_r_pp: Friction
    mu_s_pw: Friction
    mu_r_pw: Friction
    rolling_friction_convention: Literal["liggghts", "length_m", "edem_rvd", "edem_standard"]
    runs: Count
    ladder_runs: Count
    valley_runs: Count
    runs_this_session: Count
    rungs: Count
    wall_time_s: Seconds
    calibrated_case: Text
    directory: Text
    warnings: Annotated[list[Text], Field(max_length=100)]
    bound: Annotated[str, Field(max_length=200)]
    valley: list[ValleyRecord] = Field(default_factory=list, max_length=10_000)

    def stored(self) -> dict[str, Any]:
        """The summary as calibration.json holds it (without its version and checksum)."""
        return self.model_dump(mode="json")
