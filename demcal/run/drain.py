"""A run's drain read from its log (`demcal.measure.flow`): when it finishes, and again
for a cached run measured before the drain was read (its log is in its folder; no
LIGGGHTS runs)."""

from __future__ import annotations

from pathlib import Path

from demcal.measure.flow import FlowNumbers, discharge
from demcal.run.logscan import LogScan, scan_log
from demcal.scene.plan import Scene

MAX_LOG_BYTES = 200_000_000


def flow_of(scan: LogScan, scene: Scene) -> FlowNumbers | None:
    """The box's drain from the log's rest checks (`demcal.measure.flow`): the gates
    opened a gate stage and one check interval before the first check."""
    if not scan.checks or not scan.inserted:
        return None
    dt = scene.time_step_s
    opened = scan.checks[0].time_s - (scene.stages.gate_steps + scene.stages.check_steps) * dt
    per_atom = scene.grain.mass_kg / scene.grain.n_spheres
    times, left = [c.time_s for c in scan.checks], [c.grains for c in scan.checks]
    return discharge(times, left, scan.inserted, opened, per_atom)


def flow_from_log(log: Path, scene: Scene) -> FlowNumbers | None:
    """The drain of a finished run from its log file (None without one)."""
    from demcal.core.errors import ReadError
    from demcal.core.inputs import read_text

    try:
        text = read_text(log, "run log", MAX_LOG_BYTES)
    except ReadError:
        return None
    return flow_of(scan_log(text), scene)
