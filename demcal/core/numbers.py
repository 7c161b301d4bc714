"""The one number parser of the command line: every numeric option and every list of
numbers is read here, by one grammar, with the bound that keeps its work finite.

Python's ``float`` and ``int`` take ``1_460``, `` 7 ``, ``nan`` and ``inf``; a case file
refuses them, so the command line does too. A number is an optional sign, digits with
at most one decimal point and an optional exponent; a list is such numbers separated by
commas, none empty. Each error is a ``ValueError`` whose text is the one line the user
reads (typer turns it into ``Invalid value for '--option': …``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
COUNT = re.compile(r"[+-]?\d+")

# Counts that set the work: seeds at one point (a run each), runs at once, a budget.
MAX_SEEDS = 100
MAX_JOBS = 1024
MAX_GRID_VALUES = 20


def parse_number(text: str, low: float | None = None, high: float | None = None) -> float:
    """A finite decimal number in [low, high] (either bound may be absent)."""
    raw = str(text)
    if not NUMBER.fullmatch(raw):
        raise ValueError(f"{raw!r} is not a number (digits, one '.', an optional exponent)")
    value = float(raw)
    if not math.isfinite(value):
        raise ValueError(f"{raw!r} is not a finite number")
    _within(value, low, high, raw)
    return value


def parse_count(text: str, low: int | None = 1, high: int | None = None) -> int:
    """A whole number in [low, high] (no bounds: the case's own range says, by its key)."""
    raw = str(text)
    if not COUNT.fullmatch(raw):
        raise ValueError(f"{raw!r} is not a whole number")
    value = int(raw)
    _within(value, low, high, raw)
    return value


def parse_numbers(
    text: str,
    low: float | None = None,
    high: float | None = None,
    at_least: int = 1,
    at_most: int = MAX_GRID_VALUES,
) -> tuple[float, ...]:
    """A comma-separated list of distinct numbers, each by `parse_number`."""
    raw = str(text)
    parts = [p.strip() for p in raw.split(",")]
    if not raw.strip() or any(not p for p in parts):
        raise ValueError(f"{raw!r}: give a comma-separated list of numbers, none empty")
    values = tuple(parse_number(p, low, high) for p in parts)
    if len(set(values)) != len(values):
        raise ValueError(f"{raw!r}: each value once (a duplicate is listed)")
    if not at_least <= len(values) <= at_most:
        raise ValueError(f"{raw!r}: give {at_least} to {at_most} values, got {len(values)}")
    return values


def _within(value: float, low: float | None, high: float | None, raw: str) -> None:
    if (low is not None and value < low) or (high is not None and value > high):
        lo = "" if low is None else f"{low:g} ≤ "
        hi = "" if high is None else f" ≤ {high:g}"
        raise ValueError(f"{raw} is out of range: {lo}value{hi}")


def number_parser(low: float | None = None, high: float | None = None) -> Callable[[str], float]:
    """`parse_number` with its bounds, as a typer ``parser``."""
    return lambda text: parse_number(text, low, high)


def count_parser(low: int | None = 1, high: int | None = None) -> Callable[[str], int]:
    """`parse_count` with its bounds, as a typer ``parser``."""
    return lambda text: parse_count(text, low, high)


def check_count(name: str, value: int, low: int, high: int) -> int:
    """``value`` if it is a whole number in [low, high]: the same bound for a count the
    library is handed as for one typed (ValueError naming ``name`` otherwise)."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"{name} {value!r}: a whole number from {low} to {high}")
    return value
