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
