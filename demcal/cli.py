"""The ``demcal`` command line: argument parsing, progress and one-line errors.

Every `DemcalError` becomes one line on stderr and exit code 2; a run that ends but
not ``ok`` exits 1. The work itself lives in the library modules.
"""

from __future__ import annotations

import contextlib
import json
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn
from rich.table import Table

from demcal import __version__
from demcal.atomic import write_text_atomic
from demcal.calibration import CalibrationRequest, calibrate
from demcal.case import Case, apply_override, case_from_dict, load_case, read_case_data
from demcal.checks import worst
from demcal.deck import render_deck
from demcal.diagnose import diagnose
from demcal.dump import read_final_snapshot
from demcal.errors import DemcalError
from demcal.executor import ExecutorKind, make_executor
from demcal.export import export_run
from demcal.formatting import cell
from demcal.render import plot_profiles, render_heap
from demcal.report_html import write_report
from demcal.repose import Frame, ReposeResult, measure_heap
from demcal.runner import (
    FINAL_DUMP,
    RunInterrupted,
    frame_of,
    measure_final_state,
    reading_of,
    run_case,
    stop_all_runs,
)
from demcal.scene import plan_scene
from demcal.shapes import shape_table
from demcal.study import (
    cheapest_sentence,
    fidelity,
    fidelity_markdown,
    parse_vary,
    plot_fidelity,
    plot_sweep,
    run_row,
    sweep,
    write_study_record,
)

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    help="Calibrate DEM material parameters against the flow-box angle of repose (LIGGGHTS).",
)
out = Console()
err = Console(stderr=True)

CasePath = Annotated[Path, typer.Argument(help="Case file (YAML).", show_default=False)]
SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a case value: key.path=value (repeatable)."),
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print JSON on stdout, nothing else.")]
JobsOption = Annotated[int, typer.Option(help="Runs at once.", min=1)]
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


INTERRUPTED_EXIT = 130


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
        err.print(
            "demcal: interrupted: LIGGGHTS stopped; finished runs and the journal are kept, "
            "run the same command to resume",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(INTERRUPTED_EXIT) from None
    except DemcalError as error:
        err.print(f"demcal: error: {error}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _version(value: bool) -> None:
    if value:
        out.print(f"demcal {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
) -> None:
    """demcal: the flow-box angle of repose from real LIGGGHTS runs."""


def _load(case_path: Path, sets: list[str] | None, extra: list[str]) -> Case:
    return load_case(case_path, [*(sets or []), *extra])


@app.command()
def run(
    case_path: CasePath,
    seed: Annotated[int | None, typer.Option(help="Random seed (run.seed).")] = None,
    sets: SetOption = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Folder of run directories.")] = Path(
        "runs"
    ),
    np: Annotated[int | None, typer.Option("--np", help="MPI ranks (mpi_ranks).")] = None,
    plot: Annotated[
        bool, typer.Option(help="Draw the profiles and flank fits to RUN_DIR/profile.png.")
    ] = True,
    render: Annotated[
        bool, typer.Option(help="Draw the final heap (pyvista) to RUN_DIR/heap.png.")
    ] = True,
    as_json: JsonOption = False,
) -> None:
    """Run one flow-box simulation and measure the four-sided angle of repose."""
    with user_errors():
        extra = []
        if seed is not None:
            extra.append(f"run.seed={seed}")
        if np is not None:
            extra.append(f"mpi_ranks={np}")
        case = _load(case_path, sets, extra)
        result = _run_with_progress(case, out_dir, show=not as_json and err.is_terminal)
        if plot and result["status"] == "ok":
            run_dir = Path(result["run_dir"])
            _, heap = measure_final_state(run_dir, case)
            result["profile_png"] = str(plot_profiles(heap, run_dir / "profile.png", case.name))
        if render and (Path(result["run_dir"]) / FINAL_DUMP).exists():
            try:
                result["heap_png"] = str(render_heap(result["run_dir"]))
            except DemcalError as error:  # the run stands; only its picture is missing
                result["heap_png_error"] = str(error)
    if as_json:
        sys.stdout.write(json.dumps(result, indent=2) + "\n")
    else:
        _print_run(case, result)
    if result["status"] != "ok":
        raise typer.Exit(1)


def _run_with_progress(case: Case, out_dir: Path, show: bool) -> dict[str, Any]:
    if not show:
        return run_case(case, out_dir)
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:.2f} / {task.total:.0f} s simulated · {task.fields[stage]}"),
    )
    with Progress(*columns, console=err, transient=True) as progress:
        task = progress.add_task(case.name, total=case.run.max_time_s, stage="start")

        def update(sim_time: float, stage: str) -> None:
            progress.update(task, completed=sim_time, stage=stage)

        return run_case(case, out_dir, on_progress=update)


def _print_run(case: Case, result: dict[str, Any]) -> None:
    cached = " (cached)" if result.get("cached") else ""
    out.print(f"{case.name}  seed {result['seed']}  status [bold]{result['status']}[/]{cached}")
    out.print(f"  {result['message']}", markup=False)
    if result.get("rerun_because") and not result.get("cached"):
        out.print(f"  earlier result not reused: {result['rerun_because']}", markup=False)
    if result["status"] == "ok":
        _print_angles(result)
        out.print(
            f"  grains on plate {result['n_on_plate']} of {result['n_particles']}"
            f" · simulated {result['simulated_time_s']:.2f} s · Δt {result['time_step_s']:.3g} s"
            f" ({case.run.time_step_fraction:g} T_R)"
        )
    out.print(
        f"  wall time {result['wall_time_s']:.1f} s (LIGGGHTS {result['liggghts_wall_s']:.1f} s)"
    )
    out.print(f"  run directory {result['run_dir']}", markup=False, soft_wrap=True)
    if result.get("profile_png"):
        out.print(f"  profiles and fits {result['profile_png']}", markup=False, soft_wrap=True)
    if result.get("heap_png"):
        out.print(f"  heap picture {result['heap_png']}", markup=False, soft_wrap=True)
    if result.get("heap_png_error"):
        out.print(f"  no heap picture: {result['heap_png_error']}", markup=False, soft_wrap=True)


def _print_angles(result: dict[str, Any]) -> None:
    reading = result.get("reading") or {}
    method = reading.get("method", "?")
    if method == "fit":
        method = f"fit over {reading['band'][0]:g}–{reading['band'][1]:g} of the heap height"
    out.print(f"  angle of repose (°), reading: {method}")
    table = Table(box=None, padding=(0, 2))
    table.add_column("flank")
    table.add_column("front", justify="right")
    table.add_column("back", justify="right")
    table.add_column("mean", justify="right")
    for side in ("left", "right"):
        table.add_row(
            side,
            cell(result[f"beta_{side}_front"], ".1f"),
            cell(result[f"beta_{side}_back"], ".1f"),
            cell(result[f"beta_{side}"], ".1f"),
        )
    out.print(table)
    fit = result.get("beta_fit_stderr")
    shown = f" ± {fit:.1f} (flank fits)" if fit is not None else ""
    out.print(f"  [bold]β = {cell(result['beta'], '.1f')}°[/]{shown}")
    others = [
        f"{name} {cell(values.get('beta'), '.1f')}°"
        for name, values in (result.get("readings") or {}).items()
        if "beta" in values
    ]
    if others:
        out.print(f"  readings of this heap: {', '.join(others)}", markup=False)


@app.command()
def measure(
    dump: Annotated[Path, typer.Argument(help="A LIGGGHTS dump custom file.", show_default=False)],
    case_path: Annotated[
        Path | None,
        typer.Option("--case", help="Case whose frame and reading to use (default: flowbox.md)."),
    ] = None,
    plot: Annotated[
        Path | None, typer.Option(help="Draw the profiles and flank fits to this PNG.")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """Measure the four-sided angle of repose of a dumped heap."""
    with user_errors():
        if case_path is not None:
            case = load_case(case_path)
            frame, reading = frame_of(plan_scene(case)), reading_of(case)
        else:
            frame, reading = Frame.reference(), None
        snapshot = read_final_snapshot(dump)
        heap = measure_heap(
            snapshot.column("x"),
            snapshot.column("y"),
            snapshot.column("z"),
            snapshot.column("radius"),
            frame,
            reading,
        )
    if plot is not None:
        with user_errors():
            try:
                plot_profiles(heap, plot, dump.name)
            except OSError as error:
                raise DemcalError(f"{plot}: cannot write the plot ({error.strerror})") from None
    summary = heap.summary()
    if as_json:
        sys.stdout.write(json.dumps(summary, indent=2) + "\n")
        return
    _print_measure(heap)


def _print_measure(heap: ReposeResult) -> None:
    result = heap.summary()
    _print_angles(result)
    out.print(f"  grains on plate {heap.n_on_plate}")


@app.command()
def deck(case_path: CasePath, sets: SetOption = None) -> None:
    """Print the rendered LIGGGHTS deck of a case (nothing is run)."""
    with user_errors():
        text = render_deck(plan_scene(_load(case_path, sets, [])))
    sys.stdout.write(text)


@app.command("calibrate")
def calibrate_command(
    case_path: CasePath,
    target: Annotated[float, typer.Option(help="Measured angle of repose to match (°).")],
    tolerance: Annotated[
        float | None,
        typer.Option(help="Tolerance floor (°); the tolerance is max(this, 2 standard errors)."),
    ] = None,
    replicates: Annotated[int | None, typer.Option(help="Seeds per rung (default 3).")] = None,
    max_runs: Annotated[int | None, typer.Option(help="Budget of LIGGGHTS runs (30).")] = None,
    jobs: JobsOption = 1,
    out_dir: Annotated[
        Path | None,
        typer.Option("--out", help="Calibration folder (default calibrations/NAME_TARGETdeg)."),
    ] = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    fresh: Annotated[bool, typer.Option(help="Start over instead of resuming.")] = False,
    oversubscribe: Annotated[
        bool, typer.Option(help="Allow jobs × MPI ranks above the core count.")
    ] = False,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """Find μs and μr whose β matches TARGET: the friction ladder, resumable."""
    extra = [*(sets or [])]
    for key, value in (
        ("tolerance_deg", tolerance),
        ("replicates", replicates),
        ("max_runs", max_runs),
    ):
        if value is not None:
            extra.append(f"calibration.{key}={value}")
    request = CalibrationRequest(
        case_path=case_path,
        target=target,
        out_dir=out_dir,
        runs_dir=runs_dir,
        overrides=tuple(extra),
        jobs=jobs,
        fresh=fresh,
        oversubscribe=oversubscribe,
        executor=executor,  # type: ignore[arg-type]  # checked below
        scheduler=scheduler,
    )

    def progress(line: str) -> None:
        err.print(line, markup=False, highlight=False)

    with user_errors():
        _executor_kind(executor)
        summary = calibrate(request, on_progress=progress)
    if as_json:
        sys.stdout.write(json.dumps(summary, indent=2) + "\n")
    else:
        out.print(f"[bold]{summary['status']}[/]: {summary['message']}")
        out.print(
            f"  μs_pp {summary['mu_s_pp']:g}  μr_pp {summary['mu_r_pp']:g}  "
            f"μs_pw {summary['mu_s_pw']:g}  μr_pw {summary['mu_r_pw']:g}"
            f"  ({summary['rolling_friction_convention']})"
        )
        out.print(
            f"  runs {summary['runs']} · wall time {summary['wall_time_s']:.0f} s · "
            f"case {summary['calibrated_case']}",
            markup=False,
        )
        for warning in summary["warnings"]:
            out.print(f"  warning: {warning}", markup=False)
    if summary["status"] != "converged":
        raise typer.Exit(1)


RunDirArgument = Annotated[
    Path, typer.Argument(help="A run directory (runs/HASH).", show_default=False)
]


@app.command("render")
def render_command(
    run_dir: RunDirArgument,
    out_png: Annotated[
        Path | None, typer.Option("--out", help="PNG to write (default RUN_DIR/heap.png).")
    ] = None,
) -> None:
    """Draw a run's final heap with its fitted flanks and four angles (off-screen)."""
    with user_errors():
        path = render_heap(run_dir, out_png)
    out.print(str(path), markup=False)


@app.command("export")
def export_command(
    run_dir: RunDirArgument,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Folder for the VTK files (default RUN_DIR/vtk).")
    ] = None,
) -> None:
    """Write a run's grains (final state and any time series) and box as VTK for ParaView."""
    with user_errors():
        paths = export_run(run_dir, out_dir)
    out.print(f"{len(paths)} files in {paths[0].parent}", markup=False)


@app.command("report")
def report_command(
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
    with user_errors():
        path = write_report(folder, out_html)
    out.print(str(path), markup=False)


@app.command()
def shapes(as_json: JsonOption = False) -> None:
    """List the particle-shape library against the thesis's Tables 4.14–4.16."""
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


@app.command("check")
def check_command(
    case_path: CasePath,
    sets: SetOption = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Folder of run directories.")] = Path(
        "runs"
    ),
    as_json: JsonOption = False,
) -> None:
    """Numerical checks of a case, and of its finished run if it has one; exit 1 on a fail."""
    with user_errors():
        diagnosis = diagnose(_load(case_path, sets, []), out_dir)
    groups = [("before the run", diagnosis.before)]
    if diagnosis.after is not None:
        groups.append((f"the run in {diagnosis.run_dir}", diagnosis.after))
    if as_json:
        data = {
            "run_dir": str(diagnosis.run_dir),
            "status": diagnosis.status,
            "before": [c.as_dict() for c in diagnosis.before],
            "after": None if diagnosis.after is None else [c.as_dict() for c in diagnosis.after],
        }
        sys.stdout.write(json.dumps(data, indent=2) + "\n")
    else:
        for title, checks in groups:
            out.print(f"{title}:", markup=False)
            table = Table(box=None, padding=(0, 2))
            for column in ("check", "value", "warn >", "fail >", ""):
                table.add_column(column, justify="left" if column in ("check", "") else "right")
            for c in checks:
                colour = {"pass": "green", "warn": "yellow", "fail": "red"}[c.verdict]
                table.add_row(
                    c.name, f"{c.value:.3g}", f"{c.warn_above:g}", f"{c.fail_above:g}",
                    f"[{colour}]{c.verdict}[/]",
                )  # fmt: skip
            out.print(table)
        if diagnosis.after is None:
            out.print(f"no finished run of this case in {out_dir}", markup=False)
    if worst(diagnosis.before + (diagnosis.after or [])) == "fail":
        raise typer.Exit(1)


study_app = typer.Typer(no_args_is_help=True, help="Studies over many runs.")
app.add_typer(study_app, name="study")


def _study_case(case_path: Path, sets: list[str] | None) -> tuple[dict[str, Any], str]:
    """The case mapping with its --set overrides, validated, and its name."""
    data = read_case_data(case_path)
    for assignment in sets or []:
        data = apply_override(data, assignment)
    return data, case_from_dict(data, str(case_path)).name


class _StudyRuns:
    """The progress line of each finished study run, and the runs for study.json."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    def __call__(self, point: Any, result: dict[str, Any]) -> None:
        beta = result["beta"]
        shown = f"{beta:.2f}°" if beta is not None else result["status"]
        cached = " (cached)" if result.get("cached") else ""
        err.print(f"{point.key}={point.value} seed {result['seed']}: {shown}{cached}", markup=False)
        self.rows.append(run_row(point, result))


def _executor_kind(name: str) -> ExecutorKind:
    if name not in ("local", "dask"):
        raise DemcalError(f"--executor {name!r}: choose local or dask")
    return name  # type: ignore[return-value]


@contextlib.contextmanager
def _writing(folder: Path) -> Iterator[None]:
    """Create a study folder and turn a failed write into one DemcalError."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        yield
    except OSError as error:
        raise DemcalError(f"{folder}: cannot write the study ({error.strerror})") from None


@study_app.command("sweep")
def study_sweep(
    case_path: CasePath,
    vary: Annotated[
        list[str], typer.Option(help="KEY=V1,V2,... : a case key and its values (repeatable).")
    ],
    seeds: Annotated[int, typer.Option(help="Seeds per value.", min=1)] = 3,
    jobs: JobsOption = 1,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Study folder (default studies/NAME_sweep).")
    ] = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """One-factor sweeps: β (mean ± stderr over seeds) for each value of each key."""
    with user_errors():
        data, name = _study_case(case_path, sets)
        folder = out_dir or Path("studies") / f"{name}_sweep"
        parsed = [parse_vary(v) for v in vary]
        runs = _StudyRuns()
        with make_executor(_executor_kind(executor), runs_dir, jobs, scheduler) as pool:
            table = sweep(data, str(case_path), parsed, seeds, pool, on_result=runs)
        with _writing(folder):
            write_text_atomic(folder / "sweep.csv", table.to_csv(index=False, float_format="%.6g"))
            plot_sweep(table, folder / "sweep.png")
            write_study_record(folder, "sweep", data, runs.rows)
    if as_json:
        sys.stdout.write(table.to_json(orient="records", indent=2) + "\n")
        return
    shown = Table(box=None, padding=(0, 2))
    for column in ("key", "value", "β", "± seeds", "± fit", "E", "sd", "n", "wall s", "statuses"):
        shown.add_column(column)
    for _, row in table.iterrows():
        shown.add_row(
            row["key"], str(row["value"]),
            *(cell(row[k], ".1f") for k in
              ("beta_mean", "beta_stderr", "beta_fit_error", "beta_error", "beta_sd")),
            str(row["n_seeds"]), f"{row['wall_time_s']:.0f}", row["statuses"],
        )  # fmt: skip
    out.print(shown)
    out.print(f"  {folder / 'sweep.csv'} · {folder / 'sweep.png'}", markup=False)


@study_app.command("fidelity")
def study_fidelity(
    case_path: CasePath,
    seeds: Annotated[
        int, typer.Option(help="Seeds per setting (the reference gets 2×).", min=1)
    ] = 3,
    knob: Annotated[
        list[str] | None,
        typer.Option(
            help="KEY=V1,V2,... with the most careful value first (repeatable); default: time "
            "step, rest threshold and hold, fixed end times, rest-check and dump intervals, "
            "MPI ranks, and scale."
        ),
    ] = None,
    jobs: JobsOption = 1,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Study folder (default studies/NAME_fidelity).")
    ] = None,
    runs_dir: RunsOption = Path("runs"),
    sets: SetOption = None,
    executor: ExecutorOption = "local",
    scheduler: SchedulerOption = None,
    as_json: JsonOption = False,
) -> None:
    """Error in β against run time for each knob, around the most careful setting."""
    with user_errors():
        data, name = _study_case(case_path, sets)
        folder = out_dir or Path("studies") / f"{name}_fidelity"
        knobs = None
        if knob:
            knobs = {key: (values, values[0]) for key, values in map(parse_vary, knob)}
        runs = _StudyRuns()
        with make_executor(_executor_kind(executor), runs_dir, jobs, scheduler) as pool:
            table, reference = fidelity(data, str(case_path), seeds, pool, knobs, on_result=runs)
        with _writing(folder):
            write_text_atomic(
                folder / "fidelity.csv", table.to_csv(index=False, float_format="%.6g")
            )
            plot_fidelity(table, reference, folder / "fidelity.png")
            write_text_atomic(folder / "fidelity.md", fidelity_markdown(table, reference, name))
            conclusion = cheapest_sentence(table, reference)
            write_study_record(folder, "fidelity", data, runs.rows, reference, conclusion)
    if as_json:
        sys.stdout.write(
            json.dumps(
                {"reference": reference, "rows": json.loads(table.to_json(orient="records"))},
                indent=2,
                default=str,
            )
            + "\n"
        )
        return
    out.print((folder / "fidelity.md").read_text(), markup=False)
