"""The runs a calibration knows of, as the surrogate's samples: its own (the journal)
and every run of its material in the run cache. Reading them is the calibration's job,
so that `demcal.calibrate.surrogate.valley` stays a pure model of samples."""

from __future__ import annotations

from typing import Any

from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.ladder.rungs import Point
from demcal.calibrate.record.journal import RunRecord
from demcal.calibrate.surrogate.valley import Sample
from demcal.case import Case
from demcal.measure.measurement import reading_of
from demcal.measure.repose import reading_name
from demcal.run.result import RunResult


def _material(case: Case) -> dict[str, Any]:
    """A case without what a calibration varies (friction, seed) or what does not change
    the material (name, ranks, the reading, the calibration's settings)."""
    data = case.model_dump(mode="json", exclude={"name", "calibration", "mpi_ranks", "measure"})
    for key in ("static_friction", "rolling_friction"):
        data["material"].pop(key)
    data["material"]["rolling"] = case.material.rolling_friction.model_dump(
        mode="json", exclude={"pp", "pw"}
    )
    data["run"].pop("seed")
    return data


def cache_samples(
    friction: FrictionCase, runs: list[RunResult], observable: str = "beta"
) -> list[Sample]:
    """The ok runs of ``friction``'s material whose wall values follow its wall rule: β
    read as the calibration reads it, or another of the run's numbers (``observable``,
    one of `demcal.measure.bed.OBSERVABLES`), as the sample's value."""
    wanted, reading = _material(friction.base), reading_name(reading_of(friction.base))
    out = []
    for r in runs:
        m = r.case.material
        point = Point.of(m.static_friction.pp, m.rolling_friction.pp)
        value = _value(r, reading, observable)
        if (
            value is None
            or _material(r.case) != wanted
            or friction.wall_values(point) != (m.static_friction.pw, m.rolling_friction.pw)
        ):
            continue
        out.append(Sample(point.mu_s, point.mu_r, value))
    return out


def _value(result: RunResult, reading: str, observable: str) -> float | None:
    if observable != "beta":
        return getattr(result.bed, observable) if result.ok and result.bed is not None else None
    angles = (result.readings or {}).get(reading)
    return angles.beta if angles is not None else None


def material_samples(
    friction: FrictionCase, own: list[RunRecord], runs: list[RunResult], observable: str = "beta"
) -> list[Sample]:
    """The calibration's own runs (its journal) and every other run of the material in
    the run cache, as surrogate samples of β (or of another of the journaled numbers,
    ``observable``)."""
    ok = [r for r in own if r.ok and getattr(r, observable) is not None]
    seen = {r.run_dir for r in ok if r.run_dir}
    # the journal's pairs, quantised as the ladder made them (Point.of)
    samples = [Sample(r.mu_s, r.mu_r, float(getattr(r, observable))) for r in ok]
    others = [r for r in runs if r.run_dir not in seen]
    return samples + cache_samples(friction, others, observable)
