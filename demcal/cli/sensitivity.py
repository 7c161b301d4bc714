"""`demcal study sensitivity`: β and the run's other numbers over a μs × μr grid, and
whether two of them pin the friction pair (two_observables.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from demcal.cli.common import (
    CasePath,
    ExecutorOption,
    JobsOption,
    RunsOption,
    SchedulerOption,
    SetOption,
    cli_case,
    out,
    say,
    user_errors,
)
from demcal.cli.options import PrecisionOption, seeds_option
from demcal.cli.study import OutOption
from demcal.run.profile import default_jobs


def _floats(text: str, option: str) -> tuple[float, ...]:
    from demcal.core.errors import UsageError
    from demcal.core.numbers import parse_numbers

    try:
        return parse_numbers(text, low=0.0, at_least=3)
    except ValueError as error:
        raise UsageError(f"{option} {error}") from None


def sensitivity_command(
    case_path: CasePath = None,
    mu_s: Annotated[
        str, typer.Option("--mu-s", help="μs particle–particle values, comma-separated.")
    ] = "0.2,0.4,0.6,0.8",
    mu_r: Annotated[
        str | None,
        typer.Option(
            "--mu-r",
            help="μr particle–particle values in the case's convention [default: LIGGGHTS "
            "coefficients 0.02,0.05,0.1,0.2, i.e. rolling resistances of 2 to 20 % of the "
            "effective radius, converted into the case's convention].",
            show_default=False,
        ),
    ] = None,
    seeds: Annotated[int, seeds_option("Seeds per pair", low=3)] = 3,
    docs: Annotated[
        Path | None, typer.Option(help="Also write two_observables.md and its PNG here.")
    ] = None,
    jobs: JobsOption = None,
    out_dir: OutOption = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    shear: Annotated[
        bool,
        typer.Option(
            metavar="", help="Run each pair in the shear cell too (its μ_eff an observable)."
        ),
    ] = False,
    precision: PrecisionOption = None,
) -> None:
    """β, the settled bed's bulk density and the retained mass over a μs × μr grid, and
    whether each pair of them pins the friction pair (two_observables.md)."""
    from demcal.run.executor import executor_kind
    from demcal.studies.sensitivity.report import SensitivityRequest, run_sensitivity
    from demcal.studies.sensitivity.study import default_mu_r

    with user_errors():
        case = cli_case(case_path, sets)
        request = SensitivityRequest(
            case=case,
            mu_s=_floats(mu_s, "--mu-s"),
            mu_r=_floats(mu_r, "--mu-r") if mu_r is not None else default_mu_r(case),
            seeds=seeds,
            out_dir=out_dir,
            runs_dir=runs_dir,
            jobs=default_jobs(jobs, case.mpi_ranks, executor),
            executor=executor_kind(executor),
            scheduler=scheduler,
            docs=docs,
            shear=shear,
            precision=None if precision is None else precision.pair,
        )
        page = run_sensitivity(request, say)
    out.print(str(page), markup=False)
