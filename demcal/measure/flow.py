"""The flow the box already has (docs/flowbox.md, 'The other numbers'): after the gates
open, every check of the rest stage logs the grains still in the box (drained grains
are deleted below the gates), which is the box's discharge curve. Two numbers a drain
test reads off it:

- the 20–80 % drain time: from the time a fifth of what drains has left the box to the
  time four fifths have (linear interpolation between checks), in s;
- the initial mass flow rate: the slope of the drained mass over the first fifth of
  the drain (least squares through the checks, from the gates' opening), in kg/s.

Pure: times and counts in, numbers out. The resolution is the check interval
(``run.rest.check_interval_s``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

METHOD = (
    "grains left in the box at each check after the gates open (the log's rest checks): "
    "20-80 % drain time of what drained by the end, initial rate a line through the first 20 %"
)
MIN_CHECKS = 3


@dataclass(frozen=True)
class FlowNumbers:
    """A run's drain (``method`` says how it was read)."""

    drain_time_20_80_s: float
    initial_mass_flow_kg_s: float
    drained_fraction: float  # of the bed's grains, by the run's end
    method: str = METHOD


def _time_at(fraction: float, times: np.ndarray, drained: np.ndarray) -> float:
    """The first time the drained fraction reaches ``fraction`` (linear between checks)."""
    i = int(np.argmax(drained >= fraction))
    if i == 0:
        return float(times[0])
    t0, t1, f0, f1 = times[i - 1], times[i], drained[i - 1], drained[i]
    return float(t0 + (fraction - f0) / (f1 - f0) * (t1 - t0)) if f1 > f0 else float(t1)


def discharge(
    times_s: list[float],
    left: list[int],
    bed: int,
    gates_open_s: float,
    mass_per_atom_kg: float,
) -> FlowNumbers | None:
    """The drain of a box that held ``bed`` atoms when its gates opened at
    ``gates_open_s``, from the atoms ``left`` in it at ``times_s`` (None when fewer than
    MIN_CHECKS checks or nothing drained)."""
    times = np.concatenate(([gates_open_s], np.asarray(times_s, dtype=float)))
    counts = np.concatenate(([bed], np.asarray(left, dtype=float)))
    out = bed - counts
    total = float(out[-1])
    if len(times_s) < MIN_CHECKS or total <= 0:
        return None
    drained = out / total
    t20, t80 = _time_at(0.2, times, drained), _time_at(0.8, times, drained)
    first = drained <= 0.2 + 1e-12
    if first.sum() < 2:  # a fifth drained within the first check: its two ends
        first = np.arange(len(times)) <= max(int(np.argmax(drained >= 0.2)), 1)
    slope = float(np.polyfit(times[first], out[first], 1)[0])
    return FlowNumbers(
        drain_time_20_80_s=t80 - t20,
        initial_mass_flow_kg_s=slope * mass_per_atom_kg,
        drained_fraction=total / bed,
    )


# The drain's numbers a study tabulates (mean and standard error over seeds), by name.
FLOW_OBSERVABLES = ("drain_time_20_80_s", "initial_mass_flow_kg_s")


def flow_columns(numbers: list[FlowNumbers]) -> dict[str, float]:
    """``<name>_mean`` and ``<name>_stderr`` over the runs of each of FLOW_OBSERVABLES
    (NaN without runs, a standard error of NaN from one)."""
    from demcal.measure.uncertainty import beta_error

    columns: dict[str, float] = {}
    for name in FLOW_OBSERVABLES:
        error = beta_error([getattr(n, name) for n in numbers])  # any quantity's mean ± se
        columns[f"{name}_mean"], columns[f"{name}_stderr"] = error.mean, error.scatter
    return columns
