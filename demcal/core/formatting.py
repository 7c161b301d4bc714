"""How numbers are written in tables and messages: one rule for every report."""

from __future__ import annotations

import math
import numbers
from typing import Any

MISSING = "—"


def cell(value: Any, spec: str = ".2f") -> str:
    """A table cell: a float in `spec`, an integer as is, other values as text.

    None, NaN and ±inf (no measurement) read as an em dash, never as "nan".
    """
    if value is None:
        return MISSING
    if isinstance(value, numbers.Integral):  # bools and counts: never "3.00"
        return str(value)
    if isinstance(value, numbers.Real):
        number = float(value)
        return format(number, spec) if math.isfinite(number) else MISSING
    return str(value)


def with_interval(value: float, half_width: float | None) -> str:
    """``value ± half_width`` to the digits the interval supports (two significant in
    the half-width, the value to the same place): ``0.317 ± 0.031``, ``1.2e-04 ±
    2.1e-05``. Without an interval, three significant digits."""
    if half_width is None or not math.isfinite(half_width) or half_width <= 0:
        return f"{value:.3g}"
    place = math.floor(math.log10(half_width)) - 1  # the last digit kept
    if -6 <= place <= 0 and abs(value) >= 1e-3:
        decimals = -place
        return f"{value:.{decimals}f} ± {half_width:.{decimals}f}"
    digits = max(1, math.floor(math.log10(abs(value))) - place + 1) if value else 1
    return f"{value:.{digits - 1}e} ± {half_width:.1e}"
