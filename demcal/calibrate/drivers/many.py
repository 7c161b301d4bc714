"""Several targets for one material in one calibration folder (``--target 35,42,48.4``):
a sub-folder per target, the targets run one after the other through one run cache,
each sharing the runs of the ones before it with its surrogate
(`demcal.calibrate.surrogate.valley`), and a row per target in ``targets.csv`` and
``report.md``."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd

from demcal.calibrate.drivers.calibration import CalibrationRequest, Progress, calibrate, preflight
from demcal.calibrate.execution.evaluator import RunPoint
from demcal.calibrate.inputs.targets import multi_target_dir
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.calibrate.record.targets_summary import (
    TARGETS_KIND,
    TARGETS_SCHEMA_VERSION,
    TargetsSummary,
)
from demcal.core.atomic import write_text_atomic
from demcal.core.formatting import cell
from demcal.core.output_paths import output_folder_files
from demcal.core.record_file import write_record
from demcal.core.text import escaped

COLUMNS = [
    "target",
    "status",
    "beta",
    "beta_error",
    "beta_interval_deg",
    "beta_basis",
    "n_seeds",
    "mu_s_pp",
    "mu_r_pp",
    "mu_s_pw",
    "mu_r_pw",
    "runs",
    "ladder_runs",
    "valley_runs",
    "wall_time_s",
    "bound",
    "directory",
]


TARGETS_CSV, TARGETS_JSON, TARGETS_REPORT = "targets.csv", "targets.json", "report.md"
TOTAL_FILES = (TARGETS_CSV, TARGETS_JSON, TARGETS_REPORT)


def target_dir(out: Path, target: float) -> Path:
    return out / f"target_{target:g}deg"


def calibrate_targets(
    request: CalibrationRequest,
    targets: list[float],
    on_progress: Progress | None = None,
    run_point: RunPoint | None = None,
) -> TargetsSummary:
    """Calibrate ``request.case`` to each target in turn; the folder's summary."""
    out = request.out_dir or multi_target_dir(request.case.name, targets)
    # every target's folder, lock and journal, and this folder's own files, are checked
    # before the first target runs
    output_folder_files(out, TOTAL_FILES, "calibration file")
    asked = [dataclasses.replace(request, target=t, out_dir=target_dir(out, t)) for t in targets]
    for each in asked:
        preflight(each)
    answers: list[CalibrationSummary] = []
    journals: list[Path] = []
    for each in asked:
        sub = each.out_dir
        assert sub is not None
        answers.append(
            calibrate(
                dataclasses.replace(each, shared_journals=tuple(journals)), on_progress, run_point
            )
        )
        journals.append(CalibrationDir(sub).journal_path)
    table = pd.DataFrame([a.stored() for a in answers], columns=COLUMNS)
    write_text_atomic(out / TARGETS_CSV, table.to_csv(index=False, float_format="%.6g"))
    total = TargetsSummary(
        case=request.case.name,
        targets=targets,
        target_source=request.target_source,
        runs=sum(a.runs for a in answers),
        wall_time_s=sum(a.wall_time_s for a in answers),
        directory=str(out),
        answers=answers,
    )
    write_record(out / TARGETS_JSON, TARGETS_KIND, TARGETS_SCHEMA_VERSION, total)
    write_text_atomic(out / TARGETS_REPORT, _report(total))
    return total


def _report(total: TargetsSummary) -> str:
    lines = [
        f"# Calibration of {total.case} to {', '.join(f'{t:g}°' for t in total.targets)}",
        "",
        f"One run cache and one surrogate for all targets: {total.runs} LIGGGHTS runs "
        f"together, {total.wall_time_s / 60:.1f} min. Each target's folder holds its "
        "ladder, valley and material card.",
        "",
        "| target (°) | status | β (°) | E | n | μs_pp | μr_pp | μs_pw | μr_pw | runs (answer + "
        "valley) | bound |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in total.answers:
        lines.append(
            f"| [{r.target:g}]({Path(r.directory).name}/report.md) | {r.status} | "
            f"{cell(r.beta)} | {cell(r.beta_error)} | {r.n_seeds} | "
            f"{r.mu_s_pp:g} | {r.mu_r_pp:g} | {r.mu_s_pw:g} | {r.mu_r_pw:g} | "
            f"{r.runs} ({r.ladder_runs} + {r.valley_runs}) | {r.bound or '—'} |"
        )
    return "\n".join(escaped(line) for line in lines) + "\n"  # a folder name adds no line
