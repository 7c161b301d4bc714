"""The ``demcal`` command line: thin typer commands over the library, one module per
group (after janus-core's cli/). Every `DemcalError` becomes one line on stderr and
exit code 2; a run that ends but not ``ok`` exits 1.
"""

from __future__ import annotations

import sys
from typing import Annotated, Any

import typer
from typer._click import exceptions as click_errors  # typer 0.29 carries its own click
from typer.core import TyperGroup

from demcal import __version__
from demcal.cli import calibrate, inspect, measure, outputs, run, sensitivity, study, validate
from demcal.cli.common import out, say
from demcal.cli.streams import is_stream_error, os_error_line, prepare_streams, silence
from demcal.core.text import control_in_arguments


class OneLineErrors(TyperGroup):
    """Usage errors (a missing argument, ``--seed 0x10``, ``--jobs 0``) as demcal's one
    line and exit code 2, instead of click's boxed help."""

    def main(self, *args: Any, standalone_mode: bool = True, **kwargs: Any) -> Any:
        kwargs["prog_name"] = "demcal"  # also under a test runner, which would say "root"
        closed = prepare_streams()
        argv = args[0] if args and args[0] is not None else kwargs.get("args")
        refusal = closed or control_in_arguments(sys.argv[1:] if argv is None else argv)
        if refusal is not None:  # a path's text never reaches a generated file
            say(f"demcal: error: {refusal}")
            if not standalone_mode:
                return 2
            sys.exit(2)
        try:
            # args are click's (args, prog_name, complete_var): none is standalone_mode
            code = super().main(*args, standalone_mode=False, **kwargs)  # type: ignore[misc]
            sys.stdout.flush()  # a full stdout fails here, inside the handlers below
        except click_errors.NoArgsIsHelpError as error:  # bare `demcal`: the help
            error.show()
            code = 2
        except click_errors.UsageError as error:
            where = error.ctx.command_path if error.ctx is not None else "demcal"
            # typer validates a parser's value through pydantic, which prefixes its text
            message = error.format_message().replace("Value error, ", "")
            say(f"demcal: error: {where}: {message} (see {where} --help)")
            code = 2
        except click_errors.ClickException as error:
            say(f"demcal: error: {error.format_message()}")
            code = error.exit_code
        except typer.Abort:
            code = 130
        except OSError as error:  # the environment: a full stdout or disk, a long name
            if is_stream_error(error):
                silence(sys.stdout)
            say(f"demcal: error: {os_error_line(error)}")
            code = 2
        if not standalone_mode:
            return code
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    cls=OneLineErrors,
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
        bool,
        typer.Option(
            "--version", metavar="", callback=_version, is_eager=True, help="Show the version."
        ),
    ] = False,
) -> None:
    """demcal: the flow-box angle of repose from real LIGGGHTS runs."""


app.command("run")(run.run)
app.command("measure")(measure.measure)
app.command("deck")(inspect.deck)
app.command("check")(inspect.check)
app.command("calibrate")(calibrate.calibrate_command)
app.command("render")(outputs.render)
app.command("export")(outputs.export)
app.command("report")(outputs.report)
app.command("shapes")(outputs.shapes)
app.command("cases")(outputs.cases)
app.command("init")(outputs.init)
study.study_app.command("validate")(validate.validate_command)
study.study_app.command("sensitivity")(sensitivity.sensitivity_command)
app.add_typer(study.study_app, name="study")
