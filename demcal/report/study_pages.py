"""`demcal report` pages of the folders that hold several answers: a calibration to
several targets (``targets.csv`` and a folder per target) and the μs × μr sensitivity
study (``sensitivity.csv``, ``two_observables.md`` and its picture)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from demcal.calibrate.drivers.many import TARGETS_CSV
from demcal.calibrate.record.folder import CalibrationDir
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.report.page import Report, read_table, subtitle
from demcal.studies.sensitivity.report import ISO_LINES_PNG, PAGE_NAME, SENSITIVITY_CSV


def targets_report(folder: Path, where: Callable[[str | Path], str]) -> Report:
    """One page for a calibration to several targets: the table of answers, then each
    target's own summary (read back typed) with its ladder and valley pictures."""
    table = read_table(folder / TARGETS_CSV)
    subs = sorted(
        p for p in folder.iterdir() if p.is_dir() and CalibrationDir(p).holds_a_calibration()
    )
    summaries = [(sub, CalibrationDir(sub).read_summary()) for sub in subs]
    name = summaries[0][1].case if summaries else folder.name
    targets = ", ".join(f"{s.target:g}°" for _, s in summaries)
    report = Report(f"Calibration of {name} to {targets}", subtitle(None))
    overview = report.section("The answers")
    overview.text(
        "One run cache and one surrogate for all targets; each target's folder holds its "
        "ladder, valley and material card."
    )
    if "directory" in table.columns:
        table["directory"] = [where(d) if isinstance(d, str) else d for d in table["directory"]]
    overview.table(table)
    for sub, summary in summaries:
        section = report.section(f"Target {summary.target:g}° ({where(sub)})")
        section.text(f"{summary.status}: {summary.message}")
        section.image(CalibrationDir(sub).output("ladder.png"), "The ladder's rungs: β ± se.")
        section.image(CalibrationDir(sub).output("valley.png"), "The valley of this target.")
    return report


def sensitivity_report(folder: Path, where: Callable[[str | Path], str]) -> Report:
    """One page for a sensitivity study: its verdicts page as written, its grid's table
    and the iso-line picture."""
    report = Report(f"Sensitivity study in {where(folder)}", subtitle(None))
    page = folder / PAGE_NAME
    if page.exists():
        report.section("The study").pre(read_text(page, "study page", MAX_TABLE_BYTES))
    report.section("Iso-lines").image(
        folder / ISO_LINES_PNG, "β's and the bed's bulk density's iso-lines."
    )
    report.section("The grid").table(read_table(folder / SENSITIVITY_CSV))
    return report
