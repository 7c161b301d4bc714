"""`demcal run`: one simulation — the flow box's four angles, β and pictures, or the
shear cell's μ_eff and curve."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from demcal.cli.common import (
    CasePath,
    JsonOption,
    SetOption,
    cli_case,
    out,
    user_errors,
)
from demcal.cli.options import ViewOption
from demcal.core.numbers import count_parser

if TYPE_CHECKING:
    from demcal.case import Case
    from demcal.measure.bed import BedNumbers
    from demcal.run.result import RunResult


def run(
    case_path: CasePath = None,
    seed: Annotated[
        int | None,
        typer.Option(help="Random seed (run.seed).", parser=count_parser(None)),
    ] = None,
    sets: SetOption = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Folder of run directories.")] = Path(
        "runs"
    ),
    np: Annotated[
        int | None,
        typer.Option("--np", help="MPI ranks (mpi_ranks).", parser=count_parser(None)),
    ] = None,
    oversubscribe: Annotated[
        bool, typer.Option(metavar="", help="Allow more MPI ranks than this machine has cores.")
    ] = False,
    plot: Annotated[
        bool,
        typer.Option(metavar="", help="Draw the profiles and flank fits to RUN_DIR/profile.png."),
    ] = True,
    render: Annotated[
        bool, typer.Option(metavar="", help="Draw the final heap (pyvista) to RUN_DIR/heap.png.")
    ] = True,
    view: ViewOption = None,
    as_json: JsonOption = False,
) -> None:
    """Run one simulation: the flow box's four-sided angle of repose, or (scene:
    shear_cell) the shear cell's friction μ_eff."""
    # the library is imported here, not at the top, so that `demcal --help` and the other
    # commands do not wait for what only a run needs
    from demcal.cli.progress import run_progress
    from demcal.report.render import run_pictures
    from demcal.run.profile import check_cores
    from demcal.run.runner import run_case

    with user_errors():
        case = cli_case(case_path, sets, {"run.seed": seed, "mpi_ranks": np, "measure.view": view})
        check_cores(case.mpi_ranks, oversubscribe, "mpi_ranks")
        called = time.monotonic()
        label = f"{case.name} seed {case.run.seed}"
        with run_progress(label) as on_progress:
            result = run_case(case, out_dir, on_progress=on_progress)
        call_s = time.monotonic() - called
        pictures = run_pictures(result, profile=plot, heap=render)
    if as_json:
        shown = {**result.stored(), "cached": result.cached, **pictures}
        sys.stdout.write(json.dumps(shown, indent=2) + "\n")
    else:
        _print_run(case, result, pictures, call_s)
    if not result.ok:
        raise typer.Exit(1)


def bed_line(bed: BedNumbers) -> str:
    """The run's other numbers in one line (demcal.measure.bed)."""
    return (
        f"retained {bed.retained_fraction:.1%} of the mass · settled bed "
        f"{bed.bed_bulk_density_kg_m3:.0f} kg/m³, porosity {bed.bed_porosity:.3f} (central "
        f"region; whole bed {bed.bed_porosity_whole:.3f}) · heap "
        f"{bed.heap_bulk_density_kg_m3:.0f} kg/m³, porosity {bed.heap_porosity:.3f}"
    )


def _print_run(case: Case, result: RunResult, pictures: dict[str, str], call_s: float) -> None:
    from demcal.cli.show import print_angles, print_shear

    cached = " (cached)" if result.cached else ""
    out.print(f"{case.name}  seed {result.seed}  status [bold]{result.status}[/]{cached}")
    out.print(f"  {result.message}", markup=False)
    if result.rerun_because and not result.cached:
        out.print(f"  earlier result not reused: {result.rerun_because}", markup=False)
    if result.shear is not None:
        print_shear(result.shear, case.particles.diameter_m)
    elif result.ok:
        print_angles(result.angles(), result.beta_fit_stderr, result.reading, result.readings)
        out.print(
            f"  grains on plate {result.n_on_plate} of {result.n_particles}"
            f" · simulated {result.simulated_time_s or 0.0:.2f} s · Δt {result.time_step_s:.3g} s"
            f" ({case.run.time_step_fraction:g} T_R)"
        )
        if result.bed is not None:
            out.print(f"  {bed_line(result.bed)}", markup=False)
    if result.flow is not None:
        f = result.flow
        out.print(
            f"  drain: 20–80 % in {f.drain_time_20_80_s:.2f} s, initially "
            f"{f.initial_mass_flow_kg_s:.3g} kg/s, {f.drained_fraction:.0%} of the bed drained"
        )
    if result.cached:
        out.print(
            f"  cached: this call took {call_s:.1f} s; the run took {result.wall_time_s:.1f} s "
            f"when it ran (LIGGGHTS {result.liggghts_wall_s:.1f} s)"
        )
    else:
        out.print(
            f"  wall time {result.wall_time_s:.1f} s (LIGGGHTS {result.liggghts_wall_s:.1f} s)"
        )
    lines = {
        "run directory": result.run_dir,
        "profiles and fits": pictures.get("profile_png"),
        "heap picture": pictures.get("heap_png"),
        "shear curve": pictures.get("shear_png"),
        "no heap picture:": pictures.get("heap_png_error"),
    }
    for label, value in lines.items():
        if value:
            out.print(f"  {label} {value}", markup=False, soft_wrap=True)
