"""`demcal calibrate`: a calibration directory around the friction ladder.

The folder (`demcal.calibrate.record.folder.CalibrationDir`) holds the journal, the
summary and the outputs (`demcal.calibrate.outputs.ladder_outputs`). Re-running the
same command resumes from the journal: finished runs are replayed, not repeated, so the
ladder takes the same path; ``fresh`` starts over.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from pathlib import Path
from typing import Any

from demcal.calibrate.checks.valley_checks import ValleyOutcome, run_valley, valley_budget
from demcal.calibrate.drivers.session import calibration_session
from demcal.calibrate.execution.evaluator import (
    BudgetExhausted,
    Evaluator,
    RunPoint,
    check_ranks,
    check_seeds,
)
from demcal.calibrate.execution.local_model import local_model
from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.request import CalibrationRequest, Progress, default_out_dir
from demcal.calibrate.joint.model import check_second
from demcal.calibrate.ladder.climb import Ladder
from demcal.calibrate.ladder.rungs import Outcome, Point, Proposer
from demcal.calibrate.outputs.ladder_outputs import CalibrationOutputs
from demcal.calibrate.record.folder import CalibrationDir
from demcal.calibrate.record.journal import (
    Journal,
    JournalHeader,
    ProposalEntry,
    RunRecord,
    StartEntry,
    run_betas_by_point,
)
from demcal.calibrate.record.journal_bounds import check_journal_values
from demcal.calibrate.record.samples import material_samples
from demcal.calibrate.record.summary import CalibrationSummary
from demcal.calibrate.surrogate.valley import crossing_prediction, guess_start
from demcal.case import Case
from demcal.core.errors import CaseError, UsageError
from demcal.core.output_paths import output_dir
from demcal.measure.measurement import reading_of
from demcal.measure.repose import reading_name
from demcal.physics.contact_mechanics import flank_fit_points
from demcal.run.profile import check_cores


def check_inputs(case: Case, out_dir: Path | None, runs_dir: Path, jobs: int) -> None:
    """What a calibration checks before it writes or runs anything (UsageError): its
    folder and the runs folder can be written, its seeds (retries included) stay in
    range, and a lone run spread over every job stays within the ranks a run may use.
    The command line calls it before a --target-from case runs too."""
    if not case.in_flow_box:
        raise CaseError(
            f"scene: demcal calibrate matches the flow box's β, and {case.name} names scene "
            f"{case.scene}; give a flow_box case (a shear cell runs with demcal run)"
        )
    if out_dir is not None:
        output_dir(out_dir)
    output_dir(runs_dir)
    check_seeds(case)
    check_ranks(jobs, case.mpi_ranks)


def calibrate(
    request: CalibrationRequest,
    on_progress: Progress | None = None,
    run_point: RunPoint | None = None,
) -> CalibrationSummary:
    """Run (or resume) a calibration; return the summary written to calibration.json.
    With a second target (``request.second``) μs and μr are both unknowns
    (`demcal.calibrate.joint.model`)."""
    friction = FrictionCase(request.case)
    out, header, entries = preflight(request, friction)
    done = CalibrationDir(out).finished(entries, request.settings_sha256())
    if done is not None:  # asked again as it finished: nothing is run or written
        if on_progress is not None:
            on_progress(
                f"{out}: finished already ({done.status}, {done.runs} runs); nothing was run or "
                "written (--fresh starts over; a larger --max-runs or another --tolerance "
                "goes on)"
            )
        return done
    if request.second is not None:
        from demcal.calibrate.drivers.joint import calibrate_joint

        return calibrate_joint(request, out, header, on_progress, run_point)
    settings = friction.base.calibration
    say = on_progress or (lambda _line: None)
    warnings = scene_warnings(friction.base, request.target)
    for warning in warnings:
        say(f"warning: {warning}")
    checks = valley_budget(settings) if settings.valley_checks else 0

    def opening(slots: int) -> str:
        return (
            f"calibrating {friction.base.name} to {request.target:g}° (reading "
            f"{reading_name(reading_of(friction.base))}) in {out}: the friction "
            f"ladder, {settings.replicates} seeds a rung ({settings.scout_seeds} to scout), "
            f"at most {settings.max_runs + checks} LIGGGHTS runs ({settings.max_runs} for "
            f"the answer, {checks} checking the valley), {slots} at a time, runs "
            f"in {request.runs_dir}"
        )

    with calibration_session(
        request,
        out,
        header,
        max_runs=settings.max_runs,
        budget=settings.max_runs + checks,
        opening=opening,
        on_progress=on_progress,
        run_point=run_point,
    ) as session:
        evaluator, cache = session.evaluator, session.cache
        shared = [r for path in request.shared_journals for r in Journal(path).runs()]
        ladder = _ladder(request, friction, evaluator, shared, cache, say)
        session.progress.follow(ladder)
        outcome = ladder.run()
        say(
            f"the valley: pairs predicted to give {request.target:g}°, up to "
            f"{settings.valley_checks} of them checked with real runs (and a probe)"
        )
        session.progress.valley_checks()
        # the runs made since `cache` was read are this calibration's, in its journal
        found = run_valley(friction, outcome, cache, evaluator, request.target, shared)
        if outcome.status == "jammed":  # a valley pair that flows, if a check found one
            outcome, found = prefer_flowing(ladder, outcome, found, say)
        written = CalibrationOutputs(session.folder, friction, request, evaluator, session.started)
        return written.write(outcome, warnings, found)


def preflight(
    request: CalibrationRequest, friction: FrictionCase | None = None
) -> tuple[Path, JournalHeader, list[Any]]:
    """Every check of a calibration before it writes, deletes or runs anything: its
    inputs (`_checked`) and its folder (`CalibrationDir.preflight`: outputs, lock,
    journal). The folder, the journal's header and the entries it resumes from."""
    friction = friction or FrictionCase(request.case)
    out = _checked(request, friction)
    header = _header(friction.base, request.target, request)
    folder = CalibrationDir(out)
    entries = folder.preflight(header, request.fresh)
    check_journal_values(entries, friction, folder.journal_path)
    for shared in request.shared_journals:
        check_journal_values(Journal(shared).read()[1], friction, shared)
    return out, header, entries


def prefer_flowing(
    ladder: Ladder, outcome: Outcome, found: ValleyOutcome, say: Progress
) -> tuple[Outcome, ValleyOutcome]:
    """In place of a jammed answer, the first valley pair its checks confirmed that flows
    in every run at the confirmation's seeds (`LadderEnds.adopt`); its row becomes the
    answer's. The jammed outcome and rows as they were when none does."""
    for row in found.rows:
        if row.role != "valley" or row.check != "confirmed":
            continue
        point = Point.of(row.mu_s_pp, row.mu_r_pp)
        say(f"the ladder's pair jams: confirming the valley's μs {point.mu_s:g}, μr {point.mu_r:g}")
        try:
            adopted, rung = ladder.adopt(point, outcome)
        except BudgetExhausted:
            break
        if adopted is None:  # it jams too, or left the tolerance: say so in the answer
            runs, failed = rung.stats.n + rung.stats.failed, rung.stats.failed
            outcome.message += (
                f"; the valley's μs {point.mu_s:g}, μr {point.mu_r:g}: β = "
                f"{rung.stats.beta:.1f}° over {rung.stats.n} seeds, {failed} of {runs} runs "
                "did not flow off"
            )
            say(f"it is no answer either: {failed} of {runs} runs there did not flow off")
            continue
        rows = [
            r.model_copy(update={"role": "answer" if r is row else "valley"}) for r in found.rows
        ]
        return adopted, dataclasses.replace(found, rows=rows)
    return outcome, found


def _checked(request: CalibrationRequest, friction: FrictionCase) -> Path:
    """The calibration folder, once every input is known good (nothing is written or
    run before): the target (and a second one), the folders, seeds, ranks and cores."""
    if not 0.0 < request.target < 90.0:
        raise UsageError(f"--target {request.target:g}: an angle of repose lies in (0, 90) degrees")
    if request.second is not None:
        check_second(friction.base, request.second)
    out = request.out_dir or default_out_dir(friction.base.name, request.target, request.second)
    check_inputs(friction.base, out, request.runs_dir, request.jobs)
    if request.executor == "local":
        check_cores(
            request.jobs * friction.base.mpi_ranks,
            request.oversubscribe,
            f"--jobs {request.jobs} × mpi_ranks {friction.base.mpi_ranks}",
        )
    return out


def _ladder(
    request: CalibrationRequest,
    friction: FrictionCase,
    evaluator: Evaluator,
    shared: list[RunRecord],
    cache: list[Any],
    say: Progress,
) -> Ladder:
    """The ladder from its kept (or surrogate-chosen) start, with the surrogate's
    proposals and the other targets' seed scatter."""
    start = _surrogate_start(friction, evaluator.journal, shared, cache, request.target, say)
    return Ladder(
        target=request.target,
        start=start,
        settings=friction.base.calibration,
        mu_r_bounds=friction.mu_r_bounds(),
        mu_r_first_step=friction.mu_r_first_step(),
        evaluate=evaluator,
        propose=_proposer(friction, evaluator, shared, cache, request.target),
        scatter_prior=run_betas_by_point(shared),
        local_model=local_model(friction, evaluator, shared, cache),
    )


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
    kept = journal.of_kind(StartEntry)
    if kept:
        return Point.of(kept[0].mu_s, kept[0].mu_r)
    if journal.runs() or not friction.base.calibration.surrogate:
        # a journal from before starts were kept began at the case; or the user asked so
        return friction.start
    samples = material_samples(friction, journal.runs() + shared, cache)
    bounds = friction.bounds
    guess = guess_start(samples, bounds.mu_s, bounds.mu_r, target, friction.start)
    point = friction.start if guess is None else Point.of(guess.mu_s, guess.mu_r)
    if guess is not None:
        say(
            f"the run cache knows this material ({len(samples)} runs): the ladder starts at "
            f"the surrogate's μs {point.mu_s:g}, μr {point.mu_r:g} "
            f"(predicted ± {guess.beta_sd:.1f}°)"
        )
    source = "case" if guess is None else "surrogate"
    journal.append(
        StartEntry.model_validate({"mu_s": point.mu_s, "mu_r": point.mu_r, "from": source})
    )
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
    kept = {(e.a, e.b): e.t for e in journal.of_kind(ProposalEntry)}

    def propose(a: Point, b: Point) -> float | None:
        key = (a.key(), b.key())
        if key not in kept:
            samples = material_samples(friction, journal.runs() + shared, cache)
            bounds = friction.bounds
            found = crossing_prediction(samples, bounds.mu_s, bounds.mu_r, target, a, b)
            kept[key] = None if found is None else found[0]
            journal.append(ProposalEntry(a=key[0], b=key[1], t=kept[key]))
        return kept[key]

    return propose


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


def _header(case: Case, target: float, request: CalibrationRequest | None = None) -> JournalHeader:
    # The ladder settings (budget, replicates, tolerance) may change between calls:
    # every journaled run stays a valid measurement of its point and seed.
    scene = case.model_dump(mode="json", exclude={"calibration"})
    text = json.dumps(scene, sort_keys=True, default=str)
    second = request.second if request is not None else None
    return JournalHeader(
        case_sha256=hashlib.sha256(text.encode()).hexdigest(),
        target=target,
        second=f"{second.observable} {second.value:g}" if second is not None else None,
    )
