"""What a finished calibration writes into its folder: ``ladder.csv``,
``calibrated.yaml`` (a case with the result, ready for ``demcal run``), ``report.md``
with ``ladder.png``, the valley (``valley.csv``, ``valley.png``), the material card and
the typed summary (`demcal.calibrate.record.folder.CalibrationDir.write_summary`).

Every text file is written one escaped line per value (`demcal.core.text`): a path in
a comment can add no line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import yaml

from demcal.calibrate.checks.valley_checks import ValleyOutcome
from demcal.calibrate.execution.evaluator import Evaluator
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.request import CalibrationRequest
from demcal.calibrate.ladder.rungs import Outcome, Point, Rung
from demcal.calibrate.outputs.ladder_report import (
    calibration_markdown,
    ladder_table,
    plot_ladder,
    write_ladder_csv,
)
from demcal.calibrate.outputs.material_card import write_material_card
from demcal.calibrate.outputs.summary_builder import (
    BetaAnswer,
    FrictionAnswer,
    SummaryContext,
    calibration_summary,
)
from demcal.calibrate.outputs.valley_plot import plot_valley, write_valley_csv
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.calibrate.surrogate.friction_interval import BASIS as FRICTION_BASIS
from demcal.calibrate.surrogate.friction_interval import friction_intervals, saturated_from
from demcal.core.atomic import write_text_atomic
from demcal.core.text import comment_lines
from demcal.measure.uncertainty import beta_error


def result_warnings(best: Rung | None) -> list[str]:
    """What makes the result's β less than it seems: failed runs at its friction pair
    (a bed that did not flow, an unstable run) leave β a mean over the packings that
    gave a heap."""
    if best is None or not best.stats.failed:
        return []
    n, failed = best.stats.n, best.stats.failed
    return [
        f"{failed} of {n + failed} runs at the calibrated friction pair failed (journal.jsonl "
        f"says why); β is the mean of the {n} that gave a heap, and speaks for those "
        "packings only."
    ]


def write_calibrated_case(
    folder: CalibrationDir,
    friction: FrictionCase,
    request: CalibrationRequest,
    point: Point,
    status: str,
    message: str,
) -> Path:
    """calibrated.yaml: what differs from the reference scene, as a case file holds it,
    under one comment line per value."""
    path = folder.output("calibrated.yaml")
    data = friction.case_at(point).model_dump(mode="json", exclude_defaults=True)
    second = request.second
    asked = f"--target {request.target:g}" + (
        f" with {second.observable} {second.value:g}" if second is not None else ""
    )
    comment = comment_lines(
        [
            f"demcal calibrate {request.source} {asked}: {status}",
            f"target from: {request.target_source}",
            message,
        ]
    )
    write_text_atomic(path, comment + yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return path


@dataclass(frozen=True)
class CalibrationOutputs:
    """The writer of one calibration's outputs, once its ladder and valley are done."""

    folder: CalibrationDir
    friction: FrictionCase
    request: CalibrationRequest
    evaluator: Evaluator
    started: float  # time.monotonic() when the calibration started

    def write(
        self, outcome: Outcome, warnings: list[str], found: ValleyOutcome
    ) -> CalibrationSummary:
        """Write every output; return the summary as calibration.json stores it."""
        table = ladder_table(outcome.rungs, self.friction.wall_values)
        write_ladder_csv(self.folder.output("ladder.csv"), table)
        best = outcome.best
        point = best.stats.point if best else self.friction.start
        calibrated = self._calibrated_case(point, outcome)
        warnings = warnings + outcome.warnings + result_warnings(best)
        # typed before anything is written from it: what is written is what `demcal
        # report` will accept
        summary = self._summary(outcome, point, warnings, found, calibrated)
        self._ladder_pictures(table, outcome)
        write_text_atomic(
            self.folder.output("report.md"),
            calibration_markdown(summary, table, outcome, "ladder.png"),
        )
        write_valley_csv(self.folder.output("valley.csv"), found.rows)
        if self.request.pictures:
            plot_valley(
                self.folder.output("valley.png"),
                found.surrogate,
                found.samples,
                found.rows,
                self.request.target,
            )
        answer = [r for r in self.evaluator.journal.runs() if r.point == point.key()]
        case = self.friction.case_at(point)
        write_material_card(self.folder.path, case, summary, answer, str(calibrated))
        self.folder.write_summary(summary, self.request.settings_sha256())
        return summary

    def _calibrated_case(self, point: Point, outcome: Outcome) -> Path:
        return write_calibrated_case(
            self.folder, self.friction, self.request, point, outcome.status, outcome.message
        )

    def _summary(
        self,
        outcome: Outcome,
        point: Point,
        warnings: list[str],
        found: ValleyOutcome,
        calibrated: Path,
    ) -> CalibrationSummary:
        best = outcome.best
        error = best.stats.error if best else beta_error([])
        return calibration_summary(
            SummaryContext(self.folder, self.friction, self.request, self.evaluator, self.started),
            point=point,
            calibrated=calibrated,
            status=outcome.status,
            message=outcome.message,
            beta=BetaAnswer.measured(error, outcome.tolerance_deg, outcome.stated),
            rungs=len(outcome.rungs),
            valley_runs=found.runs,
            frictions=self._friction_intervals(outcome, point, found),
            warnings=warnings,
            bound=outcome.bound,
            valley=found.rows,
        )

    def _friction_intervals(
        self, outcome: Outcome, point: Point, found: ValleyOutcome
    ) -> FrictionAnswer | None:
        """μs_pp's and μr_pp's 95 % half-widths of a converged answer (none otherwise)."""
        stated = outcome.stated
        if outcome.status != "converged" or stated is None or found.surrogate is None:
            return None
        # the target's own 95 % half-width adds to the simulation's in quadrature: the
        # pairs consistent with both the lab's heaps and the runs
        lab = self.request.target_uncertainty
        half = math.hypot(stated.half_width_deg, lab.half_width_deg if lab else 0.0)
        intervals = friction_intervals(
            found.surrogate.predict,
            point,
            half,
            self.friction.bounds.mu_s,
            self.friction.bounds.mu_r,
        )
        basis = (
            FRICTION_BASIS if lab is None else f"{FRICTION_BASIS}; with the target's ({lab.basis})"
        )
        saturated = None
        if intervals.mu_s is None:  # β does not pin μs: has it stopped rising with it?
            saturated = saturated_from(
                found.surrogate.predict, point, half, self.friction.bounds.mu_s
            )
        return FrictionAnswer(intervals.mu_s, intervals.mu_r, basis, saturated)

    def _ladder_pictures(self, table: pd.DataFrame, outcome: Outcome) -> None:
        if not (len(table) and self.request.pictures):
            return
        tolerance = outcome.tolerance_deg
        if not math.isfinite(tolerance):
            tolerance = self.friction.base.calibration.tolerance_deg
        plot_ladder(self.folder.output("ladder.png"), table, self.request.target, tolerance)
