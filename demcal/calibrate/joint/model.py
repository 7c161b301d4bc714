"""`demcal calibrate --target B --bulk-density R` (or ``--porosity``, ``--retained``):
μs and μr both unknown, pinned by two numbers of the same flow-box run.

One angle fixes a line in the (μs, μr) plane (the valley); a second number of the same
run whose iso-lines cross that line fixes a point. The search:

1. A design of ``DESIGN_POINTS`` pairs (a 2 × 2 factorial at a quarter and three
   quarters of the bounds) at ``DESIGN_SEEDS`` seeds each, unless the run cache already
   knows the material at ``DESIGN_POINTS`` pairs or more.
2. A surrogate per observable (`demcal.calibrate.surrogate.valley.Surrogate`, over the
   calibration's runs and the cache's) proposes the pair where both predicted means
   meet their targets (least squares in units of each one's seed sd).
3. There, the two iso-lines' angle and the 95 % region of pairs consistent with both
   at ``ANSWER_SEEDS`` seeds (`demcal.calibrate.surrogate.identifiability`) decide whether the
   targets pin a pair at all: if not, the status is ``not_identifiable``, with the
   angle, the observable whose iso-lines run along β's, and the segment of the valley
   consistent with both.
4. The proposal is scouted at ``SCOUT_SEEDS`` seeds, and if each observable's mean lies
   within its own tolerance (β's max(tolerance_deg, 2σ/√n), the other's 2σ/√n, σ each
   one's pooled seed sd) topped up to ``ANSWER_SEEDS``; it is the answer when both are
   still within. Otherwise its runs join the samples and step 2 proposes again, up to
   ``MAX_PROPOSALS`` times within the run budget; a pair proposed again gets
   ``TOP_UP_SEEDS`` more seeds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from demcal.calibrate.inputs.friction_case import FrictionCase
from demcal.calibrate.inputs.point import Point, group_by_point
from demcal.calibrate.inputs.request import SecondTarget
from demcal.calibrate.record.journal import RunRecord
from demcal.calibrate.surrogate.identifiability import (
    Precision,
    Region,
    bound_scales,
    consistent_region,
    crossing_angle_deg,
    gradient,
    pins_the_pair,
)
from demcal.calibrate.surrogate.valley import Sample, Surrogate, sample_points
from demcal.case import Case
from demcal.core.errors import UsageError
from demcal.measure.uncertainty import beta_error, scatter_dof, seed_scatter

DESIGN_FRACTIONS = (0.25, 0.75)
DESIGN_SEEDS = 2
DESIGN_POINTS = 4
ANSWER_SEEDS = 5
SCOUT_SEEDS = 3  # a proposal is scouted first; only one within both tolerances gets 5
TOP_UP_SEEDS = 2  # a pair proposed again gets this many more seeds, up to MAX_SEEDS
MAX_SEEDS = 10
MAX_PROPOSALS = 4
MAX_JOINT_RUNS = 20  # the goal on thesis_spheres: an answer in 20 runs
SEARCH_POINTS = 81  # the grid a proposal is searched on, per friction
# a porosity between the densest packing of equal spheres (0.26) and looser than any
# bed of grains at rest (0.9)
POROSITY_RANGE = (0.26, 0.9)
# Each second observable: its label, unit, option and table format.
SECOND_OBSERVABLES = {
    "bed_bulk_density_kg_m3": ("the settled bed's bulk density", "kg/m³", "--bulk-density", ".1f"),
    "bed_porosity": ("the settled bed's porosity", "", "--porosity", ".4f"),
    "retained_fraction": ("the retained mass fraction", "", "--retained", ".4f"),
}


def check_second(case: Case, second: SecondTarget) -> None:
    """UsageError naming the option and what is valid, before anything is written."""
    option = SECOND_OBSERVABLES[second.observable][2]
    value, rho = second.value, case.particles.density_kg_m3
    if not math.isfinite(value):
        raise UsageError(f"{option} {value}: not a number")
    # a bed's bulk density is the solid's times (1 − porosity), porosity in POROSITY_RANGE
    low, high = rho * (1.0 - POROSITY_RANGE[1]), rho * (1.0 - POROSITY_RANGE[0])
    if second.observable == "bed_bulk_density_kg_m3" and not low < value < high:
        hint = (
            f" ({value:g} looks like g/cm³: {value * 1000:g} kg/m³)"
            if low < value * 1000 < high
            else ""
        )
        raise UsageError(
            f"{option} {value:g}: a bed of grains of {rho:g} kg/m³ "
            f"(particles.density_kg_m3) has a bulk density in ({low:g}, {high:g}) kg/m³, its "
            f"porosity in {POROSITY_RANGE}{hint}"
        )
    if second.observable == "bed_porosity" and not POROSITY_RANGE[0] < value < POROSITY_RANGE[1]:
        raise UsageError(f"{option} {value:g}: a bed's porosity lies in {POROSITY_RANGE}")
    if second.observable == "retained_fraction" and not 0.0 < value < 1.0:
        raise UsageError(f"{option} {value:g}: a fraction of the mass lies in (0, 1)")


def second_target(
    bulk_density: float | None,
    porosity: float | None,
    retained: float | None,
    target: str | None,
    target_from: str | None,
) -> SecondTarget | None:
    """The second target, if one was given (UsageError for two, or for one beside
    --target-from or several angles)."""
    given = {
        name: value
        for name, value in (
            ("bed_bulk_density_kg_m3", bulk_density),
            ("bed_porosity", porosity),
            ("retained_fraction", retained),
        )
        if value is not None
    }
    if not given:
        return None
    if len(given) > 1:
        raise UsageError("give one of --bulk-density, --porosity and --retained, not several")
    if target_from is not None:
        raise UsageError("a second target goes with --target, not with --target-from")
    if target is not None and "," in target:
        raise UsageError("a second target goes with one --target angle, not several")
    ((name, value),) = given.items()
    return SecondTarget(name, value)


def design(friction: FrictionCase) -> list[Point]:
    """A 2 × 2 factorial inside the bounds (the case's own pair is not needed: the
    proposals run where the targets are)."""
    (s0, s1), (r0, r1) = friction.bounds.mu_s, friction.bounds.mu_r
    return [
        Point.of(s0 + a * (s1 - s0), r0 + b * (r1 - r0))
        for a, b in itertools.product(DESIGN_FRACTIONS, DESIGN_FRACTIONS)
    ]


def observed(records: list[RunRecord], observable: str) -> list[float]:
    """One observable over the ok runs of ``records`` (β or a journaled bed number)."""
    return [float(v) for r in records if r.ok and (v := getattr(r, observable)) is not None]


@dataclass(frozen=True)
class Model:
    """One observable's surrogate, its pooled seed sd (one run's) and its target."""

    observable: str
    surrogate: Surrogate
    seed_sd: float
    target: float
    dof: int  # of the pooled seed sd

    def gradient(self, point: Point) -> np.ndarray:
        m = self.surrogate
        return gradient(m.predict, point.mu_s, point.mu_r, m.mu_s_bounds, m.mu_r_bounds)

    def predicted_sd(self, point: Point) -> float:
        """The surrogate's own standard deviation at a pair."""
        _, sd = self.surrogate.predict(np.array([point.mu_s]), np.array([point.mu_r]))
        return float(sd[0])


def fit_model(
    observable: str,
    samples: list[Sample],
    target: float,
    bounds: tuple[tuple[float, float], tuple[float, float]],
) -> Model:
    by_pair = group_by_point(samples, lambda s: Point.of(s.mu_s, s.mu_r), lambda s: s.beta)
    groups = [tuple(v) for v in by_pair.values()]
    sd = seed_scatter(groups)
    # only β's scatter rises with its value (demcal.measure.uncertainty.near_target)
    surrogate = Surrogate(samples, *bounds, sd, scatter_rises=observable == "beta")
    return Model(observable, surrogate, sd, target, scatter_dof(groups))


def enough_samples(
    samples: list[Sample], bounds: tuple[tuple[float, float], tuple[float, float]]
) -> bool:
    """Whether known runs can stand in for the design: DESIGN_POINTS pairs or more that
    spread over half of each friction's bound range at least (a ladder that moved one
    friction leaves the other's slope unknown, and its iso-lines would look parallel)."""
    pairs = sample_points(samples)
    if len(pairs) < DESIGN_POINTS:
        return False
    spans = (
        (max(p.mu_s for p in pairs) - min(p.mu_s for p in pairs)) / (bounds[0][1] - bounds[0][0]),
        (max(p.mu_r for p in pairs) - min(p.mu_r for p in pairs)) / (bounds[1][1] - bounds[1][0]),
    )
    return min(spans) >= 0.5


def propose(beta: Model, other: Model) -> tuple[Point, float]:
    """The pair where both predicted means meet their targets best, and its misfit
    (the sum of squares in units of each one's seed sd)."""
    (s0, s1), (r0, r1) = beta.surrogate.mu_s_bounds, beta.surrogate.mu_r_bounds
    s, r = np.meshgrid(np.linspace(s0, s1, SEARCH_POINTS), np.linspace(r0, r1, SEARCH_POINTS))
    misfit = np.zeros(s.size)
    for m in (beta, other):
        mean, _ = m.surrogate.predict(s.ravel(), r.ravel())
        misfit += ((mean - m.target) / max(m.seed_sd, 1e-9)) ** 2
    best = int(np.argmin(misfit))
    return Point.of(float(s.ravel()[best]), float(r.ravel()[best])), float(misfit[best])


@dataclass(frozen=True)
class Verdict:
    """Whether the two targets pin the pair where they are predicted to meet."""

    point: Point
    angle_deg: float
    region: Region | None
    pinned: bool
    failing: str | None
    segment: tuple[tuple[float, float], ...]


def judge(
    beta: Model,
    other: Model,
    point: Point,
    beta_target_se: float = 0.0,
    precision: Precision | None = None,
) -> Verdict:
    """The iso-lines' angle and the 95 % region at ``point``, and when they do not pin a
    pair the segment of pairs the surrogates predict consistent with both.

    Whether the targets can pin a pair is judged with each observable known to its seed
    sd over √ANSWER_SEEDS and β's target to its own standard error (``beta_target_se``,
    lab heaps: 0 for a target taken as exact). The region stated with the answer adds
    each surrogate's own sd at the point: the answer is where the surrogates put the
    targets, so their error moves it as much as the seeds do. ``precision``: the
    half-widths a pin needs (None: an eighth of the bounds)."""
    gb, go = beta.gradient(point), other.gradient(point)
    se_beta, se_other = (m.seed_sd / math.sqrt(ANSWER_SEEDS) for m in (beta, other))
    se_beta = math.hypot(se_beta, beta_target_se)  # the lab's scatter beside the seeds'
    # the region stated adds each surrogate's own sd at the point (see the docstring)
    st_beta = math.hypot(se_beta, beta.predicted_sd(point))
    st_other = math.hypot(se_other, other.predicted_sd(point))
    bounds = (beta.surrogate.mu_s_bounds, beta.surrogate.mu_r_bounds)
    scales, dof = bound_scales(*bounds), min(beta.dof, other.dof)
    material = consistent_region(point.mu_s, point.mu_r, gb, go, se_beta, se_other, dof, scales)
    pinned = pins_the_pair(material, *bounds, precision)
    region = consistent_region(point.mu_s, point.mu_r, gb, go, st_beta, st_other, dof, scales)
    failing = None if pinned else other.observable
    segment = () if pinned else consistent_segment(beta, other)
    return Verdict(point, crossing_angle_deg(gb, go, scales), region, pinned, failing, segment)


def measured_region(
    beta: Model, other: Model, point: Point, measured: tuple[Measured, Measured]
) -> Region | None:
    """The 95 % region once a pair has been measured: centred where the local linear
    model through the measured means meets both targets (the pair moved by
    J⁻¹ (target − mean)), its covariance from each observable's seed sd over √n."""
    gb, go = beta.gradient(point), other.gradient(point)
    region = consistent_region(
        point.mu_s,
        point.mu_r,
        gb,
        go,
        beta.seed_sd / math.sqrt(max(measured[0].n, 1)),
        other.seed_sd / math.sqrt(max(measured[1].n, 1)),
        dof=min(beta.dof, other.dof),
        scales=bound_scales(beta.surrogate.mu_s_bounds, beta.surrogate.mu_r_bounds),
    )
    if region is None:
        return None
    shift = np.linalg.solve(
        np.vstack([gb, go]), [beta.target - measured[0].mean, other.target - measured[1].mean]
    )
    return dataclasses.replace(
        region, mu_s=point.mu_s + float(shift[0]), mu_r=point.mu_r + float(shift[1])
    )


def consistent_segment(beta: Model, other: Model) -> tuple[tuple[float, float], ...]:
    """Along β's valley (for each μs of a grid, the μr nearest its target), the pairs
    where the other observable's prediction lies within 2 of its answer's standard
    errors (and the surrogate's own sd) of its target."""
    (s0, s1), (r0, r1) = beta.surrogate.mu_s_bounds, beta.surrogate.mu_r_bounds
    mu_r = np.linspace(r0, r1, SEARCH_POINTS)
    out = []
    for mu_s in np.linspace(s0, s1, 41):
        mean, _ = beta.surrogate.predict(np.full_like(mu_r, mu_s), mu_r)
        i = int(np.argmin(np.abs(mean - beta.target)))
        if abs(mean[i] - beta.target) > 2.0 * beta.seed_sd / math.sqrt(ANSWER_SEEDS):
            continue  # β's valley does not pass this μs within the bounds
        value, sd = other.surrogate.predict(np.array([mu_s]), np.array([mu_r[i]]))
        band = 2.0 * math.hypot(other.seed_sd / math.sqrt(ANSWER_SEEDS), float(sd[0]))
        if abs(float(value[0]) - other.target) <= band:
            out.append((float(mu_s), float(mu_r[i])))
    return tuple(out)


@dataclass(frozen=True)
class Measured:
    """One observable at the proposal over its seeds, and its tolerance."""

    mean: float
    stderr: float
    n: int
    tolerance: float

    def within(self, target: float) -> bool:
        return self.n > 0 and abs(self.mean - target) <= self.tolerance


def measured_at(records: list[RunRecord], observable: str, model: Model, floor: float) -> Measured:
    """The proposal's mean, its standard error and the tolerance max(floor, 2σ/√n)."""
    values = observed(records, observable)
    error = beta_error(values)
    n = error.n
    tolerance = max(floor, 2.0 * model.seed_sd / math.sqrt(n)) if n else math.nan
    return Measured(error.mean, error.scatter, n, tolerance)
