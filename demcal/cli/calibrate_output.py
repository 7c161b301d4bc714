"""What `demcal calibrate` prints: the answer (or, for several targets, one line each)."""

from __future__ import annotations

import json
import sys

import typer

from demcal.calibrate.record.summary import (
    CalibrationSummary,
    frictions_line,
    uncertainty_line,
    valley_check_lines,
)
from demcal.calibrate.record.targets_summary import TargetsSummary
from demcal.cli.common import out


def print_summary(summary: CalibrationSummary, as_json: bool) -> None:
    """The answer on stdout (JSON, or four lines); exit code 1 unless it converged."""
    if as_json:
        sys.stdout.write(json.dumps(summary.stored(), indent=2) + "\n")
    else:
        out.print(f"[bold]{summary.status}[/]: {summary.message}")
        out.print(f"  {frictions_line(summary)}", markup=False)
        out.print(f"  {uncertainty_line(summary)}", markup=False)
        if summary.friction_basis:
            out.print(f"  (± 95 %: {summary.friction_basis})", markup=False)
        out.print(
            f"  runs {summary.runs} · wall time {summary.wall_time_s:.0f} s · "
            f"case {summary.calibrated_case}",
            markup=False,
        )
        for t in summary.targets:
            unit = f" {t.unit}" if t.unit else ""
            measured = "—" if t.measured is None else f"{t.measured:.4g} ± {t.stderr or 0:.2g}"
            out.print(f"  {t.label}: target {t.target:g}{unit}, measured {measured}", markup=False)
        for line in valley_check_lines(summary):
            out.print(f"  {line}", markup=False)
        for warning in summary.warnings:
            out.print(f"  warning: {warning}", markup=False)
    if summary.status != "converged":
        raise typer.Exit(1)


def print_targets(total: TargetsSummary, as_json: bool) -> None:
    """A line per target; exit code 1 unless every target converged."""
    if as_json:
        sys.stdout.write(total.model_dump_json(indent=2) + "\n")
    else:
        for r in total.answers:
            out.print(
                f"{r.target:g}°: [bold]{r.status}[/] μs_pp {r.mu_s_pp:g} "
                f"μr_pp {r.mu_r_pp:g} · {r.runs} runs"
            )
        out.print(f"  {total.runs} runs together · folder {total.directory}", markup=False)
    if not total.converged:
        raise typer.Exit(1)
