"""Matplotlib without a display, and figures written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from demcal.core.atomic import write_through_temporary


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display needed), imported on first use."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path) -> Path:
    """Save ``fig`` as a PNG through a temporary name and a rename; close it."""
    try:
        return write_through_temporary(path, fig.savefig)
    finally:
        pyplot().close(fig)
