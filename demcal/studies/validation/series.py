"""β against simulated time after the gates open, from a run's snapshots
(docs/beta_over_time.png): each snapshot measured in every reading a result carries."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from demcal.core.errors import DemcalError, DumpError, MeasureError
from demcal.core.figures import pyplot, save_figure
from demcal.measure.dump import read_final_snapshot
from demcal.measure.measurement import bodies, comparison_readings, frame_of, spheres
from demcal.measure.readings import compare_readings
from demcal.run.result import RunResult
from demcal.run.rundir import RunDir
from demcal.scene.plan import plan_scene
from demcal.studies.validation.published import THESIS_GATES_AT_S


@dataclass(frozen=True)
class Series:
    """One run's β over time: the gates' opening (s simulated), and for each snapshot
    after it the time since (s) and β by reading (°; a reading that cannot read that
    heap is left out of that snapshot)."""

    shape: str
    seed: int
    gates_at_s: float
    times_s: tuple[float, ...]
    betas: tuple[dict[str, float], ...]


def gates_open_at_s(result: RunResult) -> float:
    """When the gates opened (s simulated): the settled bed's dump is written then (NaN
    when it cannot be read)."""
    try:
        snapshot = read_final_snapshot(RunDir(result.path).settled_dump)
    except DemcalError:
        return math.nan
    return snapshot.timestep * result.time_step_s


def beta_over_time(result: RunResult) -> Series:
    """Every snapshot of a run taken after its gates opened, measured in every reading."""
    case = result.case
    scene = plan_scene(case)
    gates = gates_open_at_s(result)
    times: list[float] = []
    betas: list[dict[str, float]] = []
    if not math.isfinite(gates):
        return Series(case.name, result.seed, gates, (), ())
    for path in RunDir(result.path).series_dumps():
        try:
            snapshot = read_final_snapshot(path)
        except DumpError:
            continue  # a snapshot cut short: the run's own result is what counts
        time_s = snapshot.timestep * result.time_step_s
        if time_s <= gates:
            continue
        try:
            readings = compare_readings(
                *spheres(snapshot),
                frame_of(scene),
                comparison_readings(case),
                bodies(snapshot, scene),
            )
        except MeasureError:
            continue
        shown = {n: v.beta for n, v in readings.items() if v.beta is not None}
        times.append(time_s - gates)
        betas.append(shown)
    order = sorted(range(len(times)), key=times.__getitem__)  # file names sort as text
    return Series(
        case.name,
        result.seed,
        gates,
        tuple(times[i] for i in order),
        tuple(betas[i] for i in order),
    )


def plot_beta_over_time(
    series: list[Series], ends_s: dict[str, float], chosen: dict[str, str], path: Path
) -> Path:
    """One panel per shape: β in every reading against the time since the gates opened,
    the reading compared with the thesis drawn bold, and the time after its gates at
    which the thesis stopped (its end time less its 2 s of fill and settle) marked."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(series), figsize=(3.2 * len(series), 3.4), dpi=100, sharey=True)
    for ax, run in zip(axes if len(series) > 1 else [axes], series, strict=True):
        names = sorted({n for b in run.betas for n in b})
        for name in names:
            points = [
                (t, b[name]) for t, b in zip(run.times_s, run.betas, strict=True) if name in b
            ]
            bold = name == chosen.get(run.shape)
            ax.plot(
                [t for t, _ in points],
                [v for _, v in points],
                linewidth=2.2 if bold else 0.9,
                label=name + (" (compared)" if bold else ""),
            )
        if run.shape in ends_s:
            ax.axvline(ends_s[run.shape] - THESIS_GATES_AT_S, color="0.3", linestyle="--")
        ax.set_title(f"{run.shape} seed {run.seed}", fontsize=9)
        ax.set_xlabel("time after the gates opened (s)")
        ax.grid(alpha=0.3)
    first = axes[0] if len(series) > 1 else axes
    first.set_ylabel("β (°)")
    first.legend(fontsize=6)
    fig.tight_layout()
    return save_figure(fig, path)
