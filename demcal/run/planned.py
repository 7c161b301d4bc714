"""What `runner.run_case` needs of a scene, whichever it is: the rendered run, how to
launch it, how to read its results and when a cached result answers the case; and the
fields every `RunResult` carries, the same for the flow box and the shear cell."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from demcal import __version__
from demcal.case import Case
from demcal.core.errors import CaseError
from demcal.measure.repose import MEASURE_VERSION
from demcal.run.launch import Execution
from demcal.run.result import RunResult, Versions
from demcal.run.reuse import rolling_values
from demcal.run.rundir import RunDir
from demcal.scene.checks import Check
from demcal.scene.contact import Contact
from demcal.scene.deck import RenderedRun
from demcal.scene.grain import Grain


@dataclass(frozen=True)
class PlannedRun:
    """One run as planned, before anything is written."""

    rendered: RenderedRun
    mpi_ranks: int
    time_step_s: float
    spheres_per_grain: int
    read: Callable[[RunDir, Execution], RunResult]
    # the cached result as this case reads it, or None when it does not answer the case
    reuse: Callable[[RunResult], RunResult | None]


class PlannedScene(Protocol):
    """What a run's identity is read from (a flow-box `Scene` or a `ShearScene`)."""

    @property
    def count(self) -> int: ...
    @property
    def grain(self) -> Grain: ...
    @property
    def contact(self) -> Contact: ...
    @property
    def time_step_s(self) -> float: ...
    @property
    def rayleigh_time_s(self) -> float: ...
    @property
    def hertz_time_s(self) -> float: ...
    @property
    def mpi_ranks(self) -> int: ...


def refuse_failing_checks(case: Case, checks: list[Check]) -> None:
    """A run that `demcal check` already fails never starts (CaseError naming the
    check), unless the case asks for it to study instability (run.unsafe_time_step)."""
    if case.run.unsafe_time_step:
        return
    failing = [c for c in checks if c.verdict == "fail"]
    if failing:
        named = "; ".join(
            f"{c.name} = {c.value:.3g} (limit {c.fail_above:g}): {c.detail}" for c in failing
        )
        raise CaseError(
            f"{case.name}: demcal check fails before the run: {named}; set "
            "run.unsafe_time_step: true only to study instability"
        )


def run_identity(
    case: Case, scene: PlannedScene, folder: RunDir, execution: Execution
) -> dict[str, object]:
    """The fields of a `RunResult` that say which run it was and how it went, whatever
    it measured (the key and files are filled in once it is written)."""
    scan = execution.scan
    per_grain = scene.grain.n_spheres
    return {
        "measure_version": MEASURE_VERSION,
        "n_particles": None if scan.inserted is None else scan.inserted // per_grain,
        "n_requested": scene.count,
        "shape": case.particles.shape,
        "spheres_per_grain": per_grain,
        "wall_time_s": execution.wall_s,
        "liggghts_wall_s": execution.wall_s,
        "time_step_s": scene.time_step_s,
        "rayleigh_time_s": scene.rayleigh_time_s,
        "hertz_time_s": scene.hertz_time_s,
        "seed": case.run.seed,
        "mpi_ranks": scene.mpi_ranks,
        "rolling_friction": rolling_values(case, scene.contact),
        "run_dir": str(folder.path),
        "exit_code": execution.exit_code,
        "warnings": tuple(scan.warnings[:20]),
        "case": case,
        "versions": Versions(demcal=__version__, liggghts=scan.liggghts_version),
        "run_key": "",
        "files": (),
        "reproducible": execution.exit_code == 0 and scan.done and not execution.timed_out,
    }
