"""`demcal study sensitivity`: β and the run's other numbers over a μs × μr grid, their
slopes, and whether each pair of observables pins the friction pair
(docs/two_observables.md).

The grid is the plane a calibration of the case moves in: the wall values follow its
wall rule (by default μs_pw fixed, μr_pw = μr_pp × the case's ratio). Every grid pair
is run at ``seeds`` seeds through the run cache. Each observable gets the
calibration's own surrogate (`demcal.calibrate.surrogate.valley.Surrogate`: a plane and a
Gaussian process over the pairs' means, the pooled seed scatter as its noise); its
gradient is the surrogate's, by central differences. At each grid pair the angle
between two observables' iso-lines and the region consistent with both
(`demcal.calibrate.surrogate.identifiability`, each known to its seed sd over √5, the 5 seeds a
calibration's answer carries) say whether that pair of observables separates μs from μr.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.point import Point
from demcal.calibrate.joint.model import ANSWER_SEEDS, Model, fit_model
from demcal.calibrate.surrogate.identifiability import (
    Precision,
    Region,
    bound_scales,
    consistent_region,
    crossing_angle_deg,
    pins_the_pair,
)
from demcal.calibrate.surrogate.valley import Sample, Surrogate
from demcal.case import Case
from demcal.core.errors import MeasureError
from demcal.measure.flow import FLOW_OBSERVABLES
from demcal.measure.uncertainty import beta_error
from demcal.run.executor import Executor
from demcal.run.result import RunResult
from demcal.scene.grain import pp_rolling_in_convention
from demcal.studies.study import OnResult, StudyPoint, run_points, seeded_point

# The observables a pair is judged by, and how each is read off a run (porosity is
# 1 − ρ_bed / ρ_grain: the bed's bulk density's twin, not a third number).
OBSERVED = {
    "beta": "β (°)",
    "bed_bulk_density_kg_m3": "settled bed's bulk density (kg/m³)",
    "retained_fraction": "retained mass fraction",
    "drain_time_20_80_s": "20–80 % drain time (s)",
    # the second test: the same pair in the shear cell (`--shear`; docs/shear_cell.md)
    "shear_friction": "shear cell's μ_eff",
}
PAIRS = (
    ("beta", "bed_bulk_density_kg_m3"),
    ("beta", "retained_fraction"),
    ("beta", "drain_time_20_80_s"),
    ("beta", "shear_friction"),
    ("bed_bulk_density_kg_m3", "retained_fraction"),
    ("bed_bulk_density_kg_m3", "shear_friction"),
)
SHEAR_OBSERVABLE = "shear_friction"


def value_of(result: RunResult, name: str) -> float | None:
    """One observable of an ok run (β in the case's reading, one of the bed's, or the
    drain's: demcal.measure.flow)."""
    if not result.ok:
        return None
    if name == SHEAR_OBSERVABLE:
        return result.shear.steady_friction if result.shear is not None else None
    if name == "beta":
        return result.beta
    if name in FLOW_OBSERVABLES:
        return getattr(result.flow, name) if result.flow is not None else None
    return getattr(result.bed, name) if result.bed is not None else None


# The default grid of μr_pp as LIGGGHTS (epsd2) coefficients, the dimensionless rolling
# resistance μr = M_r / (R* F_n): converted into the case's own convention by
# `default_mu_r`, so that a case giving μr as a length gets the same physical grid.
DEFAULT_MU_R_LIGGGHTS = (0.02, 0.05, 0.1, 0.2)


def default_mu_r(case: Case) -> tuple[float, ...]:
    """DEFAULT_MU_R_LIGGGHTS in the case's rolling-friction convention
    (demcal.scene.grain.pp_rolling_in_convention; docs/flowbox.md's conversions)."""
    return tuple(float(f"{pp_rolling_in_convention(case, c):.4g}") for c in DEFAULT_MU_R_LIGGGHTS)


def grid_points(
    case: Case, mu_s: list[float], mu_r: list[float], seeds: int, scene: str = "flow_box"
) -> list[StudyPoint]:
    """A study point per grid pair, the wall values following the case's calibration
    wall rule (`demcal.calibrate.inputs.friction_case.FrictionCase`): the plane a calibration of
    this case moves in; in ``scene`` (the shear cell: the same material in the case's
    ``shear`` section). Every pair is validated before anything runs."""
    friction = FrictionCase(case)
    return [
        seeded_point(
            friction.case_at(Point.of(s, r)).with_values({"scene": scene}), scene, (s, r), seeds
        )
        for s, r in itertools.product(mu_s, mu_r)
    ]


@dataclass(frozen=True)
class Observable:
    """One observable over the grid: its model (the joint calibration's: the surrogate
    and its pooled seed sd, one run's) and each grid pair's mean, standard error and n."""

    name: str
    model: Model
    means: dict[tuple[float, float], tuple[float, float, int]]
    # each run's value by (μs, μr, seed): the per-pair scatter and the correlation of two
    # observables of the same run are measured from these
    by_run: dict[tuple[float, float, int], float]
    scene: str = "flow_box"  # the test its runs were (two scenes share no run)

    @property
    def surrogate(self) -> Surrogate:
        return self.model.surrogate

    @property
    def seed_sd(self) -> float:
        return self.model.seed_sd

    def gradient(self, mu_s: float, mu_r: float) -> np.ndarray:
        """(∂/∂μs, ∂/∂μr) of the surrogate's mean, by central differences."""
        return self.model.gradient(Point.of(mu_s, mu_r))


def measured_at(name: str, grouped: list[list[RunResult]]) -> int:
    """The grid pairs at which some run has ``name``."""
    return sum(any(value_of(r, name) is not None for r in rs) for rs in grouped)


def observable(
    name: str, points: list[StudyPoint], grouped: list[list[RunResult]], scene: str = "flow_box"
) -> Observable:
    """The model of one observable over the grid's runs."""
    samples: list[Sample] = []
    means: dict[tuple[float, float], tuple[float, float, int]] = {}
    by_run: dict[tuple[float, float, int], float] = {}
    for point, results in zip(points, grouped, strict=True):
        mu_s, mu_r = point.value
        seeded = [(r.seed, v) for r in results if (v := value_of(r, name)) is not None]
        values = [v for _, v in seeded]
        by_run |= {(mu_s, mu_r, seed): v for seed, v in seeded}
        samples += [Sample(mu_s, mu_r, v) for v in values]
        error = beta_error(values)  # any quantity's mean ± standard error over seeds
        means[(mu_s, mu_r)] = (error.mean, error.scatter, error.n)
    pairs = list(means)
    bounds_s = (min(p[0] for p in pairs), max(p[0] for p in pairs))
    bounds_r = (min(p[1] for p in pairs), max(p[1] for p in pairs))
    model = fit_model(name, samples, math.nan, (bounds_s, bounds_r))
    return Observable(name, model, means, by_run, scene)


@dataclass(frozen=True)
class PairVerdict:
    """Whether two observables pin the pair at one grid pair."""

    names: tuple[str, str]
    mu_s: float
    mu_r: float
    angle_deg: float
    region: Region | None
    pins: bool


def judge(
    a: Observable, b: Observable, mu_s: float, mu_r: float, precision: Precision | None = None
) -> PairVerdict:
    """The iso-line angle of ``a`` and ``b`` at a pair, and their 95 % region there;
    pinned when the region is under ``precision`` (the default: an eighth of the grid's
    range along each friction)."""
    ga, gb = a.gradient(mu_s, mu_r), b.gradient(mu_s, mu_r)
    se_a, se_b = (o.seed_sd / math.sqrt(ANSWER_SEEDS) for o in (a, b))
    bounds = (a.surrogate.mu_s_bounds, a.surrogate.mu_r_bounds)
    scales = bound_scales(*bounds)  # the angle in axes normalised by the grid's range
    dof = min(a.model.dof, b.model.dof)
    region = consistent_region(mu_s, mu_r, ga, gb, se_a, se_b, dof, scales)
    return PairVerdict(
        (a.name, b.name),
        mu_s,
        mu_r,
        crossing_angle_deg(ga, gb, scales),
        region,
        pins_the_pair(region, *bounds, precision),
    )


@dataclass(frozen=True)
class Sensitivity:
    """The grid study: each observable, and each pair of observables judged at every
    grid pair."""

    case: Case
    observables: dict[str, Observable]
    verdicts: list[PairVerdict]
    runs: int
    precision: Precision | None = None  # None: an eighth of the grid's range

    def table(self) -> pd.DataFrame:
        """A row per grid pair: each observable's mean, standard error and gradient."""
        rows = []
        for pair in next(iter(self.observables.values())).means:
            row: dict[str, float] = {"mu_s_pp": pair[0], "mu_r_pp": pair[1]}
            for name, o in self.observables.items():
                mean, se, n = o.means[pair]
                slope_s, slope_r = o.gradient(*pair)
                row |= {
                    f"{name}_mean": mean,
                    f"{name}_stderr": se,
                    f"{name}_n": n,
                    f"d_{name}_d_mu_s": slope_s,
                    f"d_{name}_d_mu_r": slope_r,
                }
            rows.append(row)
        return pd.DataFrame(rows)


# grid pairs with a heap below which no surface is fitted (a plane needs three)
MIN_MEASURED_PAIRS = 3


def sensitivity(
    case: Case,
    mu_s: list[float],
    mu_r: list[float],
    seeds: int,
    executor: Executor,
    on_result: OnResult | None = None,
    shear: bool = False,
    precision: Precision | None = None,
) -> Sensitivity:
    """Run the grid and judge every pair of observables at every grid pair; with
    ``shear``, each pair in the shear cell too (its μ_eff a second test's observable)."""
    points = grid_points(case, mu_s, mu_r, seeds)
    shear_points = grid_points(case, mu_s, mu_r, seeds, "shear_cell") if shear else []
    every = run_points(points + shear_points, executor, on_result)
    grouped, shear_grouped = every[: len(points)], every[len(points) :]
    measured = [p for p, rs in zip(points, grouped, strict=True) if any(r.ok for r in rs)]
    if len(measured) < MIN_MEASURED_PAIRS:
        reasons = [r.message for rs in grouped for r in rs if not r.ok and r.message]
        first = f"; the first failure: {reasons[0]}" if reasons else ""
        raise MeasureError(
            f"only {len(measured)} of {len(points)} grid pairs gave a heap (a surface needs "
            f"{MIN_MEASURED_PAIRS}){first}"
        )
    # an observable no run of the grid carries (a drain read from logs that are gone)
    # is left out, said on the page by its absence
    observables = {
        name: observable(name, points, grouped)
        for name in OBSERVED
        if name != SHEAR_OBSERVABLE and measured_at(name, grouped) >= MIN_MEASURED_PAIRS
    }
    if measured_at(SHEAR_OBSERVABLE, shear_grouped) >= MIN_MEASURED_PAIRS:
        observables[SHEAR_OBSERVABLE] = observable(
            SHEAR_OBSERVABLE, shear_points, shear_grouped, "shear_cell"
        )
    verdicts = [
        judge(observables[a], observables[b], s, r, precision)
        for a, b in PAIRS
        if a in observables and b in observables
        for s, r in itertools.product(mu_s, mu_r)
    ]
    runs = sum(len(p.cases) for p in points + shear_points)
    return Sensitivity(case, observables, verdicts, runs, precision)


def plot_iso_lines(study: Sensitivity, path: Path, at: tuple[float, float]) -> Path:
    """β's and the bed's bulk density's iso-lines over the plane in one picture, the
    grid's pairs, and the 95 % region of the two at ``at``."""
    from demcal.core.figures import pyplot, save_figure

    plt = pyplot()
    beta, rho = study.observables["beta"], study.observables["bed_bulk_density_kg_m3"]
    (s0, s1), (r0, r1) = beta.surrogate.mu_s_bounds, beta.surrogate.mu_r_bounds
    s, r = np.meshgrid(np.linspace(s0, s1, 60), np.linspace(r0, r1, 60))
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    for o, colour in ((beta, "#1f4e79"), (rho, "#b5462f")):
        z = o.surrogate.predict(s.ravel(), r.ravel())[0].reshape(s.shape)
        lines = ax.contour(s, r, z, levels=8, colors=colour, linewidths=1.0)
        ax.clabel(lines, fontsize=7, fmt="%.4g")
        ax.plot([], [], color=colour, label=OBSERVED[o.name])
    pairs = np.array(list(beta.means))
    ax.plot(pairs[:, 0], pairs[:, 1], "k.", label="grid pairs (runs)")
    verdict = judge(beta, rho, *at)
    if verdict.region is not None:
        edge = verdict.region.ellipse()
        ax.plot(edge[:, 0], edge[:, 1], color="0.2", linestyle="--", label="95 % region at 5 seeds")
    ax.set_xlabel("μs particle–particle")
    ax.set_ylabel("μr particle–particle (case's convention)")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(f"{study.case.name}: iso-lines of β and of the bed's bulk density", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)
