"""Helpers to check that a picture shows something and to read an HTML report."""

from __future__ import annotations

import base64
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
from matplotlib import image

from demcal.report.render import BACK_COLOUR, FRONT_COLOUR

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _rgb(hex_colour: str) -> tuple[int, int, int]:
    return tuple(int(hex_colour[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]


FRONT_RED, BACK_BLUE = _rgb(FRONT_COLOUR), _rgb(BACK_COLOUR)  # the flank lines' colours


def picture_stats(path: Path) -> dict[str, float]:
    """Size, pixel spread and colour count of a PNG: a blank or uniform picture has a
    tiny spread and a handful of colours."""
    pixels = image.imread(path)[..., :3]
    colours = np.unique((pixels.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    return {
        "bytes": path.stat().st_size,
        "width": pixels.shape[1],
        "height": pixels.shape[0],
        "spread": float(pixels.std()),
        "colours": len(colours),
    }


def count_near(path: Path, rgb: tuple[int, int, int], tolerance: int = 30) -> int:
    """How many pixels are within ``tolerance`` (per channel, 0–255) of ``rgb``."""
    pixels = (image.imread(path)[..., :3] * 255).astype(int)
    return int((np.abs(pixels - np.array(rgb)).max(axis=-1) <= tolerance).sum())


class Page(HTMLParser):
    """The parts of an HTML page a report test looks at."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.title = ""
        self.headings: list[str] = []
        self.tables: list[list[list[str]]] = []
        self.images: list[str] = []
        self.links: list[str] = []
        self.pre: list[str] = []
        self._where: list[str] = []
        self._cell: list[str] | None = None
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        attributes = dict(attrs)
        self._where.append(tag)
        if tag == "table":
            self.tables.append([])
        elif tag == "tr" and self.tables:
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "img":
            self.images.append(attributes.get("src") or "")
        elif tag in ("a", "link", "script"):
            self.links.append(attributes.get("href") or attributes.get("src") or "")
        elif tag in ("h1", "h2", "title", "pre"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if self._where and self._where[-1] == tag:
            self._where.pop()
        if self._cell is None:
            return
        text = "".join(self._cell).strip()
        if tag in ("td", "th") and self.tables and self.tables[-1]:
            self.tables[-1][-1].append(text)
        elif tag == "title":
            self.title = text
        elif tag in ("h1", "h2"):
            self.headings.append(text)
        elif tag == "pre":
            self.pre.append(text)
        else:
            return
        self._cell = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)

    def png_images(self) -> list[bytes]:
        """The embedded images, decoded; an image that is not an inline PNG fails."""
        decoded = []
        for src in self.images:
            assert src.startswith("data:image/png;base64,"), src[:60]
            data = base64.b64decode(src.split(",", 1)[1], validate=True)
            assert data.startswith(PNG_MAGIC)
            decoded.append(data)
        return decoded
