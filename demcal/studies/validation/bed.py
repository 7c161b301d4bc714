"""The bed's convergence section of docs/validation.md: the settled bed's bulk density
and porosity of thesis_spheres against the time step and the fill, and the sampling
error of the central region's reading against the seed scatter."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from demcal.core.formatting import cell
from demcal.measure.bed import SAMPLE_POINTS, sampling_stderr
from demcal.measure.uncertainty import beta_error
from demcal.run.result import RunResult
from demcal.studies.validation.plan import BED_SETTINGS, TIME_STEP_SETTING
from demcal.studies.validation.tables import CHORD, FIT, bed_values, difference_bound, measured
from demcal.studies.validation.zhou import NOT_RUN

DEFAULT = "thesis epsd2"  # thesis_spheres as packaged: 0.5 Rayleigh times, rained
SHOWN = {
    DEFAULT: "0.5 Rayleigh times, rain (the default)",
    "thesis bed dt 0.3": "0.3 Rayleigh times, rain",
    "thesis bed dt 0.2": "0.2 Rayleigh times, rain (the careful step)",
    "thesis bed pack": "0.5 Rayleigh times, pack",
}


def _against(values: list[float], default: list[float]) -> str:
    """``Δ ± se; |Δ| < x at 95 %`` of one setting's mean against the default's (Welch's
    se, Student's t at n₁ + n₂ − 2 degrees of freedom)."""
    a, b = beta_error(values), beta_error(default)
    delta, se = a.mean - b.mean, math.hypot(a.scatter, b.scatter)
    return f"{delta:+.1f} ± {se:.1f}; {difference_bound(delta, se, a.n, b.n, 'Δ', '')}"


def bed_convergence_lines(runs: Mapping[str, list[RunResult]]) -> list[str]:
    """Section: the bed's numbers against time step, fill and sampling."""
    lines = [
        "",
        "## The bed's numbers converge",
        "",
        "The settled bed of thesis_spheres just before the gates open (`demcal.measure.bed`): "
        "the central region's bulk density (its solid fraction read at "
        f"{SAMPLE_POINTS:,} random points) and the whole bed's (its mass over the volume under "
        "its mean free surface: no sampling), at the fidelity study's time steps and both "
        "fills, epsd2, mean ± standard error over seeds. Made by: `demcal run "
        "thesis_spheres --seed S` with `--set run.time_step_fraction=0.3` (or 0.2) or "
        "`--set run.bed=pack`.",
        "",
        "| setting | n | central bulk density (kg/m³) | − default (kg/m³) | whole bed (kg/m³) | "
        "− default (kg/m³) | central porosity |",
        "|---|---|---|---|---|---|---|",
    ]
    default = runs.get(DEFAULT, [])
    central0 = bed_values(default, "bed_bulk_density_kg_m3")
    whole0 = bed_values(default, "bed_bulk_density_whole_kg_m3")
    for name in (DEFAULT, *BED_SETTINGS):
        results = runs.get(name, [])
        central = bed_values(results, "bed_bulk_density_kg_m3")
        whole = bed_values(results, "bed_bulk_density_whole_kg_m3")
        if not central:
            lines.append(f"| {SHOWN[name]} | 0 of {len(results)} | {NOT_RUN} | | | | |")
            continue
        c, w = beta_error(central), beta_error(whole)
        porosity = beta_error(bed_values(results, "bed_porosity"))
        first = name == DEFAULT
        lines.append(
            f"| {SHOWN[name]} | {c.n} | {cell(c.mean, '.1f')} ± {cell(c.scatter, '.1f')} | "
            f"{'—' if first else _against(central, central0)} | "
            f"{cell(w.mean, '.1f')} ± {cell(w.scatter, '.1f')} | "
            f"{'—' if first else _against(whole, whole0)} | "
            f"{cell(porosity.mean, '.4f')} ± {cell(porosity.scatter, '.4f')} |"
        )
    lines += _sampling_lines(default) + _time_step_lines(runs)
    return lines


def _time_step_lines(runs: Mapping[str, list[RunResult]]) -> list[str]:
    """β itself at the careful time step against the default's, in the chord and the fit
    (the "no effect" a user relies on when taking the faster default)."""
    careful, default = runs.get(TIME_STEP_SETTING, []), runs.get(DEFAULT, [])
    parts = []
    for reading in (CHORD, FIT):
        a, b = measured(careful, reading), measured(default, reading)
        if not (a.n and b.n):
            return ["", f"β at 0.2 against 0.5 Rayleigh times: {NOT_RUN}."]
        delta, se = a.minus(b)
        parts.append(f"{reading} {delta:+.2f} ± {se:.2f}° ({a.effect_bound(b)})")
    return [
        "",
        "β at 0.2 against 0.5 Rayleigh times (the careful step against the default): "
        + "; ".join(parts)
        + ".",
    ]


def _sampling_lines(default: list[RunResult]) -> list[str]:
    """The central reading's own sampling error against the seed scatter."""
    ok = [r for r in default if r.ok and r.bed is not None]
    if len(ok) < 2:
        return []
    density = ok[0].case.particles.density_kg_m3
    solid = float(np.mean([1.0 - r.bed.bed_porosity for r in ok if r.bed is not None]))
    sampling = sampling_stderr(solid) * density
    seed_sd = beta_error(bed_values(ok, "bed_bulk_density_kg_m3")).sd
    share = (sampling / seed_sd) ** 2 if seed_sd > 0 else math.nan
    return [
        "",
        f"Sampling: a central reading at {SAMPLE_POINTS:,} points carries a standard error "
        f"of √(φ(1 − φ)/N) ρ_s = {sampling:.1f} kg/m³ (φ = {solid:.3f}; each point is solid "
        f"with probability φ), against a seed-to-seed sd of {cell(seed_sd, '.1f')} kg/m³ at "
        f"the default: {cell(100 * share, '.0f')} % of that variance is the sampling's, the "
        "rest the packings'. The whole bed's number has no sampling error; where it and the "
        "central one agree on a setting's change, the change is the bed's, not the reading's.",
    ]
