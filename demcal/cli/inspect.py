"""`demcal deck` and `demcal check`: look at a deck, a case."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from demcal.cli.common import CasePath, JsonOption, SetOption, cli_case, out, user_errors
from demcal.core.numbers import count_parser

if TYPE_CHECKING:
    from demcal.scene.checks import Check


def deck(case_path: CasePath = None, sets: SetOption = None) -> None:
    """Print the rendered LIGGGHTS deck of a case (nothing is run)."""
    from demcal.scene.scenes import render_case_run

    with user_errors():
        text = render_case_run(cli_case(case_path, sets)).deck
    sys.stdout.write(text)


def check(
    case_path: CasePath = None,
    sets: SetOption = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Folder of run directories.")] = Path(
        "runs"
    ),
    np: Annotated[
        int | None,
        typer.Option(
            "--np",
            help="MPI ranks of the run to check and cost (as `demcal run --np`).",
            parser=count_parser(None),
        ),
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """Numerical checks of a case, its cost on the ranks asked, and the checks of its
    finished run if it has one (the run made with the same --np); exit 1 on a fail."""
    from demcal.case.cost import run_cost
    from demcal.run.diagnose import diagnose
    from demcal.scene.checks import worst

    with user_errors():
        case = cli_case(case_path, sets, {"mpi_ranks": np})
        diagnosis = diagnose(case, out_dir)
        cost = run_cost(case)
    wall_h = cost.wall_hours(case.mpi_ranks)
    if as_json:
        data = {
            "run_dir": str(diagnosis.run_dir),
            "status": diagnosis.status,
            "cost": {**dataclasses.asdict(cost), "mpi_ranks": case.mpi_ranks, "wall_hours": wall_h},
            "before": [c.as_dict() for c in diagnosis.before],
            "after": None if diagnosis.after is None else [c.as_dict() for c in diagnosis.after],
        }
        sys.stdout.write(json.dumps(data, indent=2) + "\n")
    else:
        out.print(
            f"cost: {cost.steps:.3g} time steps, about {cost.cpu_hours:.2g} CPU-hours, so "
            f"{wall_h * 60:.2g} min of wall time on {case.mpi_ranks} MPI rank(s) "
            f"(demcal.case.cost; memory {cost.memory_gb:.2g} GB)",
            markup=False,
        )
        _print_checks("before the run", diagnosis.before)
        if diagnosis.after is not None:
            _print_checks(f"the run in {diagnosis.run_dir}", diagnosis.after)
        else:
            out.print(f"no finished run of this case in {out_dir}", markup=False)
    if worst(diagnosis.before + (diagnosis.after or [])) == "fail":
        raise typer.Exit(1)


def _print_checks(title: str, checks: list[Check]) -> None:
    out.print(f"{title}:", markup=False)
    table = Table(box=None, padding=(0, 2))
    for column in ("check", "value", "warn >", "fail >", ""):
        table.add_column(column, justify="left" if column in ("check", "") else "right")
    for c in checks:
        colour = {"pass": "green", "warn": "yellow", "fail": "red"}[c.verdict]
        table.add_row(
            c.name,
            f"{c.value:.3g}",
            f"{c.warn_above:g}",
            f"{c.fail_above:g}",
            f"[{colour}]{c.verdict}[/]",
        )
    out.print(table)
