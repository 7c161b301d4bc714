"""`demcal study validate`: demcal against the thesis and Zhou (2002) (`make validate`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from demcal.cli.common import JobsOption, RunsOption, out, say, user_errors
from demcal.run.profile import default_jobs


def validate_command(
    zhou: Annotated[
        Path,
        typer.Option(help="Zhou et al. (2002)'s parameter table, zhou2002_dem_parameters.csv."),
    ],
    docs: Annotated[Path, typer.Option(help="Folder of validation.md and its PNG.")] = Path("docs"),
    seeds: Annotated[int, typer.Option(help="Seeds per setting.", min=1)] = 3,
    forma_seeds: Annotated[int, typer.Option(help="Seeds per clump shape.", min=1)] = 2,
    calibration: Annotated[
        bool, typer.Option(help="Calibrate the thesis material to 28.9° (chord).")
    ] = True,
    jobs: JobsOption = None,
    runs_dir: RunsOption = Path("runs"),
) -> None:
    """demcal against the thesis and Zhou (2002), each in its own reading: the rolling
    models, Forma 1-4, Zhou's trends in magnitude, why the numbers differ, and the
    thesis calibrated in LIGGGHTS terms, written to DOCS/validation.md."""
    from demcal.studies.study import StudyRuns
    from demcal.studies.validation import ValidationRequest, validate

    with user_errors():
        request = ValidationRequest(
            zhou_csv=zhou,
            docs=docs,
            runs_dir=runs_dir,
            jobs=default_jobs(jobs, 1),
            seeds=seeds,
            forma_seeds=forma_seeds,
            calibrate=calibration,
        )
        path = validate(request, StudyRuns(say))
    out.print(str(path), markup=False)
