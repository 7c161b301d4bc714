"""The picture of a shear-cell run: τ/σn against the shear displacement, with the
steady window, μ_eff and the peak (docs/shear_cell.md, 'What a run reports'), and σn
on the lid beneath it, from the result alone."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demcal.core.figures import pyplot, save_figure
from demcal.measure.shear import ShearNumbers


def plot_shear(numbers: ShearNumbers, path: str | Path, diameter_m: float, title: str = "") -> Path:
    """A PNG of τ/σn (top) and σn (bottom) against the travel in grain diameters."""
    plt = pyplot()
    curve = numbers.curve
    travel_d = np.asarray(curve.travel_m) / diameter_m
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(8, 5.5), dpi=110, sharex=True, height_ratios=(2, 1)
    )
    low, high = (w / diameter_m for w in numbers.window_m)
    top.plot(travel_d, curve.friction, color="tab:blue", lw=1, label="τ/σn")
    top.axvspan(low, high, color="tab:blue", alpha=0.08, label="steady window")
    mu, se = numbers.steady_friction, numbers.steady_friction_se
    top.hlines(mu, low, high, color="tab:red", lw=2, label=f"μ_eff = {mu:.3f} ± {se:.3f}")
    top.plot(
        numbers.peak_travel_m / diameter_m,
        numbers.peak_friction,
        "v",
        color="k",
        label=f"peak {numbers.peak_friction:.3f}",
    )
    top.set_ylabel("τ / σn")
    top.set_ylim(bottom=0.0)
    top.legend(loc="lower right", fontsize=8)
    top.set_title(title or "shear cell")
    bottom.plot(travel_d, np.asarray(curve.normal_stress_pa) / 1e3, color="0.3", lw=1)
    bottom.axhline(
        numbers.target_normal_stress_pa / 1e3, color="0.6", ls="--", lw=1, label="lid's target"
    )
    bottom.set_ylabel("σn on the lid (kPa)")
    bottom.set_xlabel("shear displacement (grain diameters)")
    bottom.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)
