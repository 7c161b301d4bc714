"""Render a planned shear cell into the files of a LIGGGHTS run: the deck and its two
meshes, the floor and the vaned lid (docs/shear_cell.md, 'The cell').

The same environment as the flow box's (`demcal.scene.deck`): numbers only reach a
deck, through the ``num`` filter.
"""

from __future__ import annotations

import numpy as np

from demcal.scene.deck import DECK_NAME, RenderedRun, deck_environment, format_number
from demcal.scene.shear_plan import Cell, ShearScene

Point3 = tuple[float, float, float]
Quad = tuple[Point3, Point3, Point3, Point3]


def quads_stl(name: str, quads: list[Quad]) -> str:
    """An ASCII STL of planar quadrilaterals, two triangles each, normals by the corner
    order (right hand)."""
    lines = [f"solid {name}"]
    for a, b, c, d in quads:
        for triangle in ((a, b, c), (a, c, d)):
            p = np.asarray(triangle, dtype=float)
            normal = np.cross(p[1] - p[0], p[2] - p[0])
            normal /= np.linalg.norm(normal)
            lines.append("  facet normal " + " ".join(format_number(float(n)) for n in normal))
            lines.append("    outer loop")
            lines += [
                "      vertex " + " ".join(format_number(float(x)) for x in corner)
                for corner in triangle
            ]
            lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def _plate(cell: Cell, z: float) -> Quad:
    x0, x1, y0, y1 = cell.x_min, cell.x_max, cell.y_front, cell.y_back
    return ((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z))


def _vane(cell: Cell, x: float) -> Quad:
    y0, y1, h = cell.y_front, cell.y_back, -cell.vane_height_m
    return ((x, y0, 0.0), (x, y1, 0.0), (x, y1, h), (x, y0, h))


def vane_positions(cell: Cell) -> list[float]:
    """Where the lid's vanes stand along x: every spacing, half a spacing in from the
    cell's periodic ends (none on a boundary)."""
    length = cell.x_max - cell.x_min
    n = max(1, round(length / cell.vane_spacing_m))
    return [cell.x_min + length * (i + 0.5) / n for i in range(n)]


def render_shear_meshes(scene: ShearScene) -> dict[str, str]:
    """The floor under the base, and the lid: a plate with vanes hanging below it, drawn
    at z = 0 (the deck lays it on the settled bed)."""
    c = scene.cell
    return {
        "meshes/floor.stl": quads_stl("floor", [_plate(c, 0.0)]),
        "meshes/lid.stl": quads_stl(
            "lid", [_plate(c, 0.0), *(_vane(c, x) for x in vane_positions(c))]
        ),
    }


def render_shear_deck(scene: ShearScene) -> str:
    """The LIGGGHTS input deck of a shear cell."""
    return deck_environment().get_template("shearcell.in.j2").render(scene=scene)


def render_shear_run(scene: ShearScene) -> RenderedRun:
    """Deck and meshes of one shear-cell run (the deck under the run folder's one deck
    name, so that launching and caching are the flow box's)."""
    return RenderedRun(files={DECK_NAME: render_shear_deck(scene), **render_shear_meshes(scene)})
