"""`demcal study sensitivity`'s folder and docs/two_observables.md: the grid study run
through the run cache, its table, picture and page of verdicts
(`demcal.studies.sensitivity.study` measures)."""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from demcal.calibrate.surrogate.identifiability import Precision
from demcal.core.atomic import write_text_atomic, write_through_temporary
from demcal.core.folders import make_folder
from demcal.core.formatting import cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.output_paths import output_folder_files
from demcal.run.executor import RunFunction, make_executor
from demcal.studies.record import STUDY_NAME
from demcal.studies.sensitivity.checks import same_run_correlation, scatter, secants
from demcal.studies.sensitivity.study import (
    OBSERVED,
    PAIRS,
    Sensitivity,
    judge,
    plot_iso_lines,
    sensitivity,
)
from demcal.studies.study import StudyRequest, StudyRuns, write_study_record

SPEC = {
    "beta": ".2f",
    "bed_bulk_density_kg_m3": ".1f",
    "retained_fraction": ".4f",
    "drain_time_20_80_s": ".3f",
    "shear_friction": ".3f",
}


def _mean_se(study: Sensitivity, name: str, pair: tuple[float, float]) -> str:
    mean, se, _ = study.observables[name].means[pair]
    return f"{cell(mean, SPEC[name])} ± {cell(se, SPEC[name])}"


def precision_words(study: Sensitivity) -> str:
    """The precision a pin needs, as the page says it."""
    if study.precision is None:
        return "an eighth of the grid's range (the default of `--precision`)"
    return f"± {study.precision[0]:g} in μs and ± {study.precision[1]:g} in μr (`--precision`)"


def checked_lines(study: Sensitivity, at: tuple[float, float]) -> list[str]:
    """The page's 'What the verdicts rest on': per-pair scatter, same-run correlations and
    the surrogate's slopes against the grid's secants (`demcal.studies.sensitivity.checks`)."""
    obs = study.observables
    lines = [
        "## What the verdicts rest on",
        "",
        "The verdicts below know each observable to its pooled seed sd. Measured pair by "
        "pair, the sample sd of each pair's runs over the pooled one:",
        "",
        "| observable | pooled sd | per-pair sd / pooled: min | median | max | pairs |",
        "|---|---|---|---|---|---|",
    ]
    for name, o in obs.items():
        ratios = scatter(o).ratios
        if len(ratios) == 0:
            continue
        lines.append(
            f"| {OBSERVED[name]} | {cell(o.seed_sd, SPEC[name])} | {np.min(ratios):.2f} | "
            f"{np.median(ratios):.2f} | {np.max(ratios):.2f} | {len(ratios)} |"
        )
    lines += [
        "",
        "Two observables of the same run may err together; their correlation, measured "
        "over every run's deviation from its pair's mean (Pearson's r), where the verdicts "
        "take it as zero (the shear cell's μ_eff comes from runs of its own: uncorrelated "
        "with the flow box's numbers by construction):",
        "",
        "| observables | r | runs |",
        "|---|---|---|",
    ]
    for a, b in (p for p in PAIRS if p[0] in obs and p[1] in obs):
        r, n = same_run_correlation(obs[a], obs[b])
        if n:
            lines.append(f"| {OBSERVED[a]} with {OBSERVED[b]} | {cell(r, '.2f')} | {n} |")
    lines += [
        "",
        f"The surrogate's slopes at the case's pair (μs {at[0]:g}, μr {at[1]:g}) against "
        "the grid's own secants between the neighbouring pairs (a surrogate that bends "
        "between grid nodes shows here):",
        "",
        "| observable | ∂/∂μs surrogate | grid secant | ∂/∂μr surrogate | grid secant |",
        "|---|---|---|---|---|",
    ]
    for name, o in obs.items():
        if at not in o.means:
            continue
        (ds, dr), (gs, gr) = secants(o, at)
        lines.append(
            f"| {OBSERVED[name]} | {ds:.4g} | {cell(gs, '.4g')} | {dr:.4g} | {cell(gr, '.4g')} |"
        )
    return [*lines, ""]


def report_lines(
    study: Sensitivity, command: str, at: tuple[float, float], wall_min: float
) -> list[str]:
    """The page, line by line; ``at`` is the case's own pair (the verdict's centre)."""
    obs = study.observables
    pairs = list(next(iter(obs.values())).means)
    lines = [
        "# One experiment, two numbers: does the flow box pin μs and μr?",
        "",
        f"Written by `{command}` ({study.runs} runs through the run cache; this call took "
        f"{wall_min:.1f} min on 2 cores). One angle fixes a line in the (μs, μr) plane; "
        "the same run also gives the settled bed's bulk density (before the gates open) "
        "and the mass left on the plate (`demcal.measure.bed`). This page asks, with "
        f"numbers, whether either pins the pair on `{study.case.name}`, in the plane its "
        f"calibration moves in (wall rule `{study.case.calibration.wall_rule}`: the wall values "
        "follow the pair as `demcal calibrate` moves them; μr in the case's convention)."
        + (
            " Each pair also ran in the shear cell ([The shear cell](shear_cell.md): the "
            "same material with `scene: shear_cell`), whose μ_eff is a second test's "
            "observable: the runs are its own, at the same seeds."
            if "shear_friction" in obs
            else ""
        ),
        "",
        "## The grid",
        "",
        "Mean ± standard error over seeds at each pair (β in the case's reading, "
        f"{study.case.measure.method}).",
        "",
        "| μs_pp | μr_pp | " + " | ".join(OBSERVED[n] for n in obs) + " | seeds |",
        "|---|---|" + "---|" * len(obs) + "---|",
    ]
    for pair in pairs:
        shown = " | ".join(_mean_se(study, name, pair) for name in obs)
        lines.append(f"| {pair[0]:g} | {pair[1]:g} | {shown} | {obs['beta'].means[pair][2]} |")
    lines += [
        "",
        "One run's seed scatter (pooled sd over the grid): "
        + ", ".join(f"{OBSERVED[n]} {cell(o.seed_sd, SPEC[n])}" for n, o in obs.items())
        + ".",
        "",
        *checked_lines(study, at),
        "## Slopes at the case's pair",
        "",
        f"At μs_pp = {at[0]:g}, μr_pp = {at[1]:g}, from each observable's surrogate (the "
        "calibration's: a plane and a Gaussian process over the grid's means). Over the "
        "bound ranges (Δμs, Δμr of the grid) the change is the slope times the range; set "
        "against one run's seed sd.",
        "",
        "| observable | ∂/∂μs | ∂/∂μr | change over the grid's μs range / seed sd "
        "| over its μr range / seed sd |",
        "|---|---|---|---|---|",
    ]
    (s0, s1), (r0, r1) = obs["beta"].surrogate.mu_s_bounds, obs["beta"].surrogate.mu_r_bounds
    for name, o in obs.items():
        g = o.gradient(*at)
        sd = o.seed_sd if o.seed_sd > 0 else math.nan  # no scatter: no ratio to show
        lines.append(
            f"| {OBSERVED[name]} | {g[0]:.4g} | {g[1]:.4g} | "
            f"{cell(abs(g[0]) * (s1 - s0) / sd, '.1f')} | "
            f"{cell(abs(g[1]) * (r1 - r0) / sd, '.1f')} |"
        )
    lines += [
        "",
        "## Do two observables separate μs from μr?",
        "",
        "At every grid pair: the angle between the two observables' iso-lines (0°: "
        "parallel, they fix the same line; 90°: square), and the 95 % region of pairs "
        "consistent with both when each is known to its seed sd over √5 (the 5 seeds a "
        "calibration's answer carries), as half-widths along μs and μr, in axes "
        "normalised by the grid's range (an angle in raw units would change with μr's "
        "unit). A pair is pinned when both half-widths are under "
        + precision_words(study)
        + " (`demcal.calibrate.surrogate.identifiability.pins_the_pair`).",
        "",
        "![iso-lines of β and of the settled bed's bulk density](two_observables.png)",
        "",
    ]
    for a, b in (p for p in PAIRS if p[0] in obs and p[1] in obs):
        verdicts = [v for v in study.verdicts if v.names == (a, b)]
        lines += [
            f"### {OBSERVED[a]} with {OBSERVED[b]}",
            "",
            "| μs_pp | μr_pp | iso-line angle (°) | ± μs (95 %) | ± μr (95 %) | pinned |",
            "|---|---|---|---|---|---|",
        ]
        for v in verdicts:
            r = v.region
            lines.append(
                f"| {v.mu_s:g} | {v.mu_r:g} | {cell(v.angle_deg, '.1f')} | "
                f"{cell(r.half_width_mu_s if r else math.nan, '.3f')} | "
                f"{cell(r.half_width_mu_r if r else math.nan, '.3f')} | "
                f"{'yes' if v.pins else 'no'} |"
            )
        pinned = sum(v.pins for v in verdicts)
        angles = np.array([v.angle_deg for v in verdicts], dtype=float)
        angles = angles[np.isfinite(angles)] if np.isfinite(angles).any() else np.full(1, math.nan)
        own = judge(obs[a], obs[b], *at, study.precision)
        lines += [
            "",
            f"Pinned at {pinned} of {len(verdicts)} grid pairs; iso-line angle median "
            f"{cell(float(np.median(angles)), '.1f')}° (range "
            f"{cell(float(np.min(angles)), '.1f')}–{cell(float(np.max(angles)), '.1f')}°). "
            f"At the case's pair: {cell(own.angle_deg, '.1f')}°, "
            + (
                f"± {own.region.half_width_mu_s:.3f} in μs and ± {own.region.half_width_mu_r:.3f} "
                f"in μr: {'pinned' if own.pins else 'not pinned'}."
                if own.region is not None
                else "parallel: not pinned."
            ),
            "",
        ]
    return lines


# Below this line a page keeps what was written there by hand (a calibration, a
# benchmark): the study rewrites only what is above it.
KEPT_MARKER = "<!-- not written by demcal study sensitivity: kept as it is -->"


def kept_tail(page: Path) -> str:
    """The part of an existing page from KEPT_MARKER on ('' when there is none)."""
    if not page.is_file():
        return ""
    text = read_text(page, "page", MAX_TABLE_BYTES)
    at = text.find(KEPT_MARKER)
    return "" if at < 0 else "\n" + text[at:]


@dataclass(frozen=True, kw_only=True)
class SensitivityRequest(StudyRequest):
    """What `demcal study sensitivity` was asked for: the grid, and a docs folder that
    gets the page too."""

    mu_s: tuple[float, ...]
    mu_r: tuple[float, ...]
    docs: Path | None = None
    shear: bool = False  # each pair in the shear cell too
    precision: Precision | None = None  # the half-widths a pin needs (None: the default)


SENSITIVITY_CSV, ISO_LINES_PNG, PAGE_NAME = (
    "sensitivity.csv",
    "two_observables.png",
    "two_observables.md",
)
PAGE_FILES = (SENSITIVITY_CSV, ISO_LINES_PNG, PAGE_NAME)


def run_sensitivity(
    request: SensitivityRequest,
    on_progress: Callable[[str], None] | None = None,
    run_point: RunFunction | None = None,
) -> Path:
    """The grid study into its folder (sensitivity.csv, two_observables.png and .md,
    study.json), and into DOCS when asked; the page's path. ``run_point`` replaces
    LIGGGHTS, as for every study (the page's own tests)."""

    started = time.monotonic()
    out_dir = request.folder("sensitivity")
    # every file is checked before the first run
    output_folder_files(out_dir, (*PAGE_FILES, STUDY_NAME), "study file")
    if request.docs is not None:
        output_folder_files(request.docs, PAGE_FILES, "study file")
    runs = StudyRuns(on_progress)
    with make_executor(
        request.executor, request.runs_dir, request.jobs, request.scheduler, run_point
    ) as executor:
        study = sensitivity(
            request.case,
            list(request.mu_s),
            list(request.mu_r),
            request.seeds,
            executor,
            runs,
            shear=request.shear,
            precision=request.precision,
        )
    at = (request.case.material.static_friction.pp, request.case.material.rolling_friction.pp)
    command = (
        f"demcal study sensitivity {request.case.name} --mu-s "
        + ",".join(f"{v:g}" for v in request.mu_s)
        + " --mu-r "
        + ",".join(f"{v:g}" for v in request.mu_r)
        + f" --seeds {request.seeds}"
        + (" --shear" if request.shear else "")
        + (
            f" --precision mu_s={request.precision[0]:g},mu_r={request.precision[1]:g}"
            if request.precision
            else ""
        )
    )
    # made once, written into the study folder and, when asked, the docs
    table = study.table().to_csv(index=False)
    text = "\n".join(report_lines(study, command, at, (time.monotonic() - started) / 60)) + "\n"
    make_folder(out_dir, "study folder")
    write_study_record(out_dir, "sensitivity", request.case, runs.rows)
    picture = plot_iso_lines(study, out_dir / ISO_LINES_PNG, at)
    page = out_dir / PAGE_NAME
    for folder in (out_dir, request.docs):
        if folder is None:
            continue
        make_folder(folder, "docs folder")
        write_text_atomic(folder / SENSITIVITY_CSV, table)
        if folder != out_dir:
            write_through_temporary(  # never through a link planted at the name
                folder / ISO_LINES_PNG, lambda tmp: shutil.copyfile(picture, tmp)
            )
        page = folder / PAGE_NAME
        write_text_atomic(page, text + kept_tail(page))
    return page
