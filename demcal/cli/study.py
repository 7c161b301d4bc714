"""`demcal study sweep | fidelity`: studies over many runs (`validate`: `demcal.cli.validate`)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from demcal.case.overrides import parse_vary
from demcal.cli.common import (
    CasePath,
    ExecutorOption,
    JobsOption,
    JsonOption,
    RunsOption,
    SchedulerOption,
    SetOption,
    cli_case,
    out,
    say,
    user_errors,
)
from demcal.cli.options import seeds_option
from demcal.core.formatting import cell
from demcal.core.inputs import MAX_TABLE_BYTES, read_text
from demcal.core.numbers import MAX_SEEDS, count_parser
from demcal.run.profile import default_jobs

study_app = typer.Typer(no_args_is_help=True, help="Studies over many runs.")
OutOption = Annotated[Path | None, typer.Option("--out", help="Study folder (default studies/…).")]


@study_app.command("sweep")
def sweep_command(
    vary: Annotated[
        list[str], typer.Option(help="KEY=V1,V2,... : a case key and its values (repeatable).")
    ],
    case_path: CasePath = None,
    seeds: Annotated[int, seeds_option("Seeds per value")] = 3,
    jobs: JobsOption = None,
    out_dir: OutOption = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """One-factor sweeps: β (mean ± stderr over seeds) for each value of each key."""
    from demcal.run.executor import executor_kind
    from demcal.studies.sweep import SweepRequest, run_sweep

    with user_errors():
        case = cli_case(case_path, sets)
        request = SweepRequest(
            case=case,
            vary=tuple((key, tuple(values)) for key, values in map(parse_vary, vary)),
            seeds=seeds,
            out_dir=out_dir,
            runs_dir=runs_dir,
            jobs=default_jobs(jobs, case.mpi_ranks, executor),
            executor=executor_kind(executor),
            scheduler=scheduler,
        )
        outcome = run_sweep(request, on_progress=say)
    table = outcome.table
    if as_json:
        sys.stdout.write(table.to_json(orient="records", indent=2) + "\n")
        return
    shown = Table(box=None, padding=(0, 2))
    for column in ("key", "value", "β", "± seeds", "± fit", "E", "sd", "n", "wall s", "statuses"):
        shown.add_column(column)
    for _, row in table.iterrows():
        shown.add_row(
            row["key"],
            str(row["value"]),
            *(
                cell(row[k], ".1f")
                for k in ("beta_mean", "beta_stderr", "beta_fit_error", "beta_error", "beta_sd")
            ),
            str(row["n_seeds"]),
            f"{row['wall_time_s']:.0f}",
            row["statuses"],
        )
    out.print(shown)
    out.print(f"  {outcome.folder / 'sweep.csv'} · {outcome.folder / 'sweep.png'}", markup=False)


@study_app.command("fidelity")
def fidelity_command(
    case_path: CasePath = None,
    seeds: Annotated[int, seeds_option("Seeds per setting")] = 3,
    reference_seeds: Annotated[
        int | None,
        typer.Option(
            help=f"Seeds of the reference and of the default, 1 to {MAX_SEEDS} (default 2× "
            "--seeds).",
            parser=count_parser(1, MAX_SEEDS),
        ),
    ] = None,
    knob: Annotated[
        list[str] | None,
        typer.Option(
            help="KEY=V1,V2,... with the most careful value first (repeatable); default: time "
            "step, bed, settle, rest rule, rest threshold and hold, fixed end times, "
            "rest-check and dump intervals, MPI ranks, and scale."
        ),
    ] = None,
    jobs: JobsOption = None,
    out_dir: OutOption = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """Error in β against run time for each knob, around the most careful setting."""
    from demcal.run.executor import executor_kind
    from demcal.studies.fidelity import FidelityRequest, run_fidelity

    with user_errors():
        knobs = {key: (values, values[0]) for key, values in map(parse_vary, knob or [])}
        case = cli_case(case_path, sets)
        request = FidelityRequest(
            case=case,
            seeds=seeds,
            reference_seeds=reference_seeds,
            knobs=knobs or None,
            out_dir=out_dir,
            runs_dir=runs_dir,
            jobs=default_jobs(jobs, case.mpi_ranks, executor),
            executor=executor_kind(executor),
            scheduler=scheduler,
        )
        outcome = run_fidelity(request, on_progress=say)
    if as_json:
        rows = json.loads(outcome.table.to_json(orient="records"))
        reference = outcome.reference.columns()
        shown = json.dumps({"reference": reference, "rows": rows}, indent=2, default=str)
        sys.stdout.write(shown + "\n")
        return
    out.print(read_text(outcome.markdown, "fidelity report", MAX_TABLE_BYTES), markup=False)
