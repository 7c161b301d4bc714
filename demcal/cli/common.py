"""What every command shares: the consoles, the option types, turning a DemcalError
into one line and exit code 2, and the case as the command line gives it."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator, Mapping
from datetime import datetime
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from demcal.case import Case, load_case
from demcal.case.plausibility import unit_slips
from demcal.cli.streams import silence
from demcal.core.errors import DemcalError, RunInterrupted
from demcal.core.numbers import MAX_JOBS, count_parser
from demcal.run.launch import stop_all_runs

out = Console()
err = Console(stderr=True)

# The packaged reference case: what a command without a case runs.
REFERENCE_CASE = "thesis_spheres"
CasePath = Annotated[
    Path | None,
    typer.Argument(
        metavar="CASE",
        help="Case file (YAML), or the name of a packaged case (`demcal cases`); left out, "
        f"the reference case {REFERENCE_CASE}.",
        show_default=False,
    ),
]
SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a case value: key.path=value (repeatable)."),
]
JsonOption = Annotated[
    bool, typer.Option("--json", metavar="", help="Print JSON on stdout, nothing else.")
]
JobsOption = Annotated[
    int | None,
    typer.Option(
        help=f"Runs at once, 1 to {MAX_JOBS} [default: the cores available / the case's MPI "
        "ranks].",
        parser=count_parser(1, MAX_JOBS),
        show_default=False,
    ),
]


RunsOption = Annotated[Path, typer.Option("--runs", help="Folder of run directories.")]
ExecutorOption = Annotated[
    str,
    typer.Option(
        "--executor",
        help="Where runs execute: local (this machine) or dask (workers of --scheduler; "
        "--runs must be a folder every worker sees).",
    ),
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(help="Dask scheduler address, tcp://HOST:PORT (for --executor dask)."),
]
RunDirArgument = Annotated[
    Path, typer.Argument(help="A run directory (runs/HASH).", show_default=False)
]

INTERRUPTED_EXIT = 130


def say(line: str) -> None:
    """One progress line on stderr, as it is; a stderr that cannot be written (full,
    closed) is silenced, and the exit code speaks for the command."""
    try:
        err.print(line, markup=False, highlight=False, soft_wrap=True)
        err.file.flush()
    except OSError:
        silence(err.file)


def progress_say() -> Callable[[str], None]:
    """``say`` for a command's progress lines: as they are in a terminal, and with a
    time stamp when stderr is a log (a pipe, a file, CI)."""
    if err.is_terminal:
        return say
    return lambda line: say(f"[{datetime.now():%H:%M:%S}] {line}")


def _interrupt(signum: int, _frame: object) -> None:
    # End every LIGGGHTS first: worker threads wait on them, not on this signal.
    stop_all_runs()
    raise KeyboardInterrupt(signal.Signals(signum).name)


@contextlib.contextmanager
def user_errors() -> Iterator[None]:
    """Turn a DemcalError into one line on stderr and exit code 2; an interrupt
    (Ctrl-C, SIGTERM) ends all LIGGGHTS runs and exits 130, keeping what finished."""
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    except (KeyboardInterrupt, RunInterrupted):
        stop_all_runs()
        say(
            "demcal: interrupted: LIGGGHTS stopped; finished runs and the journal are kept, "
            "run the same command to resume"
        )
        raise typer.Exit(INTERRUPTED_EXIT) from None
    except DemcalError as error:
        say(f"demcal: error: {error}")
        raise typer.Exit(2) from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def case_source(path: Path | None) -> Path:
    """The case the command line names, or the reference case, said on stderr first."""
    if path is not None:
        return path
    say(
        f"no case given: the packaged reference case {REFERENCE_CASE} "
        "(the thesis's glass spheres, Table 4.13, read by chord)"
    )
    return Path(REFERENCE_CASE)


def cli_case(
    path: Path | None, sets: list[str] | None, values: Mapping[str, Any] | None = None
) -> Case:
    """The case file (or the reference case, `case_source`) with its ``--set``
    overrides, then the command's own options (``--seed``, ``--np``, …) as typed values;
    options left unset (None) change nothing."""
    path = case_source(path)
    case = load_case(path, sets or [])
    given = {key: value for key, value in (values or {}).items() if value is not None}
    case = case.with_values(given, str(path)) if given else case
    for warning in unit_slips(case):
        say(f"warning: {warning}")
    return case
