"""The one exception family of demcal.

The CLI turns any `DemcalError` into one line on stderr and exit code 2 (an
interrupt exits 130); anything else is a bug and keeps its traceback. A run that
ends badly is not an exception: its `RunResult` says ``failed``, ``unstable`` or
``not_settled`` and why (`demcal.run.status`).
"""

from __future__ import annotations

from typing import Literal


class DemcalError(Exception):
    """Base of every error demcal raises on purpose."""


class CaseError(DemcalError):
    """A case file (or a ``--set`` override, or a typed edit) is unreadable or invalid.

    The message names the file or the key path and what would be valid.
    """


class UsageError(DemcalError):
    """A command's options are out of range or do not go together (``--target 95``,
    ``--jobs`` beyond the cores, ``--scheduler`` without Dask)."""


class SetupError(DemcalError):
    """The machine cannot run the case: LIGGGHTS or mpirun missing, output not
    writable, a folder held by another demcal."""


class ReadError(DemcalError):
    """A file demcal wrote earlier (a run's result, a journal, a study record) is
    missing, unreadable, or not what its folder should hold."""


class DumpError(ReadError):
    """A LIGGGHTS dump file is missing, truncated or malformed."""


# Why a run that LIGGGHTS finished has no angle (RunResult.failure): the free surface is
# too low to be a heap (Zhou's 0°), the bed stood where it was (it did not flow off the
# plate), or another measurement failure; ``simulation``: LIGGGHTS itself failed.
Failure = Literal["no_heap", "did_not_flow", "measurement", "simulation"]


class MeasureError(DemcalError):
    """The heap cannot be measured (no grains on the plate, a flank with too few points);
    ``reason`` says which kind of failure it is, for the run's result."""

    def __init__(self, message: str, reason: Failure = "measurement") -> None:
        super().__init__(message)
        self.reason: Failure = reason


class RunInterrupted(DemcalError):
    """demcal was interrupted (Ctrl-C, SIGTERM) while LIGGGHTS ran; nothing was recorded."""
