"""A cached run as its caller reads it: which stored results answer a case, and how.

A run directory is named by its deck, so two cases that render the same deck (another
reading, a rolling-friction convention that gives the same coefficients) share it; the
stored result then carries the caller's case, and an ``ok`` heap is read again in the
caller's reading. A failure is reused only when its run went to its end (the same deck
and seed fail the same way) and it was judged as the caller would judge it.
"""

from __future__ import annotations

from demcal.case import Case
from demcal.core.errors import DumpError, MeasureError
from demcal.measure.measurement import Measurement, measure_dump, reading_of
from demcal.measure.repose import ANGLE_KEYS, MEASURE_VERSION
from demcal.run.drain import flow_from_log
from demcal.run.result import RollingFrictionValues, RunResult
from demcal.run.rundir import RunDir
from demcal.scene.contact import Contact
from demcal.scene.plan import Scene


def measured_fields(measured: Measurement) -> dict[str, object]:
    heap = measured.heap
    return {
        **{key: getattr(heap, key) for key in ANGLE_KEYS},
        "beta_fit_stderr": heap.beta_fit_stderr,
        "heap": heap,
        "readings": measured.readings,
        "bed": measured.bed,
    }


def rolling_values(case: Case, contact: Contact) -> RollingFrictionValues:
    """Rolling friction as the case gives it (convention, model) and as the deck holds it."""
    rf = case.material.rolling_friction
    return RollingFrictionValues(
        convention=rf.convention,
        pp=rf.pp,
        pw=rf.pw,
        liggghts_pp=contact.rolling_pp,
        liggghts_pw=contact.rolling_pw,
        model=rf.model,
    )


def reusable_for(result: RunResult, case: Case) -> bool:
    """Whether a cached result answers ``case``: an ``ok`` run always (read again in the
    caller's reading if need be); a failure of a run that went to its end only when it
    was judged as ``case`` would judge it (the same reading and measurement rules), for
    a heap that one reading cannot fit another may."""
    if result.ok:
        return True
    same_rules = result.measure_version == MEASURE_VERSION
    return result.reproducible and same_rules and reading_of(result.case) == reading_of(case)


def as_read_by(result: RunResult, case: Case, scene: Scene) -> RunResult:
    """A cached result as ``case`` reads and describes it. A run directory is shared by
    every case with the same deck (a convention that gives the same coefficients, another
    reading), so the result carries the caller's case and rolling-friction values; when
    the stored reading is another one, or was made by older measurement rules
    (MEASURE_VERSION), an ok run's final state is measured again (nothing is written;
    the stored result stays as its run made it). A failure is reused only as it was
    judged (`reusable_for`)."""
    own: dict[str, object] = {"case": case, "rolling_friction": rolling_values(case, scene.contact)}
    if result.flow is None:  # measured before the drain was read: its log still says it
        own["flow"] = flow_from_log(RunDir(result.path).log_path, scene)
    if not result.ok or (
        result.reading == reading_of(case) and result.measure_version == MEASURE_VERSION
    ):
        return result.model_copy(update=own)
    update: dict[str, object] = {
        **own,
        "remeasured": True,
        "measure_version": MEASURE_VERSION,
    }
    try:
        folder = RunDir(result.path)
        measured = measure_dump(folder.final_dump, case, scene, folder.settled_dump)
    except (MeasureError, DumpError) as err:
        update |= dict.fromkeys((*ANGLE_KEYS, "beta_fit_stderr", "heap", "readings", "bed"))
        reason = err.reason if isinstance(err, MeasureError) else "measurement"
        update |= {"status": "failed", "message": f"measurement: {err}", "failure": reason}
        return result.model_copy(update=update)
    update |= measured_fields(measured)
    update["n_on_plate"] = measured.heap.n_on_plate
    return result.model_copy(update=update)
