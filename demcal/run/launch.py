"""Start and stop LIGGGHTS: the profile's command in a run directory, stdin closed, in
its own process group, its screen streamed to ``screen.txt`` and scanned line by line;
past the wall-clock limit, or on Ctrl-C/SIGTERM, the whole group is killed.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from demcal.core.errors import RunInterrupted, SetupError
from demcal.core.owned_files import replace_owned
from demcal.run.logscan import LogScan, scan_line

SCREEN_NAME = "screen.txt"
# How long LIGGGHTS gets to end after SIGTERM before it is killed.
TERM_GRACE_S = 5.0


@dataclass(frozen=True)
class RunProgress:
    """How far a running LIGGGHTS has come, as its screen tells it."""

    stage: str  # fill, settle, gates, rest (start before the first marker; waiting)
    simulated_s: float
    on_plate: int | None  # grains on the plate at the latest rest check
    elapsed_s: float  # wall time since LIGGGHTS started
    note: str | None = None  # what a waiting run waits for (another demcal's lock)

    def describe(self) -> str:
        """As `demcal run` shows it: stage, simulated time, grains on the plate."""
        if self.note is not None:
            return self.note
        plate = f" · {self.on_plate} grains on the plate" if self.on_plate is not None else ""
        return f"{self.stage} · {self.simulated_s:.2f} s simulated{plate}"


Progress = Callable[[RunProgress], None]


@dataclass(frozen=True)
class Execution:
    """How the LIGGGHTS process ended."""

    exit_code: int | None
    wall_s: float
    timed_out: bool
    scan: LogScan
    wall_clock_limit_s: float = float("inf")


_live: set[subprocess.Popen[str]] = set()
_live_lock = threading.Lock()
_stopping = threading.Event()


STOP_WAIT_S = 5.0  # how long an interrupted demcal waits for its runs to be gone


def stop_all_runs() -> None:
    """End every LIGGGHTS this process started (called on SIGINT/SIGTERM).

    Runs ended this way raise RunInterrupted instead of recording a failure, so a
    resumed calibration measures them again rather than counting them as failed.
    """
    _stopping.set()
    with _live_lock:
        processes = list(_live)
    for process in processes:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    # demcal exits only once its runs are gone: on a loaded machine a killed group can
    # outlive the signal by a moment, and a user who reruns at once must not meet it
    deadline = time.monotonic() + STOP_WAIT_S
    for process in processes:
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=max(0.0, deadline - time.monotonic()))
        while time.monotonic() < deadline:
            try:
                os.killpg(process.pid, 0)  # any process of the group (an MPI rank) left?
            except (ProcessLookupError, PermissionError):
                break
            time.sleep(0.02)


def _kill_group(process: subprocess.Popen[str]) -> None:
    """End LIGGGHTS and everything it started (mpirun ranks): TERM, then KILL."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=TERM_GRACE_S)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


@dataclass
class _ScreenPump:
    """LIGGGHTS' screen into screen.txt and the log scan, line by line, telling
    ``on_progress`` of every marker and thermo row (simulated time = step ×
    ``time_step_s``; spheres on the plate / ``grains_per_atom`` grains)."""

    scan: LogScan
    on_progress: Progress | None
    time_step_s: float
    grains_per_atom: int
    start: float

    def __call__(self, process: subprocess.Popen[str], screen_fd: int) -> None:
        scan, in_thermo = self.scan, False
        assert process.stdout is not None
        # a screen log planted as a link or a FIFO was refused before LIGGGHTS started
        with os.fdopen(screen_fd, "w", encoding="utf-8") as screen:
            for line in process.stdout:
                screen.write(line)
                was_step = scan.last_step
                in_thermo = scan_line(scan, line, in_thermo)
                if line.startswith("DEMCAL ") or scan.last_step != was_step:
                    self._tell()

    def _tell(self) -> None:
        if self.on_progress is None:
            return
        scan = self.scan
        plate = scan.checks[-1].on_plate // self.grains_per_atom if scan.checks else None
        self.on_progress(
            RunProgress(
                stage=scan.stage or "start",
                simulated_s=scan.last_step * self.time_step_s,
                on_plate=plate,
                elapsed_s=time.monotonic() - self.start,
            )
        )


def _start(command: list[str], run_dir: Path, screen_fd: int) -> subprocess.Popen[str]:
    """LIGGGHTS in its own session (a process group to stop whole), stdin closed, its
    screen piped; SetupError when it cannot start."""
    try:
        process = subprocess.Popen(
            command,
            cwd=run_dir,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            start_new_session=True,
        )
    except OSError as err:
        os.close(screen_fd)
        raise SetupError(f"cannot start {command[0]!r}: {err.strerror}") from None
    with _live_lock:
        _live.add(process)
    return process


def execute(
    command: list[str],
    run_dir: Path,
    wall_clock_limit_s: float,
    on_progress: Progress | None = None,
    time_step_s: float = 0.0,
    grains_per_atom: int = 1,
) -> Execution:
    """Run ``command`` in ``run_dir`` and wait for it (see the module docstring).

    ``on_progress`` hears of every marker and thermo row (simulated time = step ×
    ``time_step_s``; spheres on the plate / ``grains_per_atom`` grains). Raises
    SetupError when the command cannot start, RunInterrupted when demcal was told to
    stop while it ran.
    """
    scan = LogScan()
    start = time.monotonic()
    screen_fd = replace_owned(run_dir / SCREEN_NAME, "screen log")
    process = _start(command, run_dir, screen_fd)

    pump = _ScreenPump(scan, on_progress, time_step_s, grains_per_atom, start)
    reader = threading.Thread(target=pump, args=(process, screen_fd), daemon=True)
    reader.start()
    timed_out = False
    try:
        process.wait(timeout=wall_clock_limit_s)
    except subprocess.TimeoutExpired:
        timed_out = True
        _kill_group(process)
    except BaseException:
        # Ctrl-C or SIGTERM of demcal: leave no LIGGGHTS behind.
        _kill_group(process)
        raise
    finally:
        with _live_lock:
            _live.discard(process)
    reader.join(timeout=10)
    if _stopping.is_set():
        raise RunInterrupted(f"{run_dir}: interrupted; this run was not recorded")
    return Execution(
        exit_code=process.returncode,
        wall_s=time.monotonic() - start,
        timed_out=timed_out,
        scan=scan,
        wall_clock_limit_s=wall_clock_limit_s,
    )
