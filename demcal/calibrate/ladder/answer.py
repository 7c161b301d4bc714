"""What a converged calibration states of β, and in which words.

An answer states β with a 95 % interval (`demcal.measure.uncertainty.interval_half_width`):
from its own seeds and the seed sd σ pooled near the target, or from a local model
over every run around it (the surrogate's posterior, `demcal.calibrate.surrogate.model`) where
that model is at least as sure as a confirmation's seeds would be. Its tolerance is
max(tolerance_deg, 2σ/√n); one wider than twice the case's tolerance_deg is named, with
the seeds a pair would need to reach that floor. Whether such intervals hold is
measured in `benchmarks/bench_ladder_noise.py` (`demcal.calibrate.surrogate.coverage`).
"""

from __future__ import annotations

import math

from demcal.calibrate.ladder.rungs import StatedBeta, Stats
from demcal.measure.uncertainty import interval_half_width

# A tolerance wider than this many times the case's tolerance_deg is named in a warning.
WIDE_TOLERANCE_FACTOR = 2.0


def seeds_to_floor(seed_sd: float, floor_deg: float) -> int:
    """The seeds at one pair for 2σ/√n to reach ``floor_deg`` (the case's tolerance_deg)."""
    return max(1, math.ceil((2.0 * seed_sd / floor_deg) ** 2))


def stated_by_seeds(stats: Stats, seed_sd: float, dof: int, floor_deg: float) -> StatedBeta:
    """β over the pair's own seeds, its interval from the pooled σ and the flank fits."""
    half = interval_half_width(seed_sd, stats.n, dof, stats.error.fit)
    return StatedBeta(
        stats.beta, half, f"{stats.n} seeds", seed_sd, seeds_to_floor(seed_sd, floor_deg)
    )


def stated_by_local_model(
    mean: float, sd: float, runs: int, seed_sd: float, dof: int, floor_deg: float
) -> StatedBeta:
    """β from a local model over ``runs`` runs: its posterior mean ± t sd, Student's t at
    the pooled scatter's degrees of freedom (the model's noise is that estimated σ)."""
    return StatedBeta(
        mean,
        interval_half_width(sd, 1, dof),
        f"a local model over {runs} runs",
        seed_sd,
        seeds_to_floor(seed_sd, floor_deg),
    )


def accept_local(
    found: tuple[float, float, int],
    seeds: int,
    seed_sd: float,
    dof: int,
    floor_deg: float,
    target: float,
    tolerance: float,
) -> StatedBeta | None:
    """What to state for an answer from a local model's ``found`` (mean, sd, runs), when
    its 95 % interval is no wider than the one a confirmation with ``seeds`` seeds would
    state and its β lies within that confirmation's ``tolerance`` (the ladder's
    max(floor, 2σ/√seeds)); else None (the seeds then decide)."""
    mean, sd, runs = found
    stated = stated_by_local_model(mean, sd, runs, seed_sd, dof, floor_deg)
    if stated.half_width_deg > interval_half_width(seed_sd, seeds, dof):
        return None
    if abs(mean - target) > tolerance:
        return None
    return stated


def converged_message(stated: StatedBeta, target: float, tolerance: float) -> str:
    """The status line: "β = 35.2 ± 0.6° (5 seeds, 95 %), within the 0.9° tolerance
    of 35°", then what the tolerance is."""
    return (
        f"β = {stated.beta:.1f} ± {stated.half_width_deg:.1f}° ({stated.basis}, 95 %), "
        f"within the {tolerance:.1f}° tolerance of {target:g}° (the floor or 2σ/√n, "
        f"σ = {stated.seed_sd_deg:.2f}° pooled over the seeds near it)"
    )


def wide_tolerance(stated: StatedBeta, tolerance: float, floor_deg: float) -> list[str]:
    """A warning when the tolerance is wider than WIDE_TOLERANCE_FACTOR × tolerance_deg."""
    if tolerance <= WIDE_TOLERANCE_FACTOR * floor_deg:
        return []
    return [
        f"converged wide: the tolerance {tolerance:.2f}° is more than "
        f"{WIDE_TOLERANCE_FACTOR:g}× the case's tolerance_deg {floor_deg:g}°, set by the "
        f"seed scatter σ = {stated.seed_sd_deg:.2f}°; reaching {floor_deg:g}° would take "
        f"{stated.seeds_to_floor} seeds at one pair (calibration.confirm_seeds)"
    ]


def unreachable_message(direction: int, bounds: str, target: float, reached: str) -> str:
    """Why a ladder stopped short of ``target``: which bounds bind, what it reached, and
    (going up) what else the thesis moved when friction alone was not enough (Table 4.17)."""
    which = "upper" if direction > 0 else "lower"
    others = (
        "; the thesis also moved μr_pw (0.1 → 0.4) and the restitution (0.5 → 0.25) "
        "to reach its steeper shapes; widen the bounds (calibration.mu_s_max, "
        "calibration.mu_r_max) or change those in the case"
        if direction > 0
        else ""
    )
    return (
        f"the {which} bounds ({bounds}) bind: the ladder stops "
        f"{'below' if direction > 0 else 'above'} {target:g}°; reached there: {reached}{others}"
    )
