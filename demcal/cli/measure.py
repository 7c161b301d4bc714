"""`demcal measure`: the angle of repose of a dumped heap, of a photo of a heap, or of a
measured profile, each read by the same ruler (`demcal.run.measure_source`)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from demcal.cli.common import JsonOption, out, user_errors
from demcal.cli.options import ViewOption, number_option
from demcal.core.errors import SetupError, UsageError


def _plate_ends(text: str) -> Any:
    from demcal.measure.photo import PlateEnds

    return PlateEnds.parse(text)


def _band(text: str) -> tuple[float, float]:
    from demcal.core.numbers import parse_number

    values = [parse_number(part.strip()) for part in text.split(",")]
    if len(values) != 2 or not 0 <= values[0] < values[1] <= 1:
        raise ValueError(f"{text!r}: give the band as LOW,HIGH fractions of the heap height")
    return values[0], values[1]


SOURCE_HELP = (
    "A LIGGGHTS dump, a photo of the heap through the front or back wall (PNG, JPEG, TIFF), "
    "or a measured profile (CSV, columns x and z with units: x_mm,z_mm)."
)


def measure(
    source: Annotated[Path, typer.Argument(help=SOURCE_HELP, show_default=False)],
    case_path: Annotated[
        Path | None,
        typer.Option(
            "--case", help="Case whose frame, grain and reading to use (default: the reference)."
        ),
    ] = None,
    plot: Annotated[
        Path | None, typer.Option(help="Draw the profiles and flank fits (over a photo) to a PNG.")
    ] = None,
    plate_ends: Annotated[
        Any,
        typer.Option(
            metavar="X1,Y1,X2,Y2",
            parser=_plate_ends,
            help="A photo's plate: its two top ends in pixels (origin top-left, y down).",
        ),
    ] = None,
    plate_length_m: Annotated[
        float | None,
        number_option(
            "The plate's length (m), default the case's (the reference's: 0.3).",
            low=1e-3,
            high=100.0,
            name="--plate-length-m",
        ),
    ] = None,
    method: Annotated[
        str | None,
        typer.Option("--reading", help="fit, chord or half_plate (default: the case's)."),
    ] = None,
    band: Annotated[
        Any, typer.Option(metavar="LOW,HIGH", help="The fit's height band.", parser=_band)
    ] = None,
    background: Annotated[
        str | None, typer.Option(help="A photo's background: dark or light (default: found in it).")
    ] = None,
    view: ViewOption = None,
    as_json: JsonOption = False,
) -> None:
    """Measure the angle of repose of a dumped heap (four sides), a photo or a profile."""
    from demcal.case import load_case
    from demcal.run import measure_source as ms

    with user_errors():
        if plot is not None:
            from demcal.core.output_paths import output_file

            output_file(plot, (".png",))
        case = load_case(case_path) if case_path is not None else None
        ruler = ms.ruler_of(case, method, band, view)
        if ms.is_lab_heap(source):
            if view is not None:
                raise UsageError("--view is a dump's: a photo or a profile is an outline")
            measured: Any
            measured, frame = ms.measure_lab_heap(
                source, ruler, plate_ends, plate_length_m, background
            )
        else:
            measured, frame = ms.measure_dump_file(source, case, ruler), ruler.frame
        if plot is not None:
            _plot(source, measured, plate_ends, frame, plot)
    if as_json:
        sys.stdout.write(json.dumps(measured.summary(), indent=2) + "\n")
        return
    _print(measured)


def _plot(source: Path, measured: Any, plate_ends: Any, frame: Any, plot: Path) -> None:
    from demcal.measure.lab_heap import PhotoReading
    from demcal.measure.outline import OutlineReading
    from demcal.report.photo_overlay import plot_outline, plot_overlay
    from demcal.report.render import plate_ends as ends_of
    from demcal.report.render import plot_profiles

    try:
        if isinstance(measured, PhotoReading):
            plot_overlay(source, measured, plate_ends, frame, plot)
        elif isinstance(measured, OutlineReading):
            plot_outline(measured, plot, source.name, frame)
        else:
            plot_profiles(measured, plot, source.name, ends_of(frame))
    except OSError as error:
        raise SetupError(f"{plot}: cannot write the plot ({error.strerror})") from None


def _print(measured: Any) -> None:
    """The angles a heap, a photo or a profile gave, and a photo's scale."""
    from demcal.cli.show import print_angles
    from demcal.measure.lab_heap import PhotoReading
    from demcal.measure.repose import ANGLE_KEYS

    read = measured.reading if isinstance(measured, PhotoReading) else measured
    angles = {k: getattr(read, k, None) for k in ANGLE_KEYS}
    print_angles(angles, read.beta_fit_stderr, read.reading)
    if isinstance(measured, PhotoReading):
        o = measured.outline
        out.print(f"  scale {o.pixels_per_m:.0f} px/m ({o.pixels_per_grain:.1f} px a grain) · "
                  f"tilt {o.tilt_deg:+.2f}° · background {o.background}", markup=False)  # fmt: skip
    elif hasattr(read, "n_on_plate"):
        out.print(f"  grains on plate {read.n_on_plate}")
