"""`demcal study validate`: demcal against the thesis and Zhou (2002) (`make validate`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from demcal.cli.common import JobsOption, RunsOption, out, say, user_errors
from demcal.cli.options import number_option, seeds_option
from demcal.run.profile import default_jobs


def validate_command(
    zhou: Annotated[
        Path,
        typer.Option(help="Zhou et al. (2002)'s parameter table, zhou2002_dem_parameters.csv."),
    ],
    docs: Annotated[Path, typer.Option(help="Folder of validation.md and its PNG.")] = Path("docs"),
    seeds: Annotated[int, seeds_option("Seeds per setting")] = 3,
    forma_seeds: Annotated[int, seeds_option("Seeds per clump shape")] = 3,
    no_effect_seeds: Annotated[
        int,
        seeds_option(
            "Seeds of each setting a 'no effect' claim compares (his E against LIGGGHTS' "
            "floor, torsion on and off at 4 d): 40 bound |Δβ| to about ±1°"
        ),
    ] = 40,
    parts: Annotated[
        str,
        typer.Option(
            help="The parts to run, comma-separated: spheres, zhou, bed, shapes, zhou_sweeps, "
            "calibration (run time in hours on one core, as the records hold it: about 0.5, "
            "0.4, 0.2, 2.7, 0.3 and 0.15; half that at --jobs 2); the report names the parts "
            "not run."
        ),
    ] = "spheres,zhou,bed,shapes,zhou_sweeps,calibration",
    calibration: Annotated[
        bool, typer.Option(help="Calibrate the thesis material to 28.9° (chord).")
    ] = True,
    records: Annotated[
        Path,
        typer.Option(
            help="Folder of the committed run records: read first, appended to as runs land."
        ),
    ] = Path("docs/records/validation"),
    readme: Annotated[
        Path | None,
        typer.Option(help="Also make the comparing table of this README again (its markers)."),
    ] = None,
    budget_min: Annotated[
        float | None,
        number_option(
            "Start missing runs only within this many minutes (0: none; the page names "
            "the rows that wait) [default: every missing run].",
            0,
            10_000,
        ),
    ] = None,
    jobs: JobsOption = None,
    runs_dir: RunsOption = Path("runs"),
) -> None:
    """demcal against the thesis and Zhou (2002), each in its own reading: the rolling
    models, Forma 1-4, Zhou's trends in magnitude, why the numbers differ, and the
    thesis calibrated in LIGGGHTS terms, written to DOCS/validation.md."""
    from demcal.core.errors import UsageError
    from demcal.studies.study import StudyRuns
    from demcal.studies.validation.plan import PARTS
    from demcal.studies.validation.study import ValidationRequest, validate

    with user_errors():
        chosen = tuple(p.strip() for p in parts.split(",") if p.strip())
        unknown = sorted(set(chosen) - set(PARTS))
        if unknown or not chosen:
            raise UsageError(
                f"--parts: {', '.join(unknown) or 'none given'}; choose from {', '.join(PARTS)}"
            )
        request = ValidationRequest(
            zhou_csv=zhou,
            docs=docs,
            runs_dir=runs_dir,
            jobs=default_jobs(jobs, 1),
            seeds=seeds,
            forma_seeds=forma_seeds,
            no_effect_seeds=no_effect_seeds,
            calibrate=calibration,
            parts=tuple(p for p in PARTS if p in chosen),
            records=records,
            budget_min=budget_min,
            readme=readme,
        )
        path = validate(request, StudyRuns(say))
    out.print(str(path), markup=False)
