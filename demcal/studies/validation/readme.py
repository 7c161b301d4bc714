"""The README's comparing table, made from the validation's runs (its records): each
published number beside demcal's in the readings and at the stopping rule that can
produce it, with the seeds behind each. Written between two markers of README.md by
`make validate-page`; a test makes it again and diffs it."""

from __future__ import annotations

import re
from pathlib import Path

from demcal.core.atomic import write_text_atomic
from demcal.core.errors import SetupError
from demcal.core.formatting import cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.studies.validation.like import Runs, at_end, at_rest, group, shape_label
from demcal.studies.validation.published import FORMA_TARGETS, THESIS_SHAPE_RUNS, ZHOU_BETA_DEG
from demcal.studies.validation.tables import CHORD, FIT, HALF_PLATE, Measured, measured, observed

BEGIN = "<!-- comparing table: made by `make validate-page` from docs/records/validation/ -->"
END = "<!-- end of the comparing table -->"


def _beta(m: Measured) -> str:
    if m.n == 0:
        return "waits for its runs"
    if m.n == 1:
        return f"{cell(m.mean)}° (1 seed)"
    return f"{cell(m.mean)} ± {cell(m.stderr)}° ({m.n} seeds)"


def readme_table(runs: Runs) -> list[str]:
    """The table's lines (between the markers)."""
    lines = [
        "| number | reading | protocol | demcal (mean ± SE over seeds) |",
        "|---|---|---|---|",
    ]
    for name, thesis in THESIS_SHAPE_RUNS.items():
        end, rest = group(runs, at_end(name)), group(runs, at_rest(name))
        published = FORMA_TARGETS[name]
        flanks = f"flanks {thesis.beta_left:g} / {thesis.beta_right:g}°"
        lines.append(
            f"| {shape_label(name)}: {published:g}° ({flanks}) | `half_plate` · `chord` "
            f"| stopped at the thesis's {thesis.end_time_s:g} s · at rest | "
            f"{_beta(measured(end, HALF_PLATE))} · {_beta(measured(end, CHORD))}; at rest "
            f"{_beta(measured(rest, HALF_PLATE))} · {_beta(measured(rest, CHORD))} |"
        )
    for name, thesis in THESIS_SHAPE_RUNS.items():
        end = group(runs, at_end(name))
        ok = [r.bed for r in end if r.ok and r.bed is not None]
        if not ok:
            lines.append(
                f"| {shape_label(name)}: porosity {thesis.porosity:.2%}, {thesis.retained} of "
                f"{thesis.total} retained | bed (central, whole), heap; grains on the plate | "
                f"at {thesis.end_time_s:g} s | waits for its runs |"
            )
            continue
        kept = sum(b.retained_grains for b in ok) / len(ok)
        porosity = [
            observed(end, k) for k in ("bed_porosity", "bed_porosity_whole", "heap_porosity")
        ]
        shown = " / ".join(f"{cell(p.mean * 100, '.1f')} %" for p in porosity)
        lines.append(
            f"| {shape_label(name)}: porosity {thesis.porosity:.2%}, {thesis.retained} of "
            f"{thesis.total} retained | bed (central / whole) / heap; grains on the plate | "
            f"at {thesis.end_time_s:g} s | {shown}; {kept:.0f} of {thesis.total} "
            f"({len(ok)} seeds) |"
        )
    zhou = measured(group(runs, "zhou"), FIT)
    lines.append(
        f"| Zhou's ≈ {ZHOU_BETA_DEG:g}° | fit (his reading is not in the sources) | at rest, "
        f"his E 2.16e6 Pa (`soft_particles yes`) | {_beta(zhou)} |"
    )
    return lines


PATTERN = re.compile(re.escape(BEGIN) + r"\n.*?\n" + re.escape(END), re.DOTALL)


def readme_markers(readme: Path) -> str:
    """The README's text, if it holds the table's markers (SetupError otherwise): checked
    before any run."""
    text = read_text(readme, "README", MAX_TABLE_BYTES)
    if not PATTERN.search(text):
        raise SetupError(f"{readme}: no comparing-table markers ({BEGIN} … {END})")
    return text


def write_readme_table(readme: Path, runs: Runs) -> None:
    """Replace the table between the markers of ``readme``."""
    text = readme_markers(readme)
    pattern = PATTERN
    table = "\n".join([BEGIN, *readme_table(runs), END])
    write_text_atomic(readme, pattern.sub(lambda _m: table, text, count=1))
