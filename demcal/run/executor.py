"""Where runs execute: a local pool on this machine, or Dask workers on a cluster.

Calibrations and studies hand each case to an `Executor` and wait on the
`concurrent.futures.Future` it returns. `LocalExecutor` runs them in threads here
(each thread waits on its own LIGGGHTS process); `DaskExecutor` sends them to the
workers of a ``dask.distributed`` scheduler, which run `demcal.run.runner.run_case` into a
run folder every worker can reach. Journals, ladders and tables stay on the client,
so a calibration resumes the same way whichever executor ran it.
"""

from __future__ import annotations

import logging
import os
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any, Literal
from urllib.parse import urlsplit

from demcal.case import Case
from demcal.core.errors import SetupError, UsageError
from demcal.core.folders import absolute
from demcal.core.text import escaped
from demcal.run.launch import Progress
from demcal.run.result import RunResult
from demcal.run.runner import run_case

RunFunction = Callable[[Case], RunResult]
# a run that reports its progress as it goes (stage, simulated time, grains on the plate)
WatchedRun = Callable[[Case, Progress], RunResult]
ExecutorKind = Literal["local", "dask"]
# How long to wait for a Dask scheduler to answer before saying it is not there.
DASK_CONNECT_TIMEOUT_S = 20.0
# A worker that has not answered by a run's wall-clock limit and this grace (s) is given
# up: its task is cancelled and the run sent to another worker, this many times.
ANSWER_GRACE_S = 60.0
UNANSWERED_RETRIES = 2


class Executor(ABC):
    """Runs cases; ``slots`` of them are kept in flight at once."""

    slots: int

    def lone_run_ranks(self, ranks: int) -> int:
        """MPI ranks for a run that would otherwise leave the other slots idle."""
        return ranks

    @abstractmethod
    def submit(self, case: Case, on_progress: Progress | None = None) -> Future[RunResult]:
        """Start one run; the future holds its RunResult. ``on_progress`` hears how far
        it has come where the executor can tell (a local run; not a Dask worker's)."""

    @abstractmethod
    def close(self) -> None:
        """Release the pool or the connection."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


class LocalExecutor(Executor):
    """``jobs`` runs at once on this machine, through ``run`` (normally run_case)."""

    def __init__(self, run: RunFunction, jobs: int = 1, watched: WatchedRun | None = None) -> None:
        self.run, self.watched = run, watched
        self.slots = max(1, jobs)
        self._pool = ThreadPoolExecutor(max_workers=self.slots, thread_name_prefix="demcal-run")

    def lone_run_ranks(self, ranks: int) -> int:
        # every slot's cores: a single-seed scout then uses the machine, not half of it
        return ranks * self.slots

    def submit(self, case: Case, on_progress: Progress | None = None) -> Future[RunResult]:
        if on_progress is not None and self.watched is not None:
            return self._pool.submit(self.watched, case, on_progress)
        return self._pool.submit(self.run, case)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def run_on_worker(case: Case, runs_dir: str) -> RunResult:
    """What a Dask worker runs: one case into the shared run folder (run_case's cache
    and locks work there as they do locally)."""
    return run_case(case, runs_dir)


class _LostConnectionFilter(logging.Filter):
    """Drops the client's records of a connection it could not make again."""

    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        while error is not None:
            if isinstance(error, OSError) or type(error).__name__ == "CommClosedError":
                return False
            error = error.__cause__ or error.__context__
        return True


class DaskExecutor(Executor):
    """Runs on the workers of a ``dask.distributed`` scheduler (``tcp://HOST:PORT``).

    ``runs_dir`` must be a path that every worker sees (a shared file system); it is
    made absolute here so workers started elsewhere agree on it. ``jobs`` caps the runs
    in flight; by default every worker thread gets one.
    """

    def __init__(
        self,
        scheduler: str,
        runs_dir: str | Path,
        jobs: int | None = None,
        answer_grace_s: float = ANSWER_GRACE_S,
        task: Callable[[Case, str], RunResult] = run_on_worker,
    ) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise SetupError(
                "--executor dask needs dask.distributed: pip install 'demcal[dask]'"
            ) from None
        except ValueError as err:  # dask reads DASK_CONFIG's YAML files at import
            first = str(err).splitlines()[0].rstrip(": ")
            raise SetupError(f"dask's configuration: {first} (DASK_CONFIG)") from None
        self.address = scheduler_address(scheduler)
        # a lost scheduler is said once, in demcal's line (`_scheduler_gone`), not in the
        # tracebacks of the client's attempts to reconnect
        self._quiet = _LostConnectionFilter()
        logging.getLogger("distributed.client").addFilter(self._quiet)
        self.client = _connect(Client, self.address)
        self.runs_dir = str(absolute(runs_dir))
        threads = sum(self.client.nthreads().values())
        if threads == 0:
            self.client.close()
            raise SetupError(f"--scheduler {scheduler}: the scheduler has no workers")
        self.slots = max(1, jobs or threads)
        self.answer_grace_s = answer_grace_s
        self.task = task
        self._settling = threading.RLock()  # a callback may run on the thread that holds it

    def submit(self, case: Case, on_progress: Progress | None = None) -> Future[RunResult]:
        # a worker's progress does not reach here: only its result
        local: Future[RunResult] = Future()
        local.set_running_or_notify_cancel()
        self._send(case, local, UNANSWERED_RETRIES, ())
        return local

    def _send(
        self, case: Case, local: Future[RunResult], retries: int, avoid: tuple[str, ...]
    ) -> None:
        """Submit one attempt of ``case``, on a worker not in ``avoid`` when there is one;
        an attempt that has not answered by the run's own wall-clock limit and the grace
        is given up and sent again (`_unanswered`)."""
        # only a retry asks the scheduler for its workers (a first attempt must not wait
        # on a scheduler that may be gone: that is said in `_scheduler_gone`)
        others = (
            [w for w in self.client.scheduler_info()["workers"] if w not in avoid] if avoid else []
        )
        # pure=False: two submissions of one case are two tasks (the run cache, not
        # Dask's, decides what is re-simulated).
        remote = self.client.submit(
            self.task, case, self.runs_dir, pure=False, workers=others or None
        )
        limit_s = case.run.wall_clock_limit_s + self.answer_grace_s
        given_up = threading.Event()  # set when `_unanswered` cancels this attempt
        timer = threading.Timer(
            limit_s, self._unanswered, (remote, given_up, case, local, retries, avoid)
        )
        timer.daemon = True
        timer.start()

        def settle(done: Any) -> None:
            timer.cancel()
            with self._settling:
                # given up (a retry answers), or already answered; a task cancelled by the
                # scheduler's loss is not ours: its error is said below
                if local.done() or given_up.is_set():
                    return
                try:
                    local.set_result(done.result())
                except BaseException as err:  # the worker's error, re-raised where waited on
                    local.set_exception(self._scheduler_gone(err) or err)

        remote.add_done_callback(settle)

    def _unanswered(
        self,
        remote: Any,
        given_up: threading.Event,
        case: Case,
        local: Future[RunResult],
        retries: int,
        avoid: tuple[str, ...],
    ) -> None:
        """A worker that never answered: its task is cancelled and the run sent to
        another worker (the run cache takes the folder over), UNANSWERED_RETRIES times.
        Nothing that waits on the scheduler runs under the lock: the client's event loop
        settles the other runs under it."""
        if local.done() or remote.done():
            return
        worker = next(
            (w for w, keys in self.client.processing().items() if remote.key in keys), None
        )
        with self._settling:
            if local.done() or remote.done():
                return
            given_up.set()
            if retries <= 0:
                local.set_exception(
                    SetupError(
                        f"no Dask worker answered for run {case.name} seed {case.run.seed} "
                        f"within {case.run.wall_clock_limit_s + self.answer_grace_s:g} s, "
                        f"{UNANSWERED_RETRIES + 1} times; the runs that finished are in the "
                        "run cache and the journal: run the same command again to resume"
                    )
                )
        remote.cancel()
        if retries > 0:
            self._send(case, local, retries - 1, avoid + ((worker,) if worker else ()))

    def _scheduler_gone(self, err: BaseException) -> SetupError | None:
        """One line for a run lost with the scheduler (its connection gone): what finished
        is in the run cache and the journal, so the same command resumes."""
        if getattr(err, "reason", None) != "scheduler-connection-lost":
            return None
        return SetupError(
            f"the Dask scheduler {self.address} is gone (its connection was lost): the runs "
            "that finished are in the run cache and the journal; run the same command again "
            "(with a scheduler, or --executor local) to resume"
        )

    def close(self) -> None:
        self.client.close()
        logging.getLogger("distributed.client").removeFilter(self._quiet)


# The schemes demcal reaches a scheduler by (distributed's ucx and inproc are not for
# a cluster demcal drives from a login node).
SCHEDULER_SCHEMES = ("tcp", "tls")
# A scheduler that accepts the connection and never answers is given up this much
# after the connect timeout.
DASK_GRACE_S = 5.0


def scheduler_address(text: str) -> str:
    """``--scheduler`` checked before any connection: tcp://HOST:PORT or tls://HOST:PORT
    (UsageError naming what is wrong otherwise)."""
    shown = escaped(text)[:100]
    try:
        parts = urlsplit(text)
        port = parts.port
    except ValueError as err:
        raise UsageError(f"--scheduler {shown}: not an address ({err})") from None
    if parts.scheme not in SCHEDULER_SCHEMES:
        raise UsageError(
            f"--scheduler {shown}: the scheme must be tcp:// or tls:// "
            f"(got {parts.scheme or 'none'})"
        )
    if not parts.hostname or port is None or parts.path not in ("", "/"):
        raise UsageError(f"--scheduler {shown}: give {parts.scheme}://HOST:PORT")
    return text


def _connect(client_type: Any, address: str) -> Any:
    """A Dask client of ``address``, or SetupError within the connect timeout and a
    few seconds: the connection is made on a daemon thread, so that a scheduler that
    accepts and never answers cannot hold demcal (its half-made client is abandoned,
    quietly)."""
    made: dict[str, Any] = {}

    def connect() -> None:
        try:
            made["client"] = client_type(
                address, timeout=DASK_CONNECT_TIMEOUT_S, set_as_default=False
            )
        except Exception as err:  # reported below, on the caller's thread
            made["error"] = err

    logging.getLogger("distributed").setLevel(logging.CRITICAL)  # no teardown tracebacks
    thread = threading.Thread(target=connect, name="demcal-dask-connect", daemon=True)
    thread.start()
    thread.join(DASK_CONNECT_TIMEOUT_S + DASK_GRACE_S)
    if thread.is_alive():
        raise SetupError(
            f"--scheduler {address}: connected, but no Dask scheduler answered within "
            f"{DASK_CONNECT_TIMEOUT_S + DASK_GRACE_S:g} s"
        )
    if "error" in made:
        reason = escaped(str(made["error"]))[:200]
        raise SetupError(f"--scheduler {address}: no Dask scheduler answered ({reason})")
    return made["client"]


def executor_kind(name: str) -> ExecutorKind:
    """``--executor`` checked: local or dask (UsageError otherwise)."""
    if name not in ("local", "dask"):
        raise UsageError(f"--executor {name!r}: choose local or dask")
    return name  # type: ignore[return-value]


def make_executor(
    kind: ExecutorKind,
    runs_dir: str | Path,
    jobs: int = 1,
    scheduler: str | None = None,
    run: RunFunction | None = None,
) -> Executor:
    """The executor the command line asked for (``--executor``, ``--scheduler``)."""
    kind = executor_kind(kind)
    if kind == "local":
        if scheduler is not None:
            raise UsageError("--scheduler is for --executor dask")
        if run is not None:
            return LocalExecutor(run, jobs)
        return LocalExecutor(
            lambda case: run_case(case, runs_dir),
            jobs,
            watched=lambda case, on_progress: run_case(case, runs_dir, on_progress=on_progress),
        )
    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")  # kind is dask
    if not address:
        raise UsageError(
            "--executor dask needs --scheduler tcp://HOST:PORT (or DASK_SCHEDULER_ADDRESS)"
        )
    return DaskExecutor(address, runs_dir, jobs if jobs > 1 else None)
