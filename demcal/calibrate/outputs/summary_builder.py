"""The one place a `CalibrationSummary` is built, by keyword, for both kinds of
calibration (the ladder's, `outputs.ladder_outputs`, and two numbers',
`outputs.joint_report`): what only the answer knows comes in as typed parts (`BetaAnswer`,
`FrictionAnswer`), what every calibration has (case, target, wall values, runs, folder)
is read here."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from demcal.calibrate.execution.evaluator import Evaluator
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.point import Point
from demcal.calibrate.inputs.request import CalibrationRequest
from demcal.calibrate.ladder.rungs import StatedBeta
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import (
    CalibrationStatus,
    CalibrationSummary,
    IdentifiabilityRecord,
    TargetRecord,
    ValleyRecord,
)
from demcal.core.record_fields import finite_or_none
from demcal.measure.uncertainty import BetaError


@dataclass(frozen=True)
class BetaAnswer:
    """β as the answer states it (°; None where nothing was measured): its mean, seed
    standard error, fit error, combined error, seeds, the tolerance it met, and a
    converged answer's 95 % half-width with what it rests on."""

    beta: float | None
    stderr: float | None
    fit_error: float | None
    error: float | None
    n_seeds: int
    tolerance_deg: float | None
    interval_deg: float | None = None
    basis: str | None = None

    @classmethod
    def measured(
        cls, error: BetaError, tolerance_deg: float, stated: StatedBeta | None = None
    ) -> BetaAnswer:
        """From the seeds' error; a stated answer's β and interval replace the mean."""
        return cls(
            beta=stated.beta if stated is not None else finite_or_none(error.mean),
            stderr=finite_or_none(error.scatter),
            fit_error=finite_or_none(error.fit),
            error=finite_or_none(error.combined),
            n_seeds=error.n,
            tolerance_deg=finite_or_none(tolerance_deg),
            interval_deg=stated.half_width_deg if stated is not None else None,
            basis=stated.basis if stated is not None else None,
        )


@dataclass(frozen=True)
class FrictionAnswer:
    """The 95 % half-widths of μs_pp and μr_pp (None: not pinned) and what they rest on."""

    mu_s_interval: float | None
    mu_r_interval: float | None
    basis: str
    mu_s_at_least: float | None = None  # β saturated in μs from here (no μs value)


@dataclass(frozen=True)
class SummaryContext:
    """What every calibration's summary reads of where it ran."""

    folder: CalibrationDir
    friction: FrictionCase
    request: CalibrationRequest
    evaluator: Evaluator
    started: float  # time.monotonic() when the calibration began


def calibration_summary(
    where: SummaryContext,
    *,
    point: Point,
    calibrated: Path,
    status: CalibrationStatus,
    message: str,
    beta: BetaAnswer,
    rungs: int,
    valley_runs: int = 0,
    frictions: FrictionAnswer | None = None,
    warnings: Sequence[str] = (),
    bound: str = "",
    valley: Sequence[ValleyRecord] = (),
    targets: Sequence[TargetRecord] = (),
    identifiability: IdentifiabilityRecord | None = None,
) -> CalibrationSummary:
    """The summary of a calibration that answered ``point`` (typed, and so checked,
    before anything is written from it)."""
    friction, evaluator = where.friction, where.evaluator
    mu_s_pw, mu_r_pw = friction.wall_values(point)
    lab = where.request.target_uncertainty
    return CalibrationSummary(
        status=status,
        message=message,
        case=friction.base.name,
        target=where.request.target,
        target_source=where.request.target_source,
        tolerance_deg=beta.tolerance_deg,
        beta=beta.beta,
        beta_stderr=beta.stderr,
        beta_fit_error=beta.fit_error,
        beta_error=beta.error,
        n_seeds=beta.n_seeds,
        beta_interval_deg=beta.interval_deg,
        beta_basis=beta.basis,
        mu_s_pp=point.mu_s,
        mu_r_pp=point.mu_r,
        mu_s_pp_interval=frictions.mu_s_interval if frictions is not None else None,
        mu_r_pp_interval=frictions.mu_r_interval if frictions is not None else None,
        friction_basis=frictions.basis if frictions is not None else None,
        mu_s_pp_at_least=frictions.mu_s_at_least if frictions is not None else None,
        mu_s_pw=mu_s_pw,
        mu_r_pw=mu_r_pw,
        rolling_friction_convention=friction.base.material.rolling_friction.convention,
        runs=evaluator.executed,
        ladder_runs=evaluator.executed - valley_runs,
        valley_runs=valley_runs,
        runs_this_session=evaluator.executed_now,
        rungs=rungs,
        wall_time_s=time.monotonic() - where.started,
        calibrated_case=str(calibrated),
        directory=str(where.folder.path),
        warnings=list(warnings),
        bound=bound,
        valley=list(valley),
        targets=list(targets),
        identifiability=identifiability,
        target_sd_deg=lab.sd_deg if lab is not None else None,
        target_n=lab.n if lab is not None else None,
        target_interval_deg=lab.half_width_deg if lab is not None else None,
        target_basis=lab.basis if lab is not None else None,
    )
