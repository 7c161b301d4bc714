"""valley.csv and valley.png: the valley a calibration traced and checked
(`demcal.calibrate.checks.valley_checks`), drawn over the surrogate's predicted β."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from demcal.calibrate.record.summary import ValleyRecord
from demcal.calibrate.surrogate.valley import (
    Sample,
    Surrogate,
)
from demcal.core.figures import pyplot, save_figure

# valley.png draws the predicted β only where the surrogate's sd is at most this (°): far
# from every run its plane is extrapolated (it has predicted angles over 90° there)
SHOWN_SD_DEG = 3.0


def shown_surface(mean: np.ndarray, sd: np.ndarray) -> np.ma.MaskedArray:
    """The predicted β valley.png draws: clipped to 0–90° (an angle of repose), and
    masked where the predicted sd exceeds SHOWN_SD_DEG."""
    return np.ma.masked_where(sd > SHOWN_SD_DEG, np.clip(mean, 0.0, 90.0))


def write_valley_csv(path: Path, rows: list[ValleyRecord]) -> Path:
    from demcal.core.atomic import write_text_atomic

    frame = pd.DataFrame([r.model_dump() for r in rows], columns=list(ValleyRecord.model_fields))
    write_text_atomic(path, frame.to_csv(index=False, float_format="%.6g"))
    return path


def plot_valley(
    path: Path,
    surrogate: Surrogate | None,
    samples: list[Sample],
    rows: list[ValleyRecord],
    target: float,
) -> Path:
    """The predicted β over the friction plane, the target's line with its μr band, the
    runs it was fitted to, the answer, and the checked valley points."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
    if surrogate is not None:
        _draw_surface(fig, ax, surrogate)
    _draw_valley(ax, [r for r in rows if r.role == "valley"], target)
    ax.scatter(
        [p.mu_s for p in samples], [p.mu_r for p in samples], s=12, c="k", label="runs in the cache"
    )
    _draw_checks(ax, rows)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper right")
    ax.set_xlabel("μs particle–particle")
    ax.set_ylabel("μr particle–particle (case convention)")
    ax.set_title("one angle fixes a line: the pairs predicted to give the target", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def _draw_surface(fig: Any, ax: Any, surrogate: Surrogate) -> None:
    """The predicted β where the surrogate is sure enough; grey where it is not."""
    s = np.linspace(*surrogate.mu_s_bounds, 60)
    r = np.linspace(*surrogate.mu_r_bounds, 60)
    grid_s, grid_r = np.meshgrid(s, r)
    mean, sd = surrogate.predict(grid_s.ravel(), grid_r.ravel())
    surface = shown_surface(mean, sd).reshape(grid_s.shape)
    if surface.count():
        shown = ax.contourf(grid_s, grid_r, surface, levels=14, cmap="viridis", alpha=0.8)
        fig.colorbar(shown, ax=ax, label="predicted β (°)")
    ax.set_facecolor("0.85")  # what is left bare: too far from the runs to predict
    ax.text(
        0.01,
        0.99,
        f"grey: predicted sd over {SHOWN_SD_DEG:g}° (far from the runs)",
        transform=ax.transAxes,
        fontsize=7,
        va="top",
    )


def _draw_valley(ax: Any, valley: list[ValleyRecord], target: float) -> None:
    """The pairs predicted to give the target, with the band of ±2 predicted sd."""
    if not valley:
        return
    mu_s = [r.mu_s_pp for r in valley]
    ax.plot(mu_s, [r.mu_r_pp for r in valley], "w-", lw=2, label=f"predicted β = {target:g}°")
    ax.fill_between(
        mu_s,
        [r.mu_r_pp_low for r in valley],
        [r.mu_r_pp_high for r in valley],
        color="w",
        alpha=0.25,
        label="±2 predicted sd",
    )


def _draw_checks(ax: Any, rows: list[ValleyRecord]) -> None:
    """The answer and each checked valley point, marked by what its runs said."""
    marks = {"answer": ("*", "orange"), "confirmed": ("o", "lime"), "refuted": ("X", "red")}
    for r in rows:
        key = "answer" if r.role == "answer" else r.check
        if key in marks:
            shape, colour = marks[key]
            ax.scatter(
                [r.mu_s_pp],
                [r.mu_r_pp],
                marker=shape,
                s=120,
                c=colour,
                edgecolors="k",
                zorder=5,
                label=key,
            )
