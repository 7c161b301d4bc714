"""A calibration's summary (``calibration.json`` of a calibration folder), typed: what
`demcal calibrate` writes and what `demcal report` and a multi-target calibration read.

The model is strict (no string where a number goes), every number finite and in its
range, every list bounded: a forged or damaged summary is refused by key, in one line,
before a report is drawn from it.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from demcal.core.formatting import with_interval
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

CalibrationStatus = Literal[
    "converged", "unreachable", "budget_exhausted", "failed", "not_identifiable", "jammed"
]
ValleyRole = Literal["answer", "valley"]
ValleyCheck = Literal["confirmed", "refuted", "no angle", "not run"]


class ValleyRecord(StrictRecord):
    """A row of the valley (valley.csv and the summary): a predicted pair, and what real runs
    said of it (``check``: "no angle" when its runs failed; None where nothing was
    predicted, as for the answer's row)."""

    mu_s_pp: Friction
    mu_r_pp: Friction
    mu_s_pw: Friction
    mu_r_pw: Friction
    predicted_beta_sd_deg: Degrees | None
    mu_r_pp_low: Friction | None
    mu_r_pp_high: Friction | None
    role: ValleyRole
    check: ValleyCheck
    measured_beta_deg: MeasuredAngle | None = None
    measured_stderr_deg: Degrees | None = None
    seeds: Count = 0


class TargetRecord(StrictRecord):
    """One target of a calibration and what its answer measured (``observable``: ``beta``
    or one of `demcal.measure.bed.OBSERVABLES`; values in its unit)."""

    observable: Annotated[str, Field(pattern=r"^[a-z_0-9]{1,40}$")]
    label: Text
    unit: Annotated[str, Field(max_length=20)]
    target: Annotated[float, Field(allow_inf_nan=False)]
    measured: Annotated[float, Field(allow_inf_nan=False)] | None
    stderr: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None
    tolerance: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None
    seed_sd: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None

    def shown(self) -> str:
        """``β 16°``, ``the settled bed's bulk density 1420 kg/m³``: for titles and cards."""
        unit = self.unit if self.unit in ("", "°") else f" {self.unit}"
        return f"{self.label} {self.target:g}{unit}"


def targets_shown(summary: CalibrationSummary) -> str:
    """What a calibration aimed at, in words: each target, or the one angle."""
    if not summary.targets:
        return f"β {summary.target:g}°"
    return " and ".join(t.shown() for t in summary.targets)


class IdentifiabilityRecord(StrictRecord):
    """Whether two targets pin the friction pair (`demcal.calibrate.surrogate.identifiability`):
    the angle between their iso-lines where they cross, the 95 % region of pairs
    consistent with both, and the segment of the valley consistent with both when the
    region is not closed."""

    crossing_angle_deg: Annotated[float, Field(ge=0, le=90, allow_inf_nan=False)] | None
    # the region's centre (the answer moved by the local linear model to where both
    # targets are met), its 95 % half-widths, covariance (row by row) and scale k
    mu_s_pp: Annotated[float, Field(allow_inf_nan=False)]
    mu_r_pp: Annotated[float, Field(allow_inf_nan=False)]
    half_width_mu_s: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None
    half_width_mu_r: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None
    covariance: (
        Annotated[
            list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=4, max_length=4)
        ]
        | None
    )
    level: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = None
    pinned: bool
    failing: Text | None
    segment: Annotated[
        list[Annotated[list[Friction], Field(min_length=2, max_length=2)]],
        Field(max_length=10_000),
    ] = Field(default_factory=list)


class CalibrationSummary(StrictRecord):
    """The answer of one calibration: its status, β with its error, the four frictions,
    the runs it took and where its outputs are."""

    status: CalibrationStatus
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
    # a converged answer's 95 % interval: its half-width and what it rests on ("5
    # seeds", "a local model over 14 runs"); β above is then the stated one
    beta_interval_deg: Degrees | None = None
    beta_basis: Text | None = None
    mu_s_pp: Friction
    mu_r_pp: Friction
    # an answer's 95 % half-widths on the two frictions that move (None: not pinned by
    # what was measured, or no answer), and what they rest on
    # (demcal.calibrate.surrogate.friction_interval, or the joint region)
    mu_s_pp_interval: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None
    mu_r_pp_interval: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None
    friction_basis: Text | None = None
    # where β stopped rising with μs at the answer's μr (a β-only answer there says
    # "μs ≥ this", not a value: demcal.calibrate.surrogate.friction_interval)
    mu_s_pp_at_least: Friction | None = None
    # the target's own scatter, when it came with one (photos, lab heaps): its sd over
    # target_n heaps, the 95 % half-width of their mean, and what they were
    target_sd_deg: Degrees | None = None
    target_n: Count | None = None
    target_interval_deg: Degrees | None = None
    target_basis: Text | None = None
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
    # a calibration to two targets (β and one of the bed's numbers): each target with
    # what the answer measured, and whether the two pin the pair
    targets: list[TargetRecord] = Field(default_factory=list, max_length=10)
    identifiability: IdentifiabilityRecord | None = None

    def stored(self) -> dict[str, Any]:
        """The summary as calibration.json holds it (without its version and checksum)."""
        return self.model_dump(mode="json")


def frictions_line(summary: CalibrationSummary) -> str:
    """The four frictions as an answer states them: the two that move with their 95 %
    intervals to the digits those support, the wall values as the wall rule set them."""
    mu_s = with_interval(summary.mu_s_pp, summary.mu_s_pp_interval)
    if summary.mu_s_pp_at_least is not None:
        return (
            f"μs_pp ≥ {summary.mu_s_pp_at_least:.2g} (β no longer rises with μs above it here; "
            f"a test where sliding sets the strength, a shear cell, pins it)  μr_pp "
            f"{with_interval(summary.mu_r_pp, summary.mu_r_pp_interval)}  μs_pw "
            f"{summary.mu_s_pw:.3g}  μr_pw {summary.mu_r_pw:.3g}  "
            f"({summary.rolling_friction_convention})"
        )
    mu_r = with_interval(summary.mu_r_pp, summary.mu_r_pp_interval)
    pinned = summary.friction_basis is not None
    note_s = "" if not pinned or summary.mu_s_pp_interval else " (not pinned by β here)"
    note_r = "" if not pinned or summary.mu_r_pp_interval else " (not pinned by β here)"
    return (
        f"μs_pp {mu_s}{note_s}  μr_pp {mu_r}{note_r}  μs_pw {summary.mu_s_pw:.3g}  "
        f"μr_pw {summary.mu_r_pw:.3g}  ({summary.rolling_friction_convention})"
    )


def valley_check_lines(summary: CalibrationSummary) -> list[str]:
    """The valley points checked with real runs: what was predicted, what was measured."""
    lines = []
    for row in summary.valley:
        if row.role != "valley" or row.check == "not run":
            continue
        predicted = f"{summary.target:g} ± {row.predicted_beta_sd_deg or 0:.1f}°"
        measured = (
            "no angle"
            if row.measured_beta_deg is None
            else f"{row.measured_beta_deg:.1f} ± {row.measured_stderr_deg or 0:.1f}°"
        )
        lines.append(
            f"valley check μs_pp {row.mu_s_pp:.3g}, μr_pp {row.mu_r_pp:.3g}: predicted "
            f"{predicted}, measured {measured} ({row.seeds} seeds): {row.check}"
        )
    return lines


def uncertainty_line(summary: CalibrationSummary) -> str:
    """Both uncertainties an answer rests on: ``target 48.4 ± 0.6° (95 %, 4 photos);
    simulation ± 0.5° (95 %, 5 seeds)``, or the target taken as exact."""
    if summary.target_interval_deg is not None:
        target = (
            f"target {summary.target:g} ± {summary.target_interval_deg:.1f}° (95 %, "
            f"{summary.target_basis})"
        )
    else:
        target = f"target {summary.target:g}° taken as exact (no --target-sd, one number)"
    if summary.beta_interval_deg is None:
        return f"{target}; simulation: no interval"
    return f"{target}; simulation ± {summary.beta_interval_deg:.1f}° (95 %, {summary.beta_basis})"
