"""The options of `demcal calibrate`: targets (a number, a run, a case, lab photos and
their scatter), the ladder's settings, the second target, the folder."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from demcal.cli.options import number_option
from demcal.core.numbers import count_parser


def _plate_ends(text: str) -> Any:
    from demcal.measure.photo import PlateEnds

    return PlateEnds.parse(text)


TargetOption = Annotated[
    str | None,
    typer.Option(help="Angle(s) of repose to match (°): 35, or 35,42,48.4 in one folder."),
]
TargetFromOption = Annotated[
    str | None,
    typer.Option(
        help="Take the target from a finished run (RUN_DIR) or run a case "
        "first (CASE, with the calibration's seeds) and take its mean β."
    ),
]
ToleranceOption = Annotated[
    float | None,
    number_option("Tolerance floor (°); the tolerance is max(this, 2 standard errors).", 0, 45),
]
ReplicatesOption = Annotated[
    int | None,
    typer.Option(help="Seeds per rung, 1 to 50 (default 3).", parser=count_parser(1, 50)),
]
MaxRunsOption = Annotated[
    int | None,
    typer.Option(help="Budget of LIGGGHTS runs, 1 to 10000 (30).", parser=count_parser(1, 10_000)),
]
CalibrationOutOption = Annotated[
    Path | None,
    typer.Option("--out", help="Calibration folder (default calibrations/NAME_TARGETdeg)."),
]
BulkDensityOption = Annotated[
    float | None,
    number_option(
        "Also match the settled bed's bulk density (kg/m³): μs and μr both unknown.",
        name="--bulk-density",
    ),
]
PorosityOption = Annotated[
    float | None, number_option("Also match the settled bed's porosity, in (0.26, 0.9).")
]
RetainedOption = Annotated[
    float | None, number_option("Also match the mass fraction left on the plate, in (0, 1).")
]
FreshOption = Annotated[bool, typer.Option(metavar="", help="Start over instead of resuming.")]
OversubscribeOption = Annotated[
    bool, typer.Option(metavar="", help="Allow jobs × MPI ranks above the core count.")
]
TargetPhotoOption = Annotated[
    list[Path] | None,
    typer.Option(
        metavar="IMG",
        help="A photo of a lab heap (repeatable): the target is the photos' mean β, read in "
        "the outline view, and their standard error its uncertainty.",
    ),
]
PlateEndsOption = Annotated[
    Any,
    typer.Option(
        metavar="X1,Y1,X2,Y2",
        parser=_plate_ends,
        help="The plate's two top ends in every --target-photo (pixels, origin top-left).",
    ),
]
TargetPhotosOption = Annotated[
    Path | None,
    typer.Option(
        help="A YAML list of photos with their plate ends (photos: [{photo, plate_ends}])."
    ),
]
TargetSdOption = Annotated[
    float | None,
    number_option("The target's sd over --target-n lab heaps (°).", low=0.0, high=45.0),
]
TargetNOption = Annotated[
    int | None,
    typer.Option(
        help="How many lab heaps the target is the mean of.", parser=count_parser(2, 10_000)
    ),
]
