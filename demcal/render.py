"""Pictures of a measured heap: each wall's free-surface profile with its flank fits."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demcal.figures import pyplot, save_figure
from demcal.repose import ReposeResult


def plot_profiles(heap: ReposeResult, path: str | Path, title: str = "") -> Path:
    """A PNG of the front and back profiles: the free surface, the points each flank fit
    kept (inside the height band and the flank), the fitted lines and the angles, so an
    angle can be audited by eye."""
    plt = pyplot()

    path = Path(path)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    low, high = heap.reading.band
    for ax, wall in zip(axes, ("front", "back"), strict=True):
        profile = heap.profiles[wall]
        x = np.array(profile.x_m) * 1e3
        h = np.array(profile.height_m) * 1e3
        ax.step(x, h, where="mid", color="0.5", lw=1, label="free surface")
        band = (h >= low * profile.heap_height_m * 1e3) & (h <= high * profile.heap_height_m * 1e3)
        for side, colour in (("left", "tab:blue"), ("right", "tab:orange")):
            flank = getattr(profile, side)
            kept = band & (x >= flank.x_from_m * 1e3 - 1e-9) & (x <= flank.x_to_m * 1e3 + 1e-9)
            ax.plot(x[kept], h[kept], "o", ms=3, color=colour)
            xs = np.array([flank.x_from_m, flank.x_to_m])
            ax.plot(xs * 1e3, (flank.slope * xs + flank.intercept_m) * 1e3, color=colour, lw=2,
                    label=f"{side} {flank.angle_deg:.1f}° ± {flank.stderr_deg:.1f}")  # fmt: skip
        ax.axhspan(low * profile.heap_height_m * 1e3, high * profile.heap_height_m * 1e3,
                   color="tab:green", alpha=0.07)  # fmt: skip
        ax.set_ylabel(f"{wall} wall: height (mm)")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("x along the plate (mm)")
    fig.suptitle(
        f"{title}  β = {heap.beta:.1f}°  (reading {heap.reading.method}, band "
        f"{low:g}–{high:g} of the heap height)".strip()
    )
    fig.tight_layout()
    return save_figure(fig, path)
