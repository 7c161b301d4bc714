"""The ``demcal`` command line: thin typer commands over the library, one module per
group (after janus-core's cli/). Every `DemcalError` becomes one line on stderr and
exit code 2; a run that ends but not ``ok`` exits 1.
"""

from __future__ import annotations

from typing import Annotated

import typer

from demcal import __version__
from demcal.cli import calibrate, inspect, outputs, run, study
from demcal.cli.common import out

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    help="Calibrate DEM material parameters against the flow-box angle of repose (LIGGGHTS).",
)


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


app.command("run")(run.run)
app.command("measure")(inspect.measure)
app.command("deck")(inspect.deck)
app.command("check")(inspect.check)
app.command("calibrate")(calibrate.calibrate_command)
app.command("render")(outputs.render)
app.command("export")(outputs.export)
app.command("report")(outputs.report)
app.command("shapes")(outputs.shapes)
app.add_typer(study.study_app, name="study")
