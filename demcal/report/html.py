"""`demcal report DIR`: one self-contained HTML page for a run, a calibration or a study.

The page holds its tables, its plots and the heap pictures (PNG embedded as data
URIs), the case, the versions and the wall times, so it can be attached to a report
as one file. The kind of folder is told by its owners: a calibration's journal
(`CalibrationDir`), a study's table, or a run's result (`RunDir`).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import jinja2
import pandas as pd
import yaml

from demcal.calibrate.ladder.rungs import Point
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import CalibrationSummary, targets_shown
from demcal.core.atomic import write_text_atomic
from demcal.core.errors import DemcalError, ReadError, SetupError
from demcal.core.formatting import cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.output_paths import output_file
from demcal.measure.repose import Reading, reading_name
from demcal.report.folder_kind import folder_kind
from demcal.report.page import (
    Report,
    Section,
    case_yaml,
    liggghts_of,
    pairs,
    read_table,
    subtitle,
)
from demcal.report.render import plate_ends, plot_profiles, render_heap
from demcal.report.study_pages import sensitivity_report, targets_report
from demcal.run.result import RunResult
from demcal.run.rundir import RunDir
from demcal.scene.deck import templates_dir
from demcal.studies.record import read_study_record
from demcal.studies.study import STUDY_NAME

REPORT_NAME = "report.html"
FLANKS = ("left_front", "left_back", "right_front", "right_back")


def write_report(folder: str | Path, out: str | Path | None = None) -> Path:
    """Write the HTML report of ``folder`` (default FOLDER/report.html); return its path.

    Nothing is written but that page, and pictures it draws only into ``folder`` itself
    (a run directory); paths on the page are relative to the page's own folder."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReadError(f"{folder}: no such folder")
    path = output_file(out, (".html", ".htm")) if out is not None else folder / REPORT_NAME
    where = _Relative(path.parent)
    kind = folder_kind(folder)
    if kind == "calibration":
        report = calibration_report(folder, where)
    elif kind == "targets":
        report = targets_report(folder, where)
    elif kind == "sensitivity":
        report = sensitivity_report(folder, where)
    elif kind == "run":
        report = run_report(folder, where)
    else:
        report = study_report(folder, where, kind)
    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(templates_dir()),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
    )
    html = environment.get_template("report.html.j2").render(report=report)
    try:
        write_text_atomic(path, html)
    except OSError as err:
        raise SetupError(f"{path}: cannot write the report ({err.strerror})") from None
    return path


@dataclass(frozen=True)
class _Relative:
    """Paths as the page shows them: relative to the page's own folder."""

    base: Path

    def __call__(self, path: str | Path) -> str:
        return os.path.relpath(Path(path).resolve(), self.base.resolve())


def _heap_picture(
    section: Section, run_dir: Path, ours: bool, reading: str = "its reading"
) -> None:
    """RUN_DIR/heap.png in the section, drawn now if the run left a final state but no
    picture: into the run directory when the report is of that run (``ours``), else
    into a temporary folder, so that a report writes nowhere it was not pointed. A run
    that cannot be drawn (an older demcal's result) gets a line why."""
    caption = f"Final heap seen through the front wall, with the flank lines of {reading}."
    path = run_dir / "heap.png"
    if path.exists() or not RunDir(run_dir).final_dump.exists():
        section.image(path, caption)
        return
    with tempfile.TemporaryDirectory(prefix="demcal-report-") as scratch:
        target = path if ours else Path(scratch) / "heap.png"
        try:
            render_heap(run_dir, target)
        except DemcalError as err:
            section.text(f"(no heap picture: {err})")
            return
        section.image(target, caption)


def _targets_section(section: Section, summary: CalibrationSummary, folder: Path) -> None:
    """Each target with what the answer measured, and whether the two pin the pair."""
    section.table(pd.DataFrame([t.model_dump() for t in summary.targets]))
    ident = summary.identifiability
    if ident is not None:
        section.text(
            f"Iso-lines cross at {cell(ident.crossing_angle_deg, '.1f')}° (axes normalised by "
            f"the calibration's bounds); the 95 % region is centred at μs "
            f"{ident.mu_s_pp:.4g}, μr {ident.mu_r_pp:.4g}, ± {cell(ident.half_width_mu_s, '.2g')} "
            f"in μs and ± {cell(ident.half_width_mu_r, '.2g')} in μr: "
            f"{'pinned' if ident.pinned else 'not pinned'}."
        )
    section.image(folder / "valley.png", "Both observables' iso-lines, the runs, the region.")


def _run_sections(report: Report, run_dir: Path, result: RunResult, where: _Relative) -> None:
    summary = report.section("Result")
    rows: list[tuple[str, Any]] = [
        ("status", result.status),
        ("message", result.message),
        ("β (°)", result.beta),
        ("β flank-fit error (°)", result.beta_fit_stderr),
    ]
    heap = result.heap
    reading = result.reading
    fitted = reading is not None and reading.method == "fit"
    for flank in FLANKS:
        angle = getattr(result, f"beta_{flank}")
        side, wall = flank.split("_")
        if fitted and heap is not None:
            fit = getattr(heap.profiles[wall], side).stderr_deg
            rows.append(
                (f"β {flank.replace('_', ' ')} (° ± fit stderr)", f"{cell(angle)} ± {cell(fit)}")
            )
        else:
            name = reading_name(reading) if reading is not None else "no reading"
            rows.append((f"β {flank.replace('_', ' ')} (°, {name})", cell(angle)))
    rows += [
        ("reading", reading_words(reading) if reading is not None else None),
        *(
            (f"β read as {name} (°)", values.beta if values.beta is not None else values.error)
            for name, values in (result.readings or {}).items()
        ),
        ("grains on the plate", result.n_on_plate),
        ("grains requested", result.n_requested),
        *(
            (label, getattr(result.bed, key) if result.bed is not None else None)
            for label, key in (
                ("retained mass fraction", "retained_fraction"),
                ("settled bed's bulk density, central (kg/m³)", "bed_bulk_density_kg_m3"),
                ("settled bed's porosity, central", "bed_porosity"),
                ("settled bed's porosity, whole bed", "bed_porosity_whole"),
                ("heap's porosity", "heap_porosity"),
            )
        ),
        ("simulated time (s)", result.simulated_time_s),
        ("wall time (s)", result.wall_time_s),
        ("LIGGGHTS wall time (s)", result.liggghts_wall_s),
        ("time step (s)", result.time_step_s),
        ("Rayleigh time (s)", result.rayleigh_time_s),
        ("seed", result.seed),
        ("MPI ranks", result.mpi_ranks),
        ("run directory", _folder_shown(where(run_dir), run_dir)),
    ]
    summary.table(pairs(rows))
    pictures = report.section("The heap")
    name = reading_name(reading) if reading is not None else "its reading"
    _heap_picture(pictures, run_dir, ours=True, reading=name)
    profile = run_dir / "profile.png"
    if not profile.exists() and heap is not None and result.frame is not None:
        plot_profiles(heap, profile, result.case.name, plate_ends(result.frame))
    pictures.image(
        profile, f"Free-surface profiles along each wall and the lines of the reading ({name})."
    )
    if result.checks:
        report.section("Numerical checks").table(
            pd.DataFrame([asdict(c) for c in result.checks])[
                ["name", "value", "warn_above", "fail_above", "verdict", "detail"]
            ]
        )
    report.section("Case").pre(case_yaml(result.case.model_dump(mode="json")))


def run_report(run_dir: Path, where: _Relative) -> Report:
    result = RunDir(run_dir).load()
    shown = f"β = {result.beta:.2f}°" if result.beta is not None else f"status {result.status}"
    report = Report(
        f"Run of {result.case.name}, seed {result.seed}: {shown}",
        subtitle(result.versions.liggghts),
    )
    _run_sections(report, run_dir, result, where)
    return report


READING_WORDS = {
    "fit": "a line fitted to each flank between {low:g} and {high:g} of the heap's height",
    "chord": "the crest's height over the run from the crest's edge to the plate's end",
    "half_plate": "the crest's height over half the plate (the thesis's eq. 4.3)",
}


def _folder_shown(relative: str, folder: Path) -> str:
    """A folder as the page names it: relative to the page, or by its own name where
    the page lies in it (never a bare ".")."""
    return f"{folder.name} (this page's folder)" if relative == "." else relative


def reading_words(reading: Reading) -> str:
    """How a heap was read, in words (docs/flowbox.md, 'Readings')."""
    low, high = reading.band
    return f"{reading_name(reading)}: " + READING_WORDS[reading.method].format(low=low, high=high)


def calibration_report(folder: Path, where: _Relative) -> Report:
    calibration = CalibrationDir(folder)
    summary = calibration.read_summary()
    runs = calibration.journal().runs()
    # the answer's runs, matched by the pair's quantised key (no float equality after JSON)
    answer = Point.of(summary.mu_s_pp, summary.mu_r_pp).key()
    best = [r for r in runs if r.ok and r.run_dir and r.point == answer]
    best_result = None
    if best and best[0].run_dir:
        with contextlib.suppress(ReadError):
            best_result = RunDir(Path(best[0].run_dir)).load()
    report = Report(
        f"Calibration of {summary.case} to {targets_shown(summary)}: {summary.status}",
        subtitle(
            best_result.versions.liggghts
            if best_result
            else next(filter(None, (liggghts_of(r.run_dir) for r in runs[:5])), None)
        ),
    )
    _result_section(report.section("Result"), summary)
    if summary.targets:
        _targets_section(report.section("Two targets"), summary, folder)
    ladder = report.section("The ladder")
    if (folder / "ladder.csv").exists():
        ladder.table(read_table(folder / "ladder.csv"))
    ladder.image(folder / "ladder.png", "β per rung (mean ± standard error) and the target band.")
    if runs:
        journal = pd.DataFrame([r.model_dump() for r in runs])
        columns = [
            c
            for c in ("mu_s", "mu_r", "seed", "status", "beta", "wall_time_s", "cached")
            if c in journal.columns
        ]
        report.section(f"Every run ({len(runs)}, from the journal)").table(journal[columns])
    answer_dir = best[0].run_dir if best else None
    if best_result is not None and answer_dir is not None:
        heap = report.section("The heap at the answer")
        heap.text(f"Seed {best_result.seed} of the answer, in {where(answer_dir)}.")
        _heap_picture(heap, Path(answer_dir), ours=False)
    calibrated = calibration.output("calibrated.yaml")
    if calibrated.exists():
        report.section("Calibrated case").pre(read_text(calibrated, "case", MAX_TABLE_BYTES))
    return report


def _result_section(overview: Section, summary: CalibrationSummary) -> None:
    """The answer: its message and warnings, and a table of β and the four frictions."""
    overview.text(summary.message)
    for warning in summary.warnings:
        overview.text(f"Warning: {warning}")
    overview.table(
        pairs(
            [
                ("status", summary.status),
                ("target β (°)", summary.target),
                ("tolerance (°)", summary.tolerance_deg),
                ("β (°)", summary.beta),
                ("β 95 % interval ± (°)", summary.beta_interval_deg),
                ("what the interval rests on", summary.beta_basis),
                ("β seed standard error (°)", summary.beta_stderr),
                ("β flank-fit error (°)", summary.beta_fit_error),
                ("β error E = √(seed² + fit²) (°)", summary.beta_error),
                ("seeds at the answer", summary.n_seeds),
                ("μs particle–particle", summary.mu_s_pp),
                ("μr particle–particle", summary.mu_r_pp),
                ("μs particle–wall", summary.mu_s_pw),
                ("μr particle–wall", summary.mu_r_pw),
                ("rolling-friction convention", summary.rolling_friction_convention),
                ("LIGGGHTS runs", summary.runs),
                ("rungs", summary.rungs),
                ("wall time (s)", summary.wall_time_s),
            ]
        )
    )


def study_report(folder: Path, where: _Relative, kind: str) -> Report:
    """The page of a fidelity study or a one-factor sweep (``kind``, as its record says)."""
    meta = read_study_record(folder / STUDY_NAME)
    liggghts = next(filter(None, map(liggghts_of, meta.run_dirs)), None)
    name = meta.case_name
    title = "Fidelity study" if kind == "fidelity" else "One-factor sweep"
    report = Report(f"{title} of {name}", subtitle(liggghts))
    table = report.section("Table")
    if kind == "fidelity" and meta.reference:
        ref = meta.reference
        table.text(
            f"Reference (most careful setting, {ref.n_seeds} seeds): β = "
            f"{cell(ref.beta_mean)} ± {cell(ref.beta_stderr)}° (seed scatter sd "
            f"{cell(ref.beta_sd)}°), {cell(ref.wall_time_s, '.0f')} s a run."
        )
    if meta.conclusion:
        table.text(meta.conclusion)
    table.table(read_table(folder / f"{kind}.csv"))
    caption = (
        "Error against wall time per knob (log axis), with the seed scatter and the "
        "thesis's ±5.16 % band."
        if kind == "fidelity"
        else "β against each varied key (mean ± standard error over seeds)."
    )
    report.section("Plot").image(folder / f"{kind}.png", caption)
    if meta.runs:
        runs = pd.DataFrame([r.model_dump() for r in meta.runs])
        runs["run_dir"] = [where(r) if isinstance(r, str) else r for r in runs["run_dir"]]
        report.section(f"Runs ({len(meta.runs)})").table(runs)
    if meta.case:
        report.section("Case").pre(yaml.safe_dump(meta.case, sort_keys=False, allow_unicode=True))
    return report
