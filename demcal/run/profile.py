"""The launch profile: how to start LIGGGHTS (and mpirun) on this machine.

Defaults work on Debian (``liggghts`` and Open MPI's ``mpirun`` on PATH). A user
config file overrides them: ``$DEMCAL_CONFIG`` if set, else
``~/.config/demcal/config.toml``, with a table

    [profile]
    liggghts = ["/opt/liggghts/bin/lmp_auto"]
    mpirun = ["mpirun", "--bind-to", "core"]

Commands are argument lists, never shell strings.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from dataclasses import dataclass
from pathlib import Path

from demcal.core.errors import SetupError, UsageError
from demcal.core.inputs import MAX_CONFIG_BYTES, read_text

CONFIG_ENV = "DEMCAL_CONFIG"


@dataclass(frozen=True)
class Profile:
    """Argument lists that start LIGGGHTS serially or under MPI."""

    liggghts: tuple[str, ...] = ("liggghts",)
    mpirun: tuple[str, ...] = ("mpirun",)

    def command(self, deck: str, ranks: int) -> list[str]:
        """The command line that runs ``deck`` (a file name in the run directory)."""
        self._require(self.liggghts[0], "LIGGGHTS")
        # LIGGGHTS' screen goes to a pipe, which C stdio fills 4 kB at a time: line
        # buffering lets progress arrive as it is printed (coreutils' stdbuf).
        unbuffered = ["stdbuf", "-oL"] if shutil.which("stdbuf") else []
        run = [*unbuffered, *self.liggghts, "-in", deck]
        if ranks <= 1:
            return run
        self._require(self.mpirun[0], "mpirun")
        launcher = list(self.mpirun)
        # Open MPI refuses to start as root without this flag (containers, CI).
        if hasattr(os, "geteuid") and os.geteuid() == 0 and "--allow-run-as-root" not in launcher:
            launcher.append("--allow-run-as-root")
        return [*launcher, "-np", str(ranks), *run]

    @staticmethod
    def _require(program: str, what: str) -> None:
        if shutil.which(program) is None:
            raise SetupError(
                f"{what} not found: {program!r} is not on PATH; run `make setup` (Debian: "
                f"apt-get install liggghts) or set [profile] in ${CONFIG_ENV} / "
                "~/.config/demcal/config.toml"
            )


def config_path() -> Path:
    """The user config file demcal reads (it need not exist)."""
    if os.environ.get(CONFIG_ENV):
        return Path(os.environ[CONFIG_ENV])
    return Path.home() / ".config" / "demcal" / "config.toml"


def load_profile() -> Profile:
    """The profile from the user config file, or the Debian defaults."""
    path = config_path()
    if not os.path.lexists(path):
        if os.environ.get(CONFIG_ENV):
            raise SetupError(f"{path}: ${CONFIG_ENV} names a config file that does not exist")
        return Profile()
    text = read_text(path, "config file", MAX_CONFIG_BYTES, SetupError)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SetupError(f"{path}: not a valid TOML config ({err})") from None
    section = data.get("profile", {})
    if not isinstance(section, dict):
        raise SetupError(f"{path}: [profile] must be a table")
    unknown = set(section) - {"liggghts", "mpirun"}
    if unknown:
        raise SetupError(
            f"{path}: [profile] has unknown keys {sorted(unknown)}; valid: liggghts, mpirun"
        )
    values: dict[str, tuple[str, ...]] = {}
    for key in ("liggghts", "mpirun"):
        if key in section:
            value = section[key]
            if (
                not isinstance(value, list)
                or not value
                or not all(isinstance(v, str) and v for v in value)
            ):
                raise SetupError(f"{path}: profile.{key} must be a non-empty list of strings")
            values[key] = tuple(value)
    return Profile(**values)


def available_cores() -> int:
    """The cores this process may run on (its affinity, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def default_jobs(jobs: int | None, mpi_ranks: int, executor: str = "local") -> int:
    """``--jobs`` as given, or by default the runs this machine's cores hold at once
    (cores over the case's MPI ranks; a Dask executor's default is every worker's
    thread, which 1 asks for)."""
    if jobs is not None:
        return jobs
    if executor != "local":
        return 1
    return max(1, available_cores() // mpi_ranks)


def check_cores(ranks: int, oversubscribe: bool, what: str) -> None:
    """Refuse more MPI ranks in flight (``what``: how they add up) than this machine has
    cores, unless ``--oversubscribe`` insists (UsageError)."""
    cores = available_cores()
    if ranks > cores and not oversubscribe:
        raise UsageError(
            f"{what} = {ranks} MPI ranks exceeds the {cores} cores of this machine "
            "(add --oversubscribe to insist)"
        )
