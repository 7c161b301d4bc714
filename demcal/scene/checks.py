"""Numerical soundness checks of a case before it runs and of a run after it ended.

Each check is a number with a warning and a failure limit (higher is worse) and a
verdict; a run that fails a check reports no angle. The limits follow DEM practice:
a time step of a fraction of the Rayleigh time (10–40 % in O'Sullivan & Bray 2004; Li,
Xu & Thornton 2005; demcal warns above 50 %, and above 40 % for a static friction over
1, where 50 % blew a run up)
and well under the Hertz contact time, travel per step below half the
neighbour skin (LIGGGHTS rebuilds its lists at half-skin displacement), and overlaps
of at most a percent or two of the radius for a soft-sphere heap at rest.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from demcal.physics.contact_mechanics import free_fall_speed
from demcal.scene.contact import Contact
from demcal.scene.plan import Scene

Verdict = Literal["pass", "warn", "fail"]
# Kinetic energy per sphere above this multiple of what the fall can give (m g over
# box height + catch depth) means the integration is creating energy.
ENERGY_BLOWUP_FACTOR = 2.0
# Warn above this time step in Rayleigh times (see rayleigh_warn).
RAYLEIGH_WARN = 0.5
# ... and above this one when a static friction exceeds HIGH_FRICTION.
RAYLEIGH_WARN_HIGH_FRICTION = 0.4
HIGH_FRICTION = 1.0


@dataclass(frozen=True)
class Check:
    """One check: its value, limits and verdict."""

    name: str
    value: float
    warn_above: float
    fail_above: float
    verdict: Verdict
    detail: str

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def check(name: str, value: float, warn_above: float, fail_above: float, detail: str) -> Check:
    """Grade ``value`` against its limits."""
    verdict: Verdict = "fail" if value > fail_above else "warn" if value > warn_above else "pass"
    return Check(name, float(value), warn_above, fail_above, verdict, detail)


def rayleigh_warn(contact: Contact) -> float:
    """The time step, in Rayleigh times, above which a case is warned. The fidelity
    studies found β within the seed scatter of 0.2 T_R up to 0.6 T_R
    (docs/fidelity_glass_spheres.md, docs/fidelity_thesis_spheres.md); 0.5 T_R ran to
    rest at the corner of the default bounds (μs 1 / 1, μr 0.4 / 0.4, 2 seeds) and at a
    48.4° answer (3 seeds), but lost atoms at μs 1.35 / μs_pw 2.03, where 0.4 T_R ran
    (2 of 2 seeds each): a stuck tangential spring coupled to the
    grain's rotation oscillates faster than the normal contact, and high friction keeps
    more contacts stuck. At the bound corners on the reference material
    (docs/time_step.md, 3 seeds each) 0.5 T_R stayed within the careful setting's
    scatter while 0.6 T_R lost atoms at μs 1 / 1, μr 0.4 / 0.4 and read 2.5° low at
    μs 0.05, μr 0.4: the default stays 0.5."""
    if max(contact.friction_pp, contact.friction_pw) > HIGH_FRICTION:
        return RAYLEIGH_WARN_HIGH_FRICTION
    return RAYLEIGH_WARN


def time_step_checks(
    time_step_s: float, rayleigh_s: float, hertz_s: float, rayleigh_warn_at: float, impact: str
) -> list[Check]:
    """The time step against the smallest sphere's Rayleigh time and against the Hertz
    contact time of the hardest impact (``impact`` says which), for every scene."""
    return [
        check(
            "time step / Rayleigh time",
            time_step_s / rayleigh_s,
            rayleigh_warn_at,
            0.8,
            f"Δt {time_step_s:.3g} s, Rayleigh time {rayleigh_s:.3g} s of the smallest sphere",
        ),
        check(
            "time step / Hertz contact time",
            time_step_s / hertz_s,
            # five steps or more resolve the hardest impact of the fill (0.5 T_R is 0.19
            # Hertz times on the reference case)
            0.2,
            0.5,
            f"contact time {hertz_s:.3g} s {impact}",
        ),
    ]


def pre_run_checks(scene: Scene, bed_volume_m3: float) -> list[Check]:
    """Checks of a planned run: time step, travel per step, how full the bed will be."""
    impact = free_fall_speed(scene.fill_region.z_max - scene.box.plate_z)
    grains = scene.count * scene.grain.volume_m3
    fill = scene.fill_region
    fill_volume = (fill.x_max - fill.x_min) * (fill.y_max - fill.y_min) * (fill.z_max - fill.z_min)
    return [
        *time_step_checks(
            scene.time_step_s,
            scene.rayleigh_time_s,
            scene.hertz_time_s,
            rayleigh_warn(scene.contact),
            f"at the fill's impact speed {impact:.2f} m/s",
        ),
        check(
            "travel per step / half skin",
            impact * scene.time_step_s / (scene.skin_m / 2.0),
            0.5,
            1.0,
            f"{impact:.2f} m/s × Δt against a skin of {scene.skin_m * 1e3:.2g} mm",
        ),
        check(
            "solid fraction of the bed",
            grains / bed_volume_m3,
            0.58,
            0.64,
            "grain volume over the bed (random close packing 0.64)",
        ),
        check(
            "solid fraction of the fill region",
            grains / fill_volume,
            # a packed bed is meant to be dense: its batches top the layer up as it settles
            0.5 if scene.stages.packed_bed else 0.35,
            0.55,
            "grains inserted in batches into this region; above ~0.55 they cannot all find room",
        ),
    ]


def post_run_checks(
    scene: Scene,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    peak_ke_per_atom_j: float,
    escaped: int | None,
    body: np.ndarray | None = None,
) -> list[Check]:
    """Checks of a finished run from its final state and its log's figures.

    ``peak_ke_per_atom_j`` is the largest kinetic energy per sphere the log showed;
    ``body`` the clump id of each sphere (spheres of one clump overlap by design).
    """
    r_mean = float(np.mean(radius)) if len(radius) else scene.radius_m
    overlap = max_overlap(x, y, z, radius, body)
    b = scene.box
    # how deep a sphere reaches into a wall of the box (the plate is a mesh, left out)
    inside_walls = np.concatenate(
        [
            (b.y_front - (y - radius)),
            ((y + radius) - b.y_back),
            (b.x_min - (x - radius)),
            ((x + radius) - b.x_max),
        ]
    )
    penetration = float(inside_walls.max()) if len(inside_walls) else 0.0
    return [
        overlap_check(overlap, r_mean, "of the final state"),
        check(
            "deepest wall penetration / radius",
            max(penetration, 0.0) / r_mean,
            0.02,
            0.1,
            "how far a sphere reaches through a side, front or back wall",
        ),
        check(
            "peak kinetic energy / fall energy",
            peak_ke_per_atom_j / scene.fall_energy_per_atom_j,
            0.5,
            ENERGY_BLOWUP_FACTOR,
            "kinetic energy per grain over m g (box height + catch depth): more means energy "
            "was created",
        ),
        check(
            "grains escaped the box",
            float(escaped or 0),
            0.0,
            0.0,
            "grains outside the walls at the end (a real escape, not a drained grain)",
        ),
    ]


def overlap_check(overlap_m: float, radius_m: float, where: str) -> Check:
    """The largest overlap of two spheres of different grains over their radius: a
    soft-sphere packing at rest overlaps by a percent or two of it."""
    return check(
        "largest overlap / radius",
        overlap_m / radius_m,
        0.02,
        0.1,
        f"{overlap_m * 1e6:.3g} µm between two spheres {where}",
    )


def max_overlap(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    radius: np.ndarray,
    body: np.ndarray | None = None,
) -> float:
    """The largest overlap r_i + r_j − |p_i − p_j| of two spheres of different grains (m),
    0 if none touch."""
    if len(x) < 2:
        return 0.0
    points = np.column_stack([x, y, z])
    from scipy.spatial import cKDTree  # here, not at the top: only a finished run needs it

    pairs = cKDTree(points).query_pairs(2.0 * float(radius.max()), output_type="ndarray")
    if body is not None and len(pairs):
        pairs = pairs[body[pairs[:, 0]] != body[pairs[:, 1]]]
    if len(pairs) == 0:
        return 0.0
    gap = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    return float(max((radius[pairs[:, 0]] + radius[pairs[:, 1]] - gap).max(), 0.0))


def worst(checks: list[Check]) -> Verdict:
    """The worst verdict of a list of checks."""
    verdicts = {c.verdict for c in checks}
    return "fail" if "fail" in verdicts else "warn" if "warn" in verdicts else "pass"
