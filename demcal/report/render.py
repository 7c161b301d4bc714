"""Pictures of a measured heap: each wall's free-surface profile with its flank fits
(matplotlib), and the heap itself with the fitted flanks drawn on it (pyvista)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from demcal.core.atomic import write_through_temporary
from demcal.core.errors import DemcalError, ReadError
from demcal.core.figures import pyplot, save_figure
from demcal.core.output_paths import output_file
from demcal.measure.dump import Snapshot, read_final_snapshot
from demcal.measure.flanks import Flank, WallProfile
from demcal.measure.repose import Frame, ReposeResult
from demcal.measure.ruler import Reading
from demcal.report.scene3d import grains_mesh, pyvista, sphere_glyphs
from demcal.report.shear_plot import plot_shear
from demcal.run.result import RunResult
from demcal.run.rundir import FINAL_DUMP, RunDir
from demcal.scene.plan import Scene, plan_scene


def plot_profiles(
    heap: ReposeResult,
    path: str | Path,
    title: str = "",
    plate_x_m: tuple[float, float] | None = None,
) -> Path:
    """A PNG of the front and back profiles and the lines of the heap's own reading (the
    title's): for a fit, the points each flank fit kept (inside the height band and the
    flank) and the fitted lines; for a chord or the half-plate chord, the chord from the
    plate's end (``plate_x_m``, m) — each labelled with the angle that reading gives, so
    an angle can be audited by eye."""
    plt = pyplot()

    path = Path(path)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    low, high = heap.reading.band
    method = heap.reading.method
    for ax, wall in zip(axes, ("front", "back"), strict=True):
        profile = heap.profiles[wall]
        x = np.array(profile.x_m) * 1e3
        h = np.array(profile.height_m) * 1e3
        ax.step(x, h, where="mid", color="0.5", lw=1, label="free surface")
        band = (h >= low * profile.heap_height_m * 1e3) & (h <= high * profile.heap_height_m * 1e3)
        for side, colour in (("left", "tab:blue"), ("right", "tab:orange")):
            angle = getattr(heap, f"beta_{side}_{wall}")
            if method == "fit" or plate_x_m is None:  # the fit's own line
                flank = getattr(profile, side)
                kept = band & (x >= flank.x_from_m * 1e3 - 1e-9) & (x <= flank.x_to_m * 1e3 + 1e-9)
                ax.plot(x[kept], h[kept], "o", ms=3, color=colour)
                ends = _fit_line(flank, 0.0)
                label = f"{side} {angle:.1f}° ± {flank.stderr_deg:.1f} (fit)"
            else:
                ends = flank_line(heap.reading, profile, side, 0.0, *plate_x_m)
                label = f"{side} {angle:.1f}° ({method})"
            xs, zs = (np.array(values) * 1e3 for values in zip(*ends, strict=True))
            ax.plot(xs, zs, color=colour, lw=2, label=label)
        if method == "fit":
            ax.axhspan(
                low * profile.heap_height_m * 1e3,
                high * profile.heap_height_m * 1e3,
                color="tab:green",
                alpha=0.07,
            )
        ax.set_ylabel(f"{wall} wall: height (mm)")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("x along the plate (mm)")
    band_text = f", band {low:g}–{high:g} of the heap height" if method == "fit" else ""
    fig.suptitle(f"{title}  β = {heap.beta:.1f}°  (reading {method}{band_text})".strip())
    fig.tight_layout()
    return save_figure(fig, path)


def flank_line(
    reading: Reading, profile: WallProfile, side: str, plate_z: float, x_min: float, x_max: float
) -> list[tuple[float, float]]:
    """The (x, z) ends of the line a flank was read by: its fit over the kept points, or
    for the chord, plate edge to crest; for the half-plate chord, plate edge to the
    crest's height over the plate's centre."""
    if reading.method == "half_plate":
        top, middle = plate_z + profile.heap_height_m, (x_min + x_max) / 2.0
        return (
            [(x_min, plate_z), (middle, top)]
            if side == "left"
            else [(middle, top), (x_max, plate_z)]
        )
    if reading.method == "chord":
        top = plate_z + profile.heap_height_m
        if side == "left":
            return [(x_min, plate_z), (profile.crest_from_m, top)]
        return [(profile.crest_to_m, top), (x_max, plate_z)]
    return _fit_line(getattr(profile, side), plate_z)


def _fit_line(flank: Flank, plate_z: float) -> list[tuple[float, float]]:
    """The (x, z) ends of a flank's fitted line, over the points it kept."""
    return [
        (x, plate_z + flank.slope * x + flank.intercept_m) for x in (flank.x_from_m, flank.x_to_m)
    ]


def plate_ends(frame: Frame) -> tuple[float, float]:
    """The plate's two ends along x (m), where a chord starts."""
    return frame.plate_x_min, frame.plate_x_max


# Pixels across the heap picture; its height follows the heap's proportions.
HEAP_PICTURE_WIDTH_PX = 1600
FRONT_COLOUR, BACK_COLOUR = "#d62728", "#1f77b4"


def pile_top_m(snapshot: Snapshot, plate_z: float, least_m: float) -> float:
    """How high above the plate the highest grain reaches (metres), at least ``least_m``."""
    if snapshot.atoms.empty:
        return least_m
    tops = snapshot.column("z") + snapshot.column("radius") - plate_z
    return max(least_m, float(np.max(tops)))


def render_heap(run_dir: str | Path, out: str | Path | None = None) -> Path:
    """A picture of a run's final heap seen through the front wall (pyvista, off-screen).

    Grains are drawn as their spheres, coloured by height above the plate (clumps: by
    body); the flank lines fitted along the front wall (red) and the back wall (blue)
    are drawn over them with the four angles, in a parallel projection so that the
    slopes on the picture are the measured ones — the picture the thesis read its
    angles from (Santos 2013, §3.4). Writes RUN_DIR/heap.png unless ``out`` is given.
    """
    target = output_file(out, (".png",)) if out is not None else None
    folder = RunDir(Path(run_dir))
    result = folder.load()
    case = result.case
    scene = plan_scene(case)
    if not folder.final_dump.exists():
        raise ReadError(f"{folder.path}: no final state to draw ({FINAL_DUMP} is missing)")
    snapshot = read_final_snapshot(folder.final_dump)
    heap = result.heap  # a broken run's heap is drawn, never its angles: it has none
    view_x, view_z = _heap_view(scene, snapshot, heap)
    width = HEAP_PICTURE_WIDTH_PX
    height = int(np.clip(width * (view_z[1] - view_z[0]) / (view_x[1] - view_x[0]), 300, 1200))
    plotter = pyvista().Plotter(off_screen=True, window_size=(width, height))
    plotter.set_background("white")
    _draw_plate_and_grains(plotter, scene, grains_mesh(snapshot))
    if heap is not None:
        _draw_flank_lines(plotter, scene, heap)
        # VTK's bundled font has no Greek letters
        title = (
            f"{case.name}, seed {case.run.seed}: beta = {heap.beta:.1f}°"
            f"  ({'chords' if heap.reading.method == 'chord' else 'fits'}: "
            "front wall red, back wall blue)"
        )
    else:
        title = (
            f"{case.name}, seed {case.run.seed}: status {result.status}, no angle "
            f"({result.message})"
        )
    plotter.add_text(title, position="upper_left", font_size=12, color="black")
    _front_camera(plotter, scene, view_x, view_z)
    path = target if target is not None else folder.path / "heap.png"
    try:
        return write_through_temporary(path, lambda tmp: plotter.screenshot(str(tmp)))
    finally:
        plotter.close()


def _heap_view(
    scene: Scene, snapshot: Snapshot, heap: ReposeResult | None
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The x and z extent the picture shows: the plate and the heap with a margin, or,
    with no heap measured (a bed that did not flow, say), every grain and the outlets."""
    b, d = scene.box, scene.diameter_m
    if heap is not None:
        top = max(profile.heap_height_m for profile in heap.profiles.values())
        view_x = (b.plate_x_min - 2 * d, b.plate_x_max + 2 * d)
    else:
        top = pile_top_m(snapshot, b.plate_z, 5 * d)
        view_x = (b.x_min - d, b.x_max + d)
    below = 2 * d if scene.grain.multisphere else 5 * d  # room for the colour bar
    return view_x, (b.plate_z - below, b.plate_z + top + 3 * d)


def _draw_plate_and_grains(plotter: Any, scene: Scene, cloud: Any) -> None:
    """The plate as a slab (it is seen edge-on) and the grains as spheres, coloured by
    height (spheres) or by body (clumps)."""
    b, d = scene.box, scene.diameter_m
    pv = pyvista()
    plate = pv.Box(
        bounds=(b.plate_x_min, b.plate_x_max, b.y_front, b.y_back, b.plate_z - 0.4 * d, b.plate_z)
    )
    plotter.add_mesh(plate, color="#555555")
    if not cloud.n_points:
        return
    if scene.grain.multisphere:
        cloud.point_data["body_colour"] = cloud.point_data["body"] % 20
        plotter.add_mesh(
            sphere_glyphs(cloud, 12), scalars="body_colour", cmap="tab20", show_scalar_bar=False
        )
        return
    cloud.point_data["height_mm"] = (cloud.points[:, 2] - b.plate_z) * 1e3
    plotter.add_mesh(
        sphere_glyphs(cloud),
        scalars="height_mm",
        cmap="viridis",
        scalar_bar_args={
            "title": "height above plate (mm)",
            "color": "black",
            "vertical": False,
            "position_x": 0.35,
            "position_y": 0.02,
            "width": 0.3,
            "height": 0.08,
        },
    )


def _draw_flank_lines(plotter: Any, scene: Scene, heap: ReposeResult) -> None:
    """The four fitted flank lines in front of the grains, each labelled with its angle."""
    b, d = scene.box, scene.diameter_m
    pv = pyvista()
    labels, anchors = [], []
    for offset, (wall, colour) in enumerate((("front", FRONT_COLOUR), ("back", BACK_COLOUR))):
        profile = heap.profiles[wall]
        y = b.y_front - (3 - 0.5 * offset) * d  # in front of every grain
        for side in ("left", "right"):
            ends = flank_line(heap.reading, profile, side, b.plate_z, b.plate_x_min, b.plate_x_max)
            line = [(x, y, z) for x, z in ends]
            plotter.add_mesh(pv.Line(*line), color=colour, line_width=5)
            mid = np.mean(line, axis=0)
            anchors.append(mid + np.array([0.0, 0.0, (1.5 if wall == "front" else -1.5) * d]))
            labels.append(f"{side} {wall} {getattr(heap, f'beta_{side}_{wall}'):.1f}°")
    plotter.add_point_labels(
        np.array(anchors),
        labels,
        font_size=18,
        point_size=1,
        shape_opacity=0.7,
        always_visible=True,
    )


def _front_camera(
    plotter: Any, scene: Scene, view_x: tuple[float, float], view_z: tuple[float, float]
) -> None:
    """A parallel projection through the front wall, so slopes show as measured."""
    b, d = scene.box, scene.diameter_m
    camera = plotter.camera
    cx, cz = np.mean(view_x), np.mean(view_z)
    camera.focal_point = (cx, 0.5 * (b.y_front + b.y_back), cz)
    camera.position = (cx, b.y_front - 100 * d, cz)
    camera.up = (0.0, 0.0, 1.0)
    plotter.enable_parallel_projection()
    camera.parallel_scale = 0.5 * (view_z[1] - view_z[0])
    plotter.reset_camera_clipping_range()


def run_pictures(result: RunResult, *, profile: bool = True, heap: bool = True) -> dict[str, str]:
    """Draw a finished run's RUN_DIR/profile.png and heap.png; returns their paths under
    ``profile_png`` and ``heap_png``, or ``heap_png_error`` when the heap cannot be drawn
    (the run stands; only its picture is missing). A picture drawn after the run's
    result was written is kept as it is, so a cached run is not drawn again; the
    profiles of a result read again in another reading (``remeasured``, not written
    back) are drawn anew, while the heap picture shows the stored reading's lines. A
    shear cell's one picture is its curve, RUN_DIR/shear.png (``shear_png``)."""
    folder = RunDir(result.path)
    written = folder.result_path.stat().st_mtime if folder.result_path.exists() else None

    def up_to_date(path: Path) -> bool:
        return written is not None and path.exists() and path.stat().st_mtime >= written

    pictures: dict[str, str] = {}
    if result.shear is not None:  # a shear cell: its curve is its picture
        path = result.path / "shear.png"
        if not up_to_date(path):
            plot_shear(result.shear, path, result.case.particles.diameter_m, result.case.name)
        return {"shear_png": str(path)}
    if profile and result.heap is not None and result.frame is not None:
        path = result.path / "profile.png"
        if result.remeasured or not up_to_date(path):
            plot_profiles(result.heap, path, result.case.name, plate_ends(result.frame))
        pictures["profile_png"] = str(path)
    if heap and folder.final_dump.exists():
        path = result.path / "heap.png"
        try:
            pictures["heap_png"] = str(path if up_to_date(path) else render_heap(result.path))
        except DemcalError as error:
            pictures["heap_png_error"] = str(error)
    return pictures
