"""The one exception family of demcal.

The CLI turns any `DemcalError` into one line on stderr and exit code 2; anything
else is a bug and keeps its traceback.
"""


class DemcalError(Exception):
    """Base of every error demcal raises on purpose."""


class CaseError(DemcalError):
    """A case file (or a ``--set`` override) is unreadable or invalid.

    The message names the file or the key path and what would be valid.
    """


class SetupError(DemcalError):
    """The machine cannot run the case: LIGGGHTS or mpirun missing, output not writable."""


class RunFailed(DemcalError):
    """LIGGGHTS crashed, was killed, timed out, or logged an ERROR."""


class UnstableRun(RunFailed):
    """The run showed numerical instability (time step over the stable limit, energy blow-up)."""


class DumpError(DemcalError):
    """A LIGGGHTS dump file is missing, truncated or malformed."""


class MeasureError(DemcalError):
    """The heap cannot be measured (no grains on the plate, a flank with too few points)."""
