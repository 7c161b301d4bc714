"""`demcal calibrate`: a calibration directory around the friction ladder.

The directory holds ``journal.jsonl`` (one line per finished run), ``ladder.csv``,
``calibrated.yaml`` (a case with the result, ready for ``demcal run``), ``report.md``
with ``ladder.png``, and ``result.json``. Re-running the same command resumes from
the journal: finished runs are replayed, not repeated, so the ladder takes the same
path; ``fresh`` starts over.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from demcal.calibrate.evaluate import Evaluator, FrictionCase, RunPoint
from demcal.calibrate.journal import Journal, RunRecord, betas_by_pair
from demcal.calibrate.ladder import Ladder
from demcal.calibrate.ladder_report import (
    calibration_markdown,
    ladder_table,
    plot_ladder,
    write_ladder_csv,
)
from demcal.calibrate.material_card import write_material_card
from demcal.calibrate.rungs import Outcome, Point, Proposer, Rung
from demcal.calibrate.valley import crossing, guess_start
from demcal.calibrate.valley_report import (
    ValleyOutcome,
    material_samples,
    plot_valley,
    row_record,
    run_valley,
    write_valley_csv,
)
from demcal.case import Case
from demcal.core.atomic import write_json_atomic, write_text_atomic
from demcal.core.errors import SetupError, UsageError
from demcal.core.locks import folder_lock
from demcal.core.text import comment_lines
from demcal.measure.uncertainty import beta_error
from demcal.physics.contact_mechanics import flank_fit_points
from demcal.run.executor import ExecutorKind, make_executor
from demcal.run.profile import check_cores
from demcal.run.rundir import finished_runs

JOURNAL = "journal.jsonl"
OUTPUTS = ("ladder.csv", "calibrated.yaml", "report.md", "ladder.png", "result.json",
           "valley.csv", "valley.png", "material.json", "material.liggghts")  # fmt: skip


@dataclass(frozen=True)
class CalibrationRequest:
    """What the user asked for (CLI options override the case's ``calibration`` section)."""

    case: Case
    target: float
    source: str = "case"  # where the case came from, for the outputs' comments
    out_dir: Path | None = None
    runs_dir: Path = Path("runs")
    jobs: int = 1
    fresh: bool = False
    oversubscribe: bool = False
    executor: ExecutorKind = "local"
    scheduler: str | None = None
    # where the target came from (`demcal.calibrate.targets`), and the journals of the other
    # targets of the same material (`demcal.calibrate.many`), whose runs the surrogate
    # shares
    target_source: str = "given"
    shared_journals: tuple[Path, ...] = ()
    pictures: bool = True  # ladder.png and valley.png (tests of the logic go without)


Progress = Callable[[str], None]


def default_out_dir(name: str, target: float) -> Path:
    return Path("calibrations") / f"{name}_{target:g}deg"


def calibrate(
    request: CalibrationRequest,
    on_progress: Progress | None = None,
    run_point: RunPoint | None = None,
) -> dict[str, Any]:
    """Run (or resume) a calibration; return the summary written to result.json."""
    started = time.monotonic()
    friction = FrictionCase(request.case)
    settings = friction.base.calibration
    if not 0.0 < request.target < 90.0:
        raise UsageError(f"--target {request.target:g}: an angle of repose lies in (0, 90) degrees")
    if request.executor == "local":
        check_cores(
            request.jobs * friction.base.mpi_ranks,
            request.oversubscribe,
            f"--jobs {request.jobs} × mpi_ranks {friction.base.mpi_ranks}",
        )
    warnings = scene_warnings(friction.base, request.target)
    for warning in warnings:
        if on_progress is not None:
            on_progress(f"warning: {warning}")
    out = request.out_dir or default_out_dir(friction.base.name, request.target)
    say = on_progress or (lambda _line: None)
    # the executor is checked (and a Dask scheduler reached) before anything is written
    with make_executor(
        request.executor, request.runs_dir, request.jobs, request.scheduler, run_point
    ) as executor:
        Journal(out / JOURNAL).read()  # a journal demcal cannot read is refused first
        _make_folder(out)
        with folder_lock(out, 0.0, "another demcal is running this calibration; wait for it"):
            journal = _open_journal(out, friction.base, request)
            say(
                f"calibrating {friction.base.name} to {request.target:g}° in {out}: the friction "
                f"ladder, {settings.replicates} seeds a rung ({settings.scout_seeds} to scout), "
                f"at most {settings.max_runs} LIGGGHTS runs, {executor.slots} at a time, runs "
                f"in {request.runs_dir}"
            )
            ladder: Ladder | None = None

            def rung() -> int:  # runs start inside ladder.run(), after it exists
                return (len(ladder.rungs) if ladder is not None else 0) + 1

            def report_start(point: Point, seed: int, executed: int) -> None:
                say(
                    f"rung {rung()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed {seed}: "
                    f"started · runs {executed}/{settings.max_runs}"
                )

            def report_run(point: Point, record: RunRecord, executed: int) -> None:
                shown = f"{record.beta:.2f}°" if record.beta is not None else record.status
                wall = "cached" if record.cached else f"{record.simulated_wall_s:.0f} s"
                say(
                    f"rung {rung()}: μs {point.mu_s:g}, μr {point.mu_r:g}, seed "
                    f"{record.seed}: {shown} ({wall}) · runs {executed}/{settings.max_runs}"
                )

            def report_wait(in_flight: int) -> None:
                say(
                    f"rung {rung()}: {in_flight} run(s) in flight · "
                    f"{time.monotonic() - started:.0f} s elapsed"
                )

            evaluator = Evaluator(
                friction, executor, journal, max_runs=settings.max_runs, on_run=report_run,
                on_start=report_start, on_wait=report_wait,
            )  # fmt: skip
            cache = finished_runs(request.runs_dir)
            shared = [r for path in request.shared_journals for r in Journal(path).runs()]
            start = _surrogate_start(friction, journal, shared, cache, request.target, say)
            ladder = Ladder(
                target=request.target,
                start=start,
                settings=settings,
                mu_r_bounds=friction.mu_r_bounds(),
                mu_r_first_step=friction.mu_r_first_step(),
                evaluate=evaluator,
                propose=_proposer(friction, evaluator, shared, cache, request.target),
                scatter_prior={Point.of(*pair): betas
                               for pair, betas in betas_by_pair(shared).items()},
            )  # fmt: skip
            outcome = ladder.run()
            say(
                f"the valley: pairs predicted to give {request.target:g}°, "
                f"up to {settings.valley_checks} of them run for real"
            )
            # the runs made since `cache` was read are this calibration's, in its journal
            found = run_valley(friction, outcome, cache, evaluator, request.target,
                               shared)  # fmt: skip
            return _write_outputs(out, friction, outcome, request, evaluator, started, warnings,
                                  found)  # fmt: skip


def _surrogate_start(
    friction: FrictionCase,
    journal: Journal,
    shared: list[RunRecord],
    cache: list[Any],
    target: float,
    say: Progress,
) -> Point:
    """The ladder's first point: the case's own pair, or, once the run cache knows the
    material around the target, the surrogate's valley point nearest the case's μs. It
    is chosen once and kept in the journal, so a resumed calibration starts where the
    first call did."""
    records = journal.read()[1]
    kept = [r for r in records if r.get("kind") == "start"]
    if kept:
        return Point.of(float(kept[0]["mu_s"]), float(kept[0]["mu_r"]))
    if any(r.get("kind") == "run" for r in records) or not friction.base.calibration.surrogate:
        # a journal from before starts were kept began at the case; or the user asked so
        return friction.start
    s = friction.base.calibration
    samples = material_samples(friction, journal.runs() + shared, cache)
    guess = guess_start(samples, (s.mu_s_min, s.mu_s_max), friction.mu_r_bounds(), target,
                        friction.start)  # fmt: skip
    point = friction.start if guess is None else Point.of(guess.mu_s, guess.mu_r)
    if guess is not None:
        say(f"the run cache knows this material ({len(samples)} runs): the ladder starts at "
            f"the surrogate's μs {point.mu_s:g}, μr {point.mu_r:g} "
            f"(predicted ± {guess.beta_sd:.1f}°)")  # fmt: skip
    journal.append({"kind": "start", "mu_s": point.mu_s, "mu_r": point.mu_r,
                    "from": "case" if guess is None else "surrogate"})  # fmt: skip
    return point


def _proposer(
    friction: FrictionCase,
    evaluator: Evaluator,
    shared: list[RunRecord],
    cache: list[Any],
    target: float,
) -> Proposer | None:
    """The surrogate's proposals for the ladder's moves, fitted afresh to the
    calibration's runs so far (its journal), the other targets' and the cache's. Each
    is kept in the journal, so a resumed calibration, whose surrogate would also see
    later runs, takes the same path and repeats no run."""
    s = friction.base.calibration
    if not s.surrogate:
        return None
    journal = evaluator.journal
    kept = {(e["a"], e["b"]): e["t"] for e in journal.read()[1] if e.get("kind") == "proposal"}

    def propose(a: Point, b: Point) -> float | None:
        key = (a.key(), b.key())
        if key not in kept:
            samples = material_samples(friction, journal.runs() + shared, cache)
            bounds = (s.mu_s_min, s.mu_s_max)
            kept[key] = crossing(samples, bounds, friction.mu_r_bounds(), target, a, b)
            journal.append({"kind": "proposal", "a": key[0], "b": key[1], "t": kept[key]})
        return kept[key]

    return propose


def _make_folder(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SetupError(
            f"{out}: cannot create the calibration directory ({err.strerror})"
        ) from None


def _open_journal(out: Path, case: Case, request: CalibrationRequest) -> Journal:
    """The folder's journal, started or resumed; another calibration's is refused."""
    journal = Journal(out / JOURNAL)
    if request.fresh:
        (out / JOURNAL).unlink(missing_ok=True)
        for name in OUTPUTS:
            (out / name).unlink(missing_ok=True)
    header = _header(case, request.target)
    old, _ = journal.read()
    if old is None:
        journal.append(header)
    elif old.get("case_sha256") != header["case_sha256"] or old.get("target") != request.target:
        raise UsageError(
            f"{out / JOURNAL} belongs to another calibration (target {old.get('target')}°, "
            "or another case); pass --fresh to start over or choose another --out"
        )
    return journal


# Fewer expected points per flank than this and the fit's slope rests on a handful of
# bins (the measurement refuses fewer than repose.MIN_FLANK_POINTS).
MIN_EXPECTED_FLANK_POINTS = 8.0


def scene_warnings(case: Case, target: float) -> list[str]:
    """What in the scene stands between the case and the target angle: flanks too
    short to fit (`demcal.physics.contact_mechanics.flank_fit_points`)."""
    g, d, m = case.geometry, case.particles.diameter_m, case.measure
    band = m.band[1] - m.band[0]
    points = flank_fit_points(
        g.bed_height_d * d, g.plate_width_d * d, target, band, m.bin_width_d * d
    )
    if points >= MIN_EXPECTED_FLANK_POINTS:
        return []
    slope = math.tan(math.radians(target))
    needed = math.ceil(MIN_EXPECTED_FLANK_POINTS * m.bin_width_d * slope / band)
    if needed > slope * g.plate_width_d / 2:  # even a heap across the plate is too short
        remedy = "Lower measure.bin_width_d or widen geometry.plate_width_d"
    else:
        remedy = (
            f"Raise geometry.bed_height_d to at least {needed} d, "
            "with particles.count in proportion"
        )
    return [
        f"at the target {target:g}° a flank offers the fit only about {points:.0f} profile "
        f"points (fewer than {MIN_EXPECTED_FLANK_POINTS:g}): a heap stands at most as high as "
        f"the {g.bed_height_d:g} d bed, so steep flanks are short. {remedy}."
    ]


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


def _header(case: Case, target: float) -> dict[str, Any]:
    # The ladder settings (budget, replicates, tolerance) may change between calls:
    # every journaled run stays a valid measurement of its point and seed.
    scene = case.model_dump(mode="json", exclude={"calibration"})
    text = json.dumps(scene, sort_keys=True, default=str)
    return {
        "kind": "header",
        "case_sha256": hashlib.sha256(text.encode()).hexdigest(),
        "target": target,
    }


def _write_outputs(
    out: Path,
    friction: FrictionCase,
    outcome: Outcome,
    request: CalibrationRequest,
    evaluator: Evaluator,
    started: float,
    warnings: list[str],
    found: ValleyOutcome,
) -> dict[str, Any]:
    table = ladder_table(outcome.rungs, friction.wall_values)
    write_ladder_csv(out / "ladder.csv", table)
    best = outcome.best
    warnings = warnings + result_warnings(best)
    point = best.stats.point if best else friction.start
    mu_s_pw, mu_r_pw = friction.wall_values(point)
    calibrated = out / "calibrated.yaml"
    # what differs from the reference scene, as a case file holds it
    data = friction.case_at(point).model_dump(mode="json", exclude_defaults=True)
    comment = comment_lines(  # each value escaped onto its own comment line
        [
            f"demcal calibrate {request.source} --target {request.target:g}: {outcome.status}",
            f"target from: {request.target_source}",
            outcome.message,
        ]
    )
    write_text_atomic(
        calibrated, comment + yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    )
    error = (best.stats.error if best else beta_error([])).columns(mean_key="beta")
    error.pop("beta_sd")
    summary = {
        "status": outcome.status,
        "message": outcome.message,
        "case": friction.base.name,
        "target": request.target,
        "target_source": request.target_source,
        "tolerance_deg": outcome.tolerance_deg if math.isfinite(outcome.tolerance_deg) else None,
        **{key: None if math.isnan(value) else value for key, value in error.items()},
        "mu_s_pp": point.mu_s,
        "mu_r_pp": point.mu_r,
        "mu_s_pw": mu_s_pw,
        "mu_r_pw": mu_r_pw,
        "rolling_friction_convention": friction.base.material.rolling_friction.convention,
        "runs": evaluator.executed,
        "ladder_runs": evaluator.executed - found.runs,
        "valley_runs": found.runs,
        "runs_this_session": evaluator.executed_now,
        "rungs": len(outcome.rungs),
        "wall_time_s": time.monotonic() - started,
        "calibrated_case": str(calibrated),
        "directory": str(out),
        "warnings": warnings,
        "bound": outcome.bound,
    }
    tolerance = outcome.tolerance_deg
    if not math.isfinite(tolerance):
        tolerance = friction.base.calibration.tolerance_deg
    if len(table) and request.pictures:
        plot_ladder(out / "ladder.png", table, request.target, tolerance)
    summary["valley"] = [row_record(row) for row in found.rows]
    write_text_atomic(
        out / "report.md", calibration_markdown(summary, table, outcome, "ladder.png")
    )
    write_valley_csv(out / "valley.csv", found.rows)
    if request.pictures:
        plot_valley(out / "valley.png", found.surrogate, found.samples, found.rows, request.target)
    answer = [r for r in evaluator.journal.runs() if r.point == point.key()]
    write_material_card(out, friction.case_at(point), summary, answer, str(calibrated))
    write_json_atomic(out / "result.json", summary)
    return summary
