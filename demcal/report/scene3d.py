"""The grains and the flow box as pyvista meshes, for pictures and VTK export.

Grains become a point cloud carrying every dumped column (radius, velocity, angular
velocity, mass, body id); the box becomes one mesh per wall, the plate, and the two
gates in their opened (dropped) position. Coordinates are metres, in the frame of
docs/flowbox.md. pyvista is imported on first use: a plain run does not pay for VTK.
"""

from __future__ import annotations

import ctypes.util
import os
from typing import Any

import numpy as np

from demcal.core.errors import SetupError
from demcal.measure.dump import Snapshot
from demcal.scene.plan import GATE_DROP_D, Scene

# Per-atom vectors in a LIGGGHTS dump, gathered into one VTK array each.
VECTORS = {"velocity": ("vx", "vy", "vz"), "angular_velocity": ("omegax", "omegay", "omegaz")}


def pyvista() -> Any:
    """pyvista, set for drawing without a display (off-screen)."""
    if not os.environ.get("DISPLAY") and ctypes.util.find_library("EGL"):
        # VTK's wheel would try X first and warn before falling back to EGL
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        import pyvista as pv
    except ImportError as err:
        raise SetupError(f"pictures and VTK export need pyvista ({err})") from None

    pv.OFF_SCREEN = True
    return pv


def grains_mesh(snapshot: Snapshot) -> Any:
    """The spheres of a snapshot as a ``PolyData`` point cloud, one point per sphere.

    Point arrays: every scalar dump column (``id``, ``type``, ``radius``, ``mass``,
    ``mol``…), the vectors ``velocity`` (m/s) and ``angular_velocity`` (rad/s), and
    ``body``: the clump a sphere belongs to (``mol``), or its own id for a sphere.
    """
    pv = pyvista()
    atoms = snapshot.atoms
    points = atoms[["x", "y", "z"]].to_numpy(dtype=float)
    cloud = pv.PolyData(points) if len(points) else pv.PolyData()
    if not len(points):
        return cloud
    vector_columns = {c for columns in VECTORS.values() for c in columns}
    for name in atoms.columns:
        if name not in ("x", "y", "z") and name not in vector_columns:
            cloud.point_data[name] = atoms[name].to_numpy()
    for name, columns in VECTORS.items():
        if all(c in atoms.columns for c in columns):
            cloud.point_data[name] = atoms[list(columns)].to_numpy(dtype=float)
    body = atoms["mol"] if "mol" in atoms.columns else atoms["id"]
    cloud.point_data["body"] = body.to_numpy(dtype=np.int64)
    return cloud


def sphere_glyphs(cloud: Any, resolution: int = 16) -> Any:
    """A sphere of the right radius at every point of a grains mesh (arrays carried over)."""
    pv = pyvista()
    unit = pv.Sphere(radius=1.0, theta_resolution=resolution, phi_resolution=resolution)
    return cloud.glyph(geom=unit, scale="radius", orient=False, factor=1.0)


def _rectangle(corners: list[tuple[float, float, float]]) -> Any:
    pv = pyvista()
    return pv.PolyData(np.array(corners, dtype=float), faces=np.array([4, 0, 1, 2, 3]))


def box_meshes(scene: Scene) -> dict[str, Any]:
    """The plate, the opened gates and the walls of the flow box, as named meshes."""
    b = scene.box
    gate_z = b.plate_z - GATE_DROP_D * scene.diameter_m
    y0, y1 = b.y_front, b.y_back
    x0, x1, z0, z1 = b.x_min, b.x_max, b.catch_z, b.z_top

    def horizontal(xa: float, xb: float, z: float) -> Any:
        return _rectangle([(xa, y0, z), (xb, y0, z), (xb, y1, z), (xa, y1, z)])

    return {
        "plate": horizontal(b.plate_x_min, b.plate_x_max, b.plate_z),
        "gate_left": horizontal(x0, b.plate_x_min, gate_z),
        "gate_right": horizontal(b.plate_x_max, x1, gate_z),
        "catch_floor": horizontal(x0, x1, z0),
        "wall_left": _rectangle([(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)]),
        "wall_right": _rectangle([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)]),
        "wall_front": _rectangle([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)]),
        "wall_back": _rectangle([(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)]),
    }
