"""The tables of docs/validation.md, from groups of finished runs: β in a named reading
over seeds, differences between settings, Zhou's ranges, and the chains of factors that
explain a gap between demcal and a paper. Pure functions of results: nothing runs here."""

from __future__ import annotations

import csv
import io
import itertools
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import t as student_t

from demcal.core.errors import ReadError
from demcal.core.formatting import cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.measure.uncertainty import beta_error
from demcal.run.result import RunResult

CHORD = "chord"
HALF_PLATE = "half_plate"
FIT = "fit 0.15-0.85"
UPPER_FIT = "fit 0.5-0.9"


@dataclass(frozen=True)
class Measured:
    """β of a group of runs in one reading: the mean over the ok runs that have it, its
    standard error over seeds (NaN below two), their number, the runs asked for, and
    the mean count of grains left on the plate."""

    reading: str
    mean: float
    stderr: float
    n: int
    asked: int
    on_plate: float
    flat: int = 0  # runs that left no heap to read (a free surface under 1.5 d)
    betas: tuple[float, ...] = ()

    @property
    def all_flat(self) -> bool:
        return self.n == 0 and self.asked > 0 and self.flat == self.asked

    def level(self) -> tuple[float, float]:
        """(β, its standard error) with each run that left no heap counted as 0°: the
        ends of Zhou's ranges where his angle is 0° (0 ± 0 when none left a heap)."""
        if not self.flat:
            return self.mean, self.stderr
        if self.all_flat:
            return 0.0, 0.0
        error = beta_error([*self.betas, *([0.0] * self.flat)])
        return error.mean, error.scatter

    def minus(self, other: Measured) -> tuple[float, float]:
        """(Δβ, its standard error) of this group against ``other``."""
        return self.mean - other.mean, math.hypot(self.stderr, other.stderr)

    def effect_bound(self, other: Measured) -> str:
        """What the seeds can say of an effect: ``|Δβ| < x° at 95 %``, x = |Δβ| + t ×
        se (Student's t at n₁ + n₂ − 2 degrees of freedom, Welch's se): a "no effect"
        claim is only as small as this bound; where Δβ ± t se leaves out zero, the
        effect and its 95 % interval instead."""
        delta, error = self.minus(other)
        return difference_bound(delta, error, self.n, other.n, "Δβ", "°")


def difference_bound(delta: float, se: float, n1: int, n2: int, name: str, unit: str) -> str:
    """What two groups' seeds say of the difference ``delta`` ± ``se`` between them: an
    effect with its 95 % interval where Δ ± t se leaves out zero, else the bound
    ``|Δ| < |Δ| + t se`` (Student's t at n₁ + n₂ − 2 degrees of freedom)."""
    dof = n1 + n2 - 2
    if dof < 1 or not math.isfinite(se):
        return "too few seeds to bound it"
    half = float(student_t.ppf(0.975, dof)) * se
    seeds = f"({n1} and {n2} seeds)"
    if abs(delta) > half:  # the interval leaves out zero: an effect, not a bound
        low, high = delta - half, delta + half
        return f"an effect: {name} from {low:+.1f} to {high:+.1f}{unit} at 95 % {seeds}"
    return f"|{name}| < {abs(delta) + half:.1f}{unit} at 95 % {seeds}"


def measured(results: list[RunResult], reading: str, angle: str = "beta") -> Measured:
    """β (or another of `demcal.measure.repose.ANGLE_KEYS`, ``angle``) of ``results`` in
    ``reading`` (a name from `demcal.measure.repose.reading_name`)."""
    betas, plate = [], []
    flat = sum(1 for r in results if r.failure == "no_heap")
    for r in results:
        angles = (r.readings or {}).get(reading) if r.ok else None
        value = getattr(angles, angle) if angles is not None else None
        if value is not None:
            betas.append(value)
            plate.append(r.n_on_plate or 0)
    error = beta_error(betas)
    return Measured(
        reading,
        error.mean,
        error.scatter,
        error.n,
        len(results),
        float(np.mean(plate)) if plate else math.nan,
        flat,
        tuple(betas),
    )


@dataclass(frozen=True)
class ZhouRange:
    """One row of zhou2002_dem_parameters.csv: β at the ends of his range (°), or for a
    flat row ("27 +- 1") its level and half-band."""

    symbol: str
    variable: str
    value_range: str
    low_deg: float
    high_deg: float
    flat_band_deg: float | None

    @property
    def change_deg(self) -> float:
        return self.high_deg - self.low_deg


ZHOU_COLUMNS = ("symbol", "variable", "angle_range_deg")
_ANGLE = r"(\d+(?:\.\d+)?)"


def zhou_ranges(path: Path, needed: Iterable[str] = ()) -> dict[str, ZhouRange]:
    """Zhou's angle ranges by symbol: ``a to b`` (β from a to b over the range) or
    ``a +- b`` (flat within ±b); rows without an angle range are left out. ReadError
    naming the file if it is no such table, or lacks a range of a symbol in
    ``needed`` (checked before any run, so that nothing runs for a table that fails)."""
    out = {}
    text = read_text(path, "Zhou's parameter table", MAX_TABLE_BYTES)
    with io.StringIO(text, newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in ZHOU_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ReadError(
                f"{path}: not Zhou's parameter table: no column {', '.join(missing)} "
                f"(it needs {', '.join(ZHOU_COLUMNS)})"
            )
        for row in reader:
            text = (row.get("angle_range_deg") or "").strip()
            common = (row["symbol"] or "", row["variable"] or "", row.get("range") or "")
            if ends := re.fullmatch(rf"{_ANGLE}\s*to\s*{_ANGLE}", text):
                out[common[0]] = ZhouRange(*common, float(ends[1]), float(ends[2]), None)
            elif flat := re.fullmatch(rf"{_ANGLE}\s*\+-\s*{_ANGLE}", text):
                level = float(flat[1])
                out[common[0]] = ZhouRange(*common, level, level, float(flat[2]))
    absent = [symbol for symbol in needed if symbol not in out]
    if absent:
        raise ReadError(
            f"{path}: Zhou's table lacks an angle range (angle_range_deg 'a to b' or "
            f"'a +- b') for {', '.join(absent)}"
        )
    return out


@dataclass(frozen=True)
class Magnitude:
    """demcal's change of β over one of Zhou's ranges, beside his."""

    zhou: ZhouRange
    low: Measured
    high: Measured

    @property
    def change(self) -> tuple[float, float]:
        """demcal's change over the range (an end with no heap at all counts as 0°)."""
        (high, e_high), (low, e_low) = self.high.level(), self.low.level()
        return high - low, math.hypot(e_high, e_low)

    @property
    def ratio(self) -> float:
        """demcal's change over Zhou's (NaN for his flat rows)."""
        if self.zhou.flat_band_deg is not None or self.zhou.change_deg == 0:
            return math.nan
        return self.change[0] / self.zhou.change_deg

    @property
    def verdict(self) -> str:
        """For a flat row: whether demcal's change stays within twice his band; for a
        trend, whether the sign agrees (the ratio says by how much)."""
        delta, error = self.change
        if not math.isfinite(delta):
            end = self.low if not math.isfinite(self.low.level()[0]) else self.high
            return f"no angle at an end: {end.asked - end.n} of {end.asked} runs failed"
        if self.zhou.flat_band_deg is not None:
            flat = abs(delta) <= 2.0 * self.zhou.flat_band_deg + 2.0 * error
            return "flat, as Zhou's" if flat else "not flat"
        same = math.copysign(1.0, delta) == math.copysign(1.0, self.zhou.change_deg)
        return (
            "same sign"
            if same and abs(delta) > 2.0 * error
            else ("opposite sign" if abs(delta) > 2.0 * error else "within the noise")
        )


@dataclass(frozen=True)
class Step:
    """One link of a chain: the factor changed, the setting after it, and β there."""

    factor: str
    setting: str
    beta: Measured
    # False for a factor that does not apply (nothing to convert, the same reading):
    # it contributes exactly 0, not the noise of comparing a group with itself
    changes: bool = True


@dataclass(frozen=True)
class Link:
    factor: str
    setting: str
    beta: float
    delta: float
    delta_error: float


def chain(steps: list[Step], published_deg: float) -> tuple[list[Link], float]:
    """Each step's measured contribution (β after it minus β before it, with the
    combined standard error), and the residual: the published value minus the last β,
    what no step measured. The contributions and the residual add up to the gap between
    the first step and the published value."""
    links = [Link(steps[0].factor, steps[0].setting, steps[0].beta.mean, math.nan, math.nan)]
    for before, after in itertools.pairwise(steps):
        delta, error = after.beta.minus(before.beta) if after.changes else (0.0, 0.0)
        links.append(Link(after.factor, after.setting, after.beta.mean, delta, error))
    return links, published_deg - steps[-1].beta.mean


@dataclass(frozen=True)
class Observed:
    """One of the run's other numbers (`demcal.measure.bed.OBSERVABLES`) over seeds."""

    name: str
    mean: float
    stderr: float
    n: int


def bed_values(results: list[RunResult], name: str) -> list[float]:
    """One of the run's other numbers (`demcal.measure.bed`) over its ok runs."""
    return [float(getattr(r.bed, name)) for r in results if r.ok and r.bed is not None]


def observed(results: list[RunResult], name: str) -> Observed:
    """The mean and standard error over the ok runs of one of a run's other numbers."""
    error = beta_error(bed_values(results, name))
    return Observed(name, error.mean, error.scatter, error.n)


# The rule for a "demcal − thesis" gap: the thesis's numbers are single runs that it
# states to ±5.16 % (docs/flowbox.md, 'Uncertainty'); taken as one standard deviation
# of its number, it adds in quadrature to demcal's standard error over seeds.
GAP_RULE = (
    "A gap's ± combines demcal's standard error over seeds and the thesis's own stated "
    "±5.16 % of its single run (taken as one standard deviation), in quadrature."
)


def gap_with_scatter(measured: Measured, published: float, thesis_fraction: float) -> str:
    """``demcal − thesis ± combined (se s, thesis t)`` for a table cell (GAP_RULE)."""
    if not math.isfinite(measured.mean):
        return cell(math.nan)
    thesis_sd = thesis_fraction * published
    se = measured.stderr if math.isfinite(measured.stderr) else 0.0
    both = math.hypot(se, thesis_sd)
    return (
        f"{measured.mean - published:+.1f} ± {both:.1f} (se {cell(measured.stderr, '.1f')}, "
        f"thesis {thesis_sd:.1f})"
    )
