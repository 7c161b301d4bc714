"""One friction pair, the one form it has everywhere: the ladder's rungs, the
surrogate's samples, the journal's lines, the summary and the reports.

A pair is quantised to six significant digits when it is made (`Point.of`): a replayed
point renders the same deck to the letter, and two pairs that came through JSON are
compared by their quantised values or their `key`, never as raw floats.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TypeVar

SIGNIFICANT_DIGITS = 6

Item = TypeVar("Item")
Value = TypeVar("Value")


def quantised(value: float) -> float:
    """``value`` to `SIGNIFICANT_DIGITS` significant digits (the one quantiser)."""
    return float(f"{value:.{SIGNIFICANT_DIGITS}g}")


@dataclass(frozen=True)
class Point:
    """A particle–particle friction pair (μr in the case's own convention)."""

    mu_s: float
    mu_r: float

    @classmethod
    def of(cls, mu_s: float, mu_r: float) -> Point:
        return cls(quantised(mu_s), quantised(mu_r))

    def key(self) -> str:
        """The pair as text, as the journal and the run cache name it."""
        return f"{self.mu_s:.{SIGNIFICANT_DIGITS}g}/{self.mu_r:.{SIGNIFICANT_DIGITS}g}"


def group_by_point(
    items: Iterable[Item], point: Callable[[Item], Point], value: Callable[[Item], Value]
) -> dict[Point, list[Value]]:
    """The values of ``items`` grouped by their pair, pairs and values in first-seen
    order (the one group-by-pair: seed scatter, surrogate samples, journal runs)."""
    groups: dict[Point, list[Value]] = {}
    for item in items:
        groups.setdefault(point(item), []).append(value(item))
    return groups
