"""A finished LIGGGHTS run's status, decided by small handlers over its log.

Each handler (after custodian's error handlers) looks at one kind of trouble in an
`Execution` — its exit, its `LogScan` — and the planned `Scene`, and returns a
`Finding` or None: ``check(execution, scene) -> Finding | None``. `decide_status`
asks them in order of precedence; the first finding wins, and a run none of them
objects to is ``ok``. A new kind of failure is one new handler in `HANDLERS`.
The numerical validators of a finished state live beside these, in `demcal.scene.checks`.
"""

from __future__ import annotations

import signal
from dataclasses import dataclass
from typing import Protocol

from demcal.run.launch import Execution
from demcal.run.logscan import LogScan
from demcal.run.result import Status
from demcal.scene.checks import ENERGY_BLOWUP_FACTOR, Check
from demcal.scene.grain import Grain
from demcal.scene.plan import Scene


@dataclass(frozen=True)
class Finding:
    """A status and the one line that says why."""

    status: Status
    message: str


class StatusScene(Protocol):
    """What the handlers read of a planned scene (the flow box's or the shear cell's)."""

    @property
    def count(self) -> int: ...
    @property
    def grain(self) -> Grain: ...
    @property
    def fall_energy_per_atom_j(self) -> float: ...


class Handler(Protocol):
    def check(self, execution: Execution, scene: StatusScene) -> Finding | None: ...


def peak_ke_per_atom(scan: LogScan) -> float:
    """The largest kinetic energy per sphere in the thermo rows and rest checks (J)."""
    return max(
        scan.thermo_ke_per_atom_max_j,
        max((c.ke_per_grain_j for c in scan.checks), default=0.0),
    )


class TimedOut:
    """Killed at ``run.wall_clock_limit_s``, whatever the log says."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        if not execution.timed_out:
            return None
        return Finding(
            "failed",
            f"wall-clock limit of {execution.wall_clock_limit_s:g} s reached "
            "(run.wall_clock_limit_s); LIGGGHTS killed",
        )


class Instability:
    """LIGGGHTS' time-step warnings, a NaN energy, or more energy than the fall gives."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        scan = execution.scan
        reasons = []
        for kind, name in (("rayleigh", "Rayleigh time"), ("hertz", "Hertz contact time")):
            percents = [p for k, p in scan.timestep_warnings if k == kind]
            if percents:
                reasons.append(f"time step is {max(percents):.0f} % of the {name}")
        if scan.non_finite_thermo:
            reasons.append("kinetic energy became NaN or infinite")
        peak, fall = peak_ke_per_atom(scan), scene.fall_energy_per_atom_j
        if peak > ENERGY_BLOWUP_FACTOR * fall:
            reasons.append(
                f"kinetic energy per grain reached {peak:.3g} J,"
                f" more than the fall can give ({fall:.3g} J)"
            )
        return Finding("unstable", "; ".join(reasons)) if reasons else None


class LoggedError:
    """An ``ERROR`` line in the log."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        errors = execution.scan.errors
        return Finding("failed", f"LIGGGHTS: {errors[0]}") if errors else None


class BadExit:
    """Killed by a signal, or a non-zero exit code."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        code, stage = execution.exit_code, execution.scan.stage
        if code is not None and code < 0:
            name = signal.Signals(-code).name
            return Finding("failed", f"LIGGGHTS was killed by {name} in stage {stage}")
        if code != 0:
            return Finding("failed", f"LIGGGHTS exited with code {code} in stage {stage}")
        return None


class ShortFill:
    """Fewer grains inserted than asked (or no insertion count at all)."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        inserted, per_grain = execution.scan.inserted, scene.grain.n_spheres
        if inserted is None:
            return Finding(
                "failed", "LIGGGHTS ended before the fill finished (no insertion count in its log)"
            )
        if inserted < scene.count * per_grain:
            return Finding(
                "failed",
                f"inserted {inserted // per_grain} of {scene.count} grains: "
                "the fill region is too full",
            )
        return None


class Unfinished:
    """The deck's last marker (the final state written) never came."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        if execution.scan.done:
            return None
        return Finding("failed", "LIGGGHTS ended before writing the final state")


class Escaped:
    """Grains left the box."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        escaped = execution.scan.escaped
        return Finding("failed", f"{escaped} grains escaped the box") if escaped else None


class NotSettled:
    """The rest rule never held before ``run.max_time_s``."""

    def check(self, execution: Execution, scene: StatusScene) -> Finding | None:
        scan = execution.scan
        if scan.end != "not_settled":
            return None
        return Finding(
            "not_settled",
            f"the heap was not at rest after {scan.end_time_s:.2f} s (run.max_time_s); "
            "no angle is reported",
        )


HANDLERS: tuple[Handler, ...] = (
    TimedOut(),
    Instability(),
    LoggedError(),
    BadExit(),
    ShortFill(),
    Unfinished(),
    Escaped(),
    NotSettled(),
)


def first_finding(execution: Execution, scene: StatusScene) -> Finding | None:
    """The first handler's finding (None: no handler objects to the run)."""
    for handler in HANDLERS:
        finding = handler.check(execution, scene)
        if finding is not None:
            return finding
    return None


def decide_status(execution: Execution, scene: Scene) -> Finding:
    """The first handler's finding, or ``ok`` with how the run ended."""
    finding = first_finding(execution, scene)
    if finding is not None:
        return finding
    end = execution.scan.end_time_s or 0.0
    if scene.stages.fixed_end:
        return Finding("ok", f"ended at the fixed time of {end:.2f} s simulated")
    return Finding("ok", f"at rest after {end:.2f} s simulated")


def failed_checks(checks: list[Check]) -> Finding | None:
    """A finished state that fails a numerical check (`demcal.scene.checks`) is unstable."""
    failing = [c for c in checks if c.verdict == "fail"]
    if not failing:
        return None
    return Finding(
        "unstable",
        "; ".join(
            f"check failed: {c.name} = {c.value:.3g} (limit {c.fail_above:g})" for c in failing
        ),
    )
