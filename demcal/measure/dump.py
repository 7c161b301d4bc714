"""Read LIGGGHTS ``dump custom`` text files into numpy/pandas.

The format: blocks of ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ATOMS``, ``ITEM: BOX
BOUNDS`` (three lines) and ``ITEM: ATOMS <columns>`` followed by one line per atom.
LIGGGHTS leaves a trailing space on the header and data lines and prints tiny values
like ``1e-68``; a file may hold one snapshot or many.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from demcal.core.errors import DumpError
from demcal.core.inputs import MAX_DUMP_BYTES, read_text


@dataclass(frozen=True)
class Snapshot:
    """One dumped state: the step, the box bounds (3×2, metres) and a table of atoms."""

    timestep: int
    box: np.ndarray
    atoms: pd.DataFrame

    def column(self, name: str) -> np.ndarray:
        """One per-atom column as a float array; DumpError when the dump lacks it."""
        if name not in self.atoms.columns:
            raise DumpError(f"dump has no column {name!r} (it has {', '.join(self.atoms.columns)})")
        return self.atoms[name].to_numpy(dtype=float)


def _expect(lines: list[str], index: int, item: str, source: str) -> None:
    if index >= len(lines) or not lines[index].startswith(f"ITEM: {item}"):
        found = lines[index].strip() if index < len(lines) else "end of file"
        raise DumpError(f"{source}: line {index + 1}: expected 'ITEM: {item}', found {found!r}")


def parse_dump(text: str, source: str = "dump") -> list[Snapshot]:
    """Parse every snapshot of a dump text."""
    lines = text.splitlines()
    snapshots: list[Snapshot] = []
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        try:
            _expect(lines, i, "TIMESTEP", source)
            timestep = int(lines[i + 1])
            _expect(lines, i + 2, "NUMBER OF ATOMS", source)
            count = int(lines[i + 3])
            _expect(lines, i + 4, "BOX BOUNDS", source)
            box = np.array([[float(v) for v in lines[i + 5 + k].split()[:2]] for k in range(3)])
            _expect(lines, i + 8, "ATOMS", source)
        except (IndexError, ValueError) as err:
            raise DumpError(
                f"{source}: malformed snapshot header near line {i + 1}: {err}"
            ) from None
        columns = lines[i + 8].split()[2:]
        if not columns or len(set(columns)) != len(columns):
            raise DumpError(f"{source}: line {i + 9}: bad column list {columns}")
        start = i + 9
        end = start + count
        if end > len(lines) or count < 0:
            raise DumpError(
                f"{source}: truncated: snapshot at step {timestep} promises {count} atoms, "
                f"file has {max(0, len(lines) - start)} more lines"
            )
        atoms = _parse_atoms(lines[start:end], columns, source, start)
        snapshots.append(Snapshot(timestep=timestep, box=box, atoms=atoms))
        i = end
    if not snapshots:
        raise DumpError(f"{source}: no snapshot in dump")
    return snapshots


def _parse_atoms(rows: list[str], columns: list[str], source: str, first_line: int) -> pd.DataFrame:
    if not rows:
        return pd.DataFrame({name: np.empty(0) for name in columns})
    try:
        frame = pd.read_csv(
            io.StringIO("\n".join(rows)),
            sep=r"\s+",
            header=None,
            names=columns,
            dtype=float,
            engine="c",
        )
    except (ValueError, pd.errors.ParserError) as err:
        raise DumpError(
            f"{source}: unreadable atom lines from line {first_line + 1}: {err}"
        ) from None
    if len(frame) != len(rows) or frame.isna().any().any():
        raise DumpError(f"{source}: atom lines from line {first_line + 1} have missing values")
    if not np.isfinite(frame.to_numpy()).all():
        raise DumpError(f"{source}: atom lines from line {first_line + 1} hold inf or nan")
    if "radius" in frame and (frame["radius"] <= 0).any():
        raise DumpError(f"{source}: atom lines from line {first_line + 1} hold a radius ≤ 0")
    return frame


def read_dump(path: str | Path) -> list[Snapshot]:
    """Every snapshot of a dump file."""
    path = Path(path)
    if not path.exists():
        raise DumpError(f"{path}: no such dump file")
    text = read_text(path, "dump", MAX_DUMP_BYTES, DumpError)
    return parse_dump(text, str(path))


def read_final_snapshot(path: str | Path) -> Snapshot:
    """The last snapshot of a dump file (the state a heap is measured in)."""
    return read_dump(path)[-1]
