"""A run's progress as a person can follow it: live in a terminal (rich), and as plain
timestamped lines when stderr is a pipe, a file or CI, at least every few seconds."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import datetime

from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

from demcal.cli.common import err, say
from demcal.run.launch import RunProgress

# A plain progress line at least this often (wall seconds), LIGGGHTS' output or not.
HEARTBEAT_S = 3.5


def _describe(state: RunProgress | None) -> str:
    return "starting LIGGGHTS" if state is None else state.describe()


class PlainLines:
    """Timestamped lines on stderr: at every stage change, and a heartbeat."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.started = time.monotonic()
        self.state: RunProgress | None = None
        self.stage = ""
        self.lock = threading.Lock()
        self.said_at = self.started
        self.done = threading.Event()

    def line(self) -> None:
        with self.lock:
            self.said_at = time.monotonic()
            stamp = datetime.now().strftime("%H:%M:%S")
            elapsed = self.said_at - self.started
            say(f"[{stamp}] {self.label}: {_describe(self.state)} · {elapsed:.0f} s elapsed")

    def __call__(self, state: RunProgress) -> None:
        self.state = state
        if state.stage != self.stage:
            self.stage = state.stage
            self.line()

    def beat(self) -> None:
        while not self.done.wait(0.5):
            if time.monotonic() - self.said_at >= HEARTBEAT_S:
                self.line()


@contextmanager
def run_progress(label: str, quiet: bool = False) -> Iterator[Callable[[RunProgress], None] | None]:
    """The ``on_progress`` callback of one run (a no-op when ``quiet``)."""
    if quiet:
        yield None
        return
    if err.is_terminal:
        columns = (
            SpinnerColumn(),
            TextColumn("[bold]{task.description}[/] {task.fields[state]}"),
            TimeElapsedColumn(),
        )
        with Progress(*columns, console=err, transient=True) as bar:
            task = bar.add_task(label, state=_describe(None))
            yield lambda state: bar.update(task, state=_describe(state))
        return
    lines = PlainLines(label)
    ticker = threading.Thread(target=lines.beat, daemon=True)
    ticker.start()
    try:
        yield lines
    finally:
        lines.done.set()
        ticker.join(timeout=2)
