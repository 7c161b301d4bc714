"""Render a planned scene into the files of a LIGGGHTS run: the deck and its meshes.

Templates are Jinja with StrictUndefined. The context holds numbers only (the `num`
filter refuses anything else), so no string from a case file can reach a deck — a
LIGGGHTS deck can run shell commands.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import jinja2

from demcal.core.paths import package_data_dir
from demcal.scene.plan import Scene

DECK_NAME = "in.flowbox"


def format_number(value: object) -> str:
    """Format a finite int or float for a deck (12 significant digits); refuse anything else."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"only numbers may enter a deck, got {type(value).__name__}")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"only finite numbers may enter a deck, got {number}")
    text = f"{number:.12g}"
    return "0.0" if text in ("0", "-0") else text


def templates_dir() -> Path:
    """Where the deck templates live (``templates/``, shipped as package data)."""
    return package_data_dir("templates")


@cache
def deck_environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(templates_dir()),
        undefined=jinja2.StrictUndefined,
        autoescape=False,  # a LIGGGHTS deck, not HTML
        keep_trailing_newline=True,
        trim_blocks=False,
    )
    env.filters["num"] = format_number
    return env


@dataclass(frozen=True)
class RenderedRun:
    """The text files of one run, by relative path (the deck first)."""

    files: dict[str, str]

    @property
    def deck(self) -> str:
        """The LIGGGHTS input deck."""
        return self.files[DECK_NAME]


def rectangle_stl(name: str, x0: float, x1: float, y0: float, y1: float, z: float) -> str:
    """An ASCII STL of a horizontal rectangle (two triangles, normal +z)."""
    corners = [((x0, y0), (x1, y0), (x1, y1)), ((x0, y0), (x1, y1), (x0, y1))]
    lines = [f"solid {name}"]
    for triangle in corners:
        lines += ["  facet normal 0 0 1", "    outer loop"]
        lines += [
            f"      vertex {format_number(x)} {format_number(y)} {format_number(z)}"
            for x, y in triangle
        ]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def render_meshes(scene: Scene) -> dict[str, str]:
    """The plate and the two closed gates as STL files."""
    b = scene.box
    return {
        "meshes/plate.stl": rectangle_stl(
            "plate", b.plate_x_min, b.plate_x_max, b.y_front, b.y_back, b.plate_z
        ),
        "meshes/gate_left.stl": rectangle_stl(
            "gate_left", b.x_min, b.plate_x_min, b.y_front, b.y_back, b.plate_z
        ),
        "meshes/gate_right.stl": rectangle_stl(
            "gate_right", b.plate_x_max, b.x_max, b.y_front, b.y_back, b.plate_z
        ),
    }


def render_deck(scene: Scene) -> str:
    """The LIGGGHTS input deck for a scene."""
    return deck_environment().get_template("flowbox.in.j2").render(scene=scene)


def render_materials(scene: Scene) -> str:
    """The material lines of a scene's deck (``fix property/global`` and ``pair_style``),
    the same template the deck includes."""
    return deck_environment().get_template("materials.j2").render(scene=scene)


def render_contact_model(scene: Scene) -> str:
    """The contact model words the pair style and every wall share (``model hertz ...``),
    from the deck's own macro."""
    module = deck_environment().get_template("contact.j2").make_module({"scene": scene})
    return str(module.model()).strip()  # type: ignore[attr-defined]


def render_run(scene: Scene) -> RenderedRun:
    """Deck and meshes of one run."""
    return RenderedRun(files={DECK_NAME: render_deck(scene), **render_meshes(scene)})
