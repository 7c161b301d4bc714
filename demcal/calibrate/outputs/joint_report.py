"""What a calibration to two targets writes: calibration.json (every target and what the
answer measured, and the verdict on identifiability), ladder.csv (every pair run, both
observables), report.md, valley.png (both observables' iso-lines and the region),
calibrated.yaml and the material card."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.calibrate.inputs.request import CalibrationRequest
from demcal.calibrate.joint.model import observed
from demcal.calibrate.joint.search import JointOutcome, JointSearch, answer_records
from demcal.calibrate.outputs.ladder_outputs import write_calibrated_case
from demcal.calibrate.outputs.material_card import write_material_card
from demcal.calibrate.outputs.summary_builder import (
    BetaAnswer,
    FrictionAnswer,
    SummaryContext,
    calibration_summary,
)
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.core.atomic import write_text_atomic
from demcal.core.formatting import cell
from demcal.core.record_fields import finite_or_none
from demcal.measure.uncertainty import beta_error

# what a pinned two-number answer's μs and μr intervals rest on
JOINT_BASIS = "the 95 % region of pairs consistent with both targets"


def pairs_table(search: JointSearch, outcome: JointOutcome) -> pd.DataFrame:
    """A row per pair run: its role, wall values, and both observables over its seeds."""
    records = search.evaluator.journal.runs()
    rows = []
    for point, role in outcome.pairs:
        at = [r for r in records if r.point == point.key()]
        mu_s_pw, mu_r_pw = search.friction.wall_values(point)
        row: dict[str, Any] = {
            "role": role,
            "mu_s_pp": point.mu_s,
            "mu_r_pp": point.mu_r,
            "mu_s_pw": mu_s_pw,
            "mu_r_pw": mu_r_pw,
        }
        for name in ("beta", search.second.observable):
            error = beta_error(observed(at, name))
            row |= {
                f"{name}_mean": error.mean,
                f"{name}_stderr": error.scatter,
                f"{name}_n": error.n,
            }
        rows.append(row)
    return pd.DataFrame(rows)


def write_outputs(
    folder: CalibrationDir,
    search: JointSearch,
    outcome: JointOutcome,
    request: CalibrationRequest,
    started: float,
) -> CalibrationSummary:
    """Every output of a joint calibration; the summary, typed before it is written."""
    friction, evaluator = search.friction, search.evaluator
    point = outcome.point or friction.start
    table = pairs_table(search, outcome)
    write_text_atomic(folder.output("ladder.csv"), table.to_csv(index=False))
    calibrated = write_calibrated_case(
        folder, friction, request, point, outcome.status, outcome.message
    )
    b = outcome.beta
    beta = BetaAnswer(
        beta=finite_or_none(b.mean) if b else None,
        stderr=finite_or_none(b.stderr) if b else None,
        fit_error=None,
        error=finite_or_none(b.stderr) if b else None,
        n_seeds=b.n if b else 0,
        tolerance_deg=finite_or_none(b.tolerance) if b else None,
    )
    targets, identifiability, intervals = answer_records(search, outcome)
    summary = calibration_summary(
        SummaryContext(folder, friction, request, evaluator, started),
        point=point,
        calibrated=calibrated,
        status=outcome.status,
        message=outcome.message,
        beta=beta,
        rungs=len(outcome.pairs),
        frictions=None if intervals is None else FrictionAnswer(*intervals, _basis(request)),
        targets=targets,
        identifiability=identifiability,
    )
    write_text_atomic(folder.output("report.md"), "\n".join(report_lines(summary, table)) + "\n")
    if request.pictures and outcome.models is not None:
        plot_joint(folder.output("valley.png"), search, outcome, table)
    answer = [r for r in evaluator.journal.runs() if r.point == point.key()]
    write_material_card(folder.path, friction.case_at(point), summary, answer, str(calibrated))
    folder.write_summary(summary, request.settings_sha256())
    return summary


def report_lines(summary: CalibrationSummary, table: pd.DataFrame) -> list[str]:
    """report.md of a joint calibration."""
    lines = [
        f"# {summary.case}: calibrated to two targets",
        "",
        f"**{summary.status}**: {summary.message}",
        "",
        f"μs_pp {summary.mu_s_pp:g}, μr_pp {summary.mu_r_pp:g} "
        f"({summary.rolling_friction_convention}), μs_pw {summary.mu_s_pw:g}, "
        f"μr_pw {summary.mu_r_pw:g}; {summary.runs} runs.",
        "",
        "| observable | target | measured | ± SE | tolerance | one run's seed sd |",
        "|---|---|---|---|---|---|",
    ]
    for t in summary.targets:
        unit = f" {t.unit}" if t.unit else ""
        lines.append(
            f"| {t.label} | {t.target:g}{unit} | {cell(t.measured, '.4g')} | "
            f"{cell(t.stderr, '.3g')} | {cell(t.tolerance, '.3g')} | {cell(t.seed_sd, '.3g')} |"
        )
    ident = summary.identifiability
    if ident is not None:
        lines += [
            "",
            "## Do the two targets pin the pair?",
            "",
            f"Where they are predicted to meet (μs {ident.mu_s_pp:g}, μr {ident.mu_r_pp:g}) "
            f"their iso-lines cross at {cell(ident.crossing_angle_deg, '.1f')}° (in axes "
            "normalised by the calibration's bounds); the 95 % "
            f"region of pairs consistent with both at 5 seeds spans ± "
            f"{cell(ident.half_width_mu_s, '.3g')} in μs and ± "
            f"{cell(ident.half_width_mu_r, '.3g')} in μr: "
            f"{'pinned' if ident.pinned else 'not pinned'}"
            + (f" ({ident.failing} does not separate μs from μr)." if ident.failing else "."),
        ]
    lines += ["", "## Pairs run", "", *markdown_table(table), ""]
    lines += ["![both observables' iso-lines, the runs and the region](valley.png)"]
    return lines


def markdown_table(table: pd.DataFrame) -> list[str]:
    """A table's rows as Markdown, numbers to four significant figures."""
    head = "| " + " | ".join(table.columns) + " |"
    rule = "|" + "---|" * len(table.columns)
    rows = [
        "| " + " | ".join(cell(v, ".4g") if not isinstance(v, str) else v for v in row) + " |"
        for row in table.itertuples(index=False)
    ]
    return [head, rule, *rows]


def plot_joint(path: Path, search: JointSearch, outcome: JointOutcome, table: pd.DataFrame) -> None:
    """Both observables' iso-lines (their targets bold), the pairs run, the region."""
    from demcal.core.figures import pyplot, save_figure

    assert outcome.models is not None
    plt = pyplot()
    (s0, s1), (r0, r1) = search.bounds()
    s, r = np.meshgrid(np.linspace(s0, s1, 60), np.linspace(r0, r1, 60))
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    for model, colour in zip(outcome.models, ("#1f4e79", "#b5462f"), strict=True):
        z = model.surrogate.predict(s.ravel(), r.ravel())[0].reshape(s.shape)
        ax.contour(s, r, z, levels=8, colors=colour, linewidths=0.6, alpha=0.6)
        ax.contour(s, r, z, levels=[model.target], colors=colour, linewidths=2.2)
        ax.plot([], [], color=colour, linewidth=2.2, label=f"{model.observable} = {model.target:g}")
    if len(table):
        ax.plot(table["mu_s_pp"], table["mu_r_pp"], "k.", label="pairs run")
    verdict = outcome.verdict
    if verdict is not None and verdict.region is not None:
        edge = verdict.region.ellipse()
        ax.plot(edge[:, 0], edge[:, 1], "k--", label="95 % region")
    if verdict is not None and verdict.segment:
        seg = np.array(verdict.segment)
        ax.plot(
            seg[:, 0], seg[:, 1], color="0.4", linewidth=4, alpha=0.4, label="consistent segment"
        )
    ax.set_xlabel("μs particle–particle")
    ax.set_ylabel("μr particle–particle")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def _basis(request: CalibrationRequest) -> str:
    lab = request.target_uncertainty
    return JOINT_BASIS + (f", β's with its own scatter ({lab.basis})" if lab is not None else "")
