"""`demcal render`, `export`, `report`, `shapes`, `cases` and `init`: pictures, VTK,
HTML, the shapes, the packaged cases and a case file to start from."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from demcal.cli.common import JsonOption, RunDirArgument, out, user_errors
from demcal.cli.options import number_option
from demcal.core.errors import UsageError


def render(
    run_dir: RunDirArgument,
    out_png: Annotated[
        Path | None,
        typer.Option("--out", help="PNG to write (default RUN_DIR/heap.png, or photo.png)."),
    ] = None,
    photo: Annotated[
        bool,
        typer.Option(
            "--photo",
            help="Draw the heap as a camera through the front wall sees it (a photo "
            "`demcal measure --plate-ends` reads), and print its plate ends.",
        ),
    ] = False,
    background: Annotated[
        str, typer.Option(help="The photo's background: light or dark.")
    ] = "light",
    pixels_per_grain: Annotated[
        float,
        number_option("The photo's scale: pixels a grain diameter.", low=1.0, high=200.0),
    ] = 16.0,
) -> None:
    """Draw a run's final heap with its fitted flanks and four angles (off-screen), or
    (--photo) as a camera through the wall sees it."""
    from demcal.report.photo import plate_ends_text, render_photo
    from demcal.report.render import render_heap

    with user_errors():
        if not photo:
            out.print(str(render_heap(run_dir, out_png)), markup=False)
            return
        if background not in ("light", "dark"):
            raise UsageError(f"--background {background!r}: choose light or dark")
        path, ends = render_photo(run_dir, out_png, background, pixels_per_grain)  # type: ignore[arg-type]
    out.print(f"{path}  plate ends {plate_ends_text(ends)}", markup=False)


def export(
    run_dir: RunDirArgument,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Folder for the VTK files (default RUN_DIR/vtk).")
    ] = None,
) -> None:
    """Write a run's grains (final state and any time series) and box as VTK for ParaView."""
    from demcal.report.export import export_run

    with user_errors():
        paths = export_run(run_dir, out_dir)
    out.print(f"{len(paths)} files in {paths[0].parent}", markup=False)


def report(
    folder: Annotated[
        Path,
        typer.Argument(
            help="A run directory, calibration folder or study folder.", show_default=False
        ),
    ],
    out_html: Annotated[
        Path | None, typer.Option("--out", help="HTML file (default FOLDER/report.html).")
    ] = None,
) -> None:
    """One self-contained HTML page of a run, a calibration or a study."""
    from demcal.report.html import write_report

    with user_errors():
        path = write_report(folder, out_html)
    out.print(str(path), markup=False)


def shapes(as_json: JsonOption = False) -> None:
    """List the particle-shape library against the thesis's Tables 4.14–4.16."""
    from demcal.physics.shapes import shape_table

    rows = shape_table()
    if as_json:
        sys.stdout.write(json.dumps(rows, indent=2) + "\n")
        return
    out.print(
        "  volume V (mm³), surface S (mm²), sphericity ψ; thesis: Santos 2013 Tables 4.14–4.16"
    )
    table = Table(box=None, padding=(0, 1))
    for column in ("shape", "n", "V", "S", "ψ", "thesis V", "thesis S", "thesis ψ", "how"):
        table.add_column(column, justify="left" if column in ("shape", "how") else "right")
    for row in rows:
        table.add_row(
            str(row["shape"]),
            str(row["n_spheres"]),
            f"{row['volume_mm3']:.2f}",
            f"{row['surface_mm2']:.2f}",
            f"{row['sphericity']:.3f}",
            f"{row['thesis_volume_mm3']:.2f}",
            f"{row['thesis_surface_mm2']:.2f}",
            f"{row['thesis_sphericity']:.2f}",
            "exact" if row["method"] == "exact" else "MC",
        )
    out.print(table)


def cases(as_json: JsonOption = False) -> None:
    """List the case files shipped with demcal; each runs by its name from any folder
    (`demcal run glass_spheres`)."""
    from demcal.case.loading import case_summary, packaged_cases

    with user_errors():
        rows = [
            {"name": name, "path": str(path), "about": case_summary(path)}
            for name, path in packaged_cases().items()
        ]
    if as_json:
        sys.stdout.write(json.dumps(rows, indent=2) + "\n")
        return
    table = Table(box=None, padding=(0, 2))
    table.add_column("case")
    table.add_column("what it is")
    for row in rows:
        table.add_row(row["name"], row["about"])
    out.print(table)


def init(
    path: Annotated[
        Path, typer.Argument(help="The case file to write (.yaml); never overwritten.")
    ] = Path("my_material.yaml"),
) -> None:
    """Write a commented case file for your own material: particle size, density,
    shape, elastic constants, friction in your source's convention, the reading."""
    from demcal.case.template import write_case_template

    with user_errors():
        written = write_case_template(path)
    out.print(f"{written}: edit it, then `demcal check {written}`", markup=False)
