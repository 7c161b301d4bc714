"""The model of one HTML report page (sections of text, tables, pictures, preformatted
text) and what every kind of page shares: reading a table back, the versions line."""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal

import pandas as pd
import yaml

from demcal import __version__
from demcal.core.errors import ReadError
from demcal.core.formatting import MISSING, cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_bytes, read_text
from demcal.run.rundir import RunDir

MAX_PICTURE_BYTES = 50_000_000


@dataclass(frozen=True)
class Item:
    kind: Literal["text", "table", "image", "pre"]
    body: str
    caption: str = ""  # of an image


@dataclass
class Section:
    title: str
    items: list[Item] = field(default_factory=list)

    def text(self, body: str) -> None:
        self.items.append(Item("text", body))

    def table(self, frame: pd.DataFrame) -> None:
        frame = frame.copy()
        for column in frame.columns:  # None (no measurement) reads as the dash, as NaN does
            if frame[column].dtype == object:
                frame[column] = frame[column].map(lambda v: MISSING if v is None else v)
        html = frame.to_html(
            index=False, escape=True, na_rep=MISSING, float_format=_html_cell, border=0
        )
        self.items.append(Item("table", html))

    def image(self, path: Path, caption: str) -> None:
        if not path.exists():
            self.text(f"(no picture: {path.name} is missing)")
            return
        try:
            data = base64.b64encode(read_bytes(path, "picture", MAX_PICTURE_BYTES))
        except ReadError as err:
            self.text(f"(no picture: {err})")
            return
        self.items.append(Item("image", f"data:image/png;base64,{data.decode('ascii')}", caption))

    def pre(self, body: str) -> None:
        self.items.append(Item("pre", body))


@dataclass
class Report:
    title: str
    subtitle: str
    sections: list[Section] = field(default_factory=list)

    def section(self, title: str) -> Section:
        self.sections.append(Section(title))
        return self.sections[-1]


def _html_cell(value: Any) -> str:
    return cell(value, ".4g")


def pairs(rows: list[tuple[str, Any]]) -> pd.DataFrame:
    return pd.DataFrame([(k, _html_cell(v)) for k, v in rows], columns=["quantity", "value"])


def case_yaml(data: dict[str, Any]) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def read_table(path: Path) -> pd.DataFrame:
    text = read_text(path, "table", MAX_TABLE_BYTES)
    try:
        return pd.read_csv(io.StringIO(text))
    except (ValueError, pd.errors.ParserError) as err:  # EmptyDataError is a ValueError
        raise ReadError(f"{path}: not a table demcal wrote ({str(err).splitlines()[0]})") from None


def liggghts_of(run_dir: str | Path | None) -> str | None:
    """The LIGGGHTS version a run directory's result names (None if it has none)."""
    if run_dir is None:
        return None
    try:
        return RunDir(Path(run_dir)).load().versions.liggghts
    except ReadError:
        return None


def subtitle(liggghts: str | None) -> str:
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    return f"demcal {__version__} · {liggghts or 'LIGGGHTS version unknown'} · written {stamp}"
