"""Text that comes from outside (a path, a name) on its way into a message or a generated
file: it can never add a line.

A newline in an ``--out`` folder or a case path must not become a second line in
``material.liggghts`` (a file users paste into their own deck, where a line could be a
``shell`` command) or a second key in ``calibrated.yaml``. Control characters and the
Unicode line and paragraph separators are shown escaped (``\\n``, ``\\u2028``).
"""

from __future__ import annotations

import unicodedata
from collections.abc import Iterable

# Cc: C0 and C1 controls (\n, \r, \t, \x1b, \x85 …); Zl, Zp: U+2028 and U+2029
LINE_BREAKING = frozenset({"Cc", "Zl", "Zp"})
# unicodedata names no control character
CONTROL_NAMES = {"\n": "a line feed", "\r": "a carriage return", "\t": "a tab", "\x1b": "an escape"}


def first_control(text: str) -> str | None:
    """The first control or line-separating character of ``text``, or None."""
    return next((ch for ch in text if unicodedata.category(ch) in LINE_BREAKING), None)


def escaped(text: str) -> str:
    """``text`` on one line: every control or separator character as its escape."""
    return "".join(
        ch.encode("unicode_escape").decode("ascii")
        if unicodedata.category(ch) in LINE_BREAKING
        else ch
        for ch in text
    )


def comment_lines(lines: Iterable[str], marker: str = "#") -> str:
    """Each of ``lines`` as one comment line of its own (escaped), newline-terminated."""
    return "".join(f"{marker} {escaped(line)}\n" for line in lines)


def control_in_arguments(argv: Iterable[str]) -> str | None:
    """A one-line refusal for the first command-line argument that is empty or holds a
    control character (every path reaches demcal as an argument), or None."""
    for number, argument in enumerate(argv, start=1):
        if argument.strip() == "":  # typer would read an empty path as "." (here)
            return f"argument {number} is empty; give a path or a value"
        ch = first_control(argument)
        if ch is not None:
            name = CONTROL_NAMES.get(ch) or unicodedata.name(ch, "a control character").lower()
            shown = escaped(argument)
            shown = shown if len(shown) <= 80 else shown[:77] + "..."
            return (
                f"argument {number} ({shown}) holds {name} (U+{ord(ch):04X}); "
                "paths and values on the command line must be printable text"
            )
    return None
