"""Hostile input III (issue 32): files planted where demcal writes, and text in paths.

Each entry is (name, setup(tmp) -> argv, what the one line must say). The setup runs in
a fresh scratch folder that is also the working directory; it may plant files there,
and ``victim.txt`` (someone else's file) is always there. The command must exit 2 with
one line, change nothing in the folder (the victim least of all) and not hang.
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections.abc import Callable, Iterator
from pathlib import Path

from .conftest import CASES

SMOKE = str(CASES / "smoke.yaml")
VICTIM = "victim.txt"
VICTIM_TEXT = "someone else's file: demcal must never write here\n"

Setup = Callable[[Path], list[str]]


def _smoke_run_dir(tmp: Path) -> Path:
    """The run folder `demcal run SMOKE --out runs` would use, made empty."""
    from demcal.case import load_case
    from demcal.run.rundir import RunDir

    folder = RunDir.of_case(load_case(SMOKE), tmp / "runs").path
    folder.mkdir(parents=True)
    return folder


def _plant(path: Path, kind: str) -> None:
    if kind == "symlink":
        path.symlink_to(Path(VICTIM).resolve())
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    elif kind == "hard link":
        os.link(VICTIM, path)
    else:
        raise ValueError(kind)


def _planted_run_lock(kind: str) -> Setup:
    def setup(tmp: Path) -> list[str]:
        _plant(_smoke_run_dir(tmp) / ".lock", kind)
        return ["run", SMOKE, "--out", "runs"]

    return setup


def _planted_run_folder(tmp: Path) -> list[str]:
    """The run folder itself a link to another folder."""
    from demcal.case import load_case
    from demcal.run.rundir import RunDir

    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    folder = RunDir.of_case(load_case(SMOKE), tmp / "runs").path
    folder.parent.mkdir(parents=True)
    folder.symlink_to(elsewhere)
    return ["run", SMOKE, "--out", "runs"]


def _planted_calibration(name: str, kind: str) -> Setup:
    def setup(tmp: Path) -> list[str]:
        (tmp / "cal").mkdir()
        _plant(tmp / "cal" / name, kind)
        return ["calibrate", SMOKE, "--target", "30", "--out", "cal", "--runs", "runs"]

    return setup


def _path_with(text: str, where: str) -> Setup:
    """A path holding ``text`` (a newline and a shell line, an escape) in ``where``."""

    def setup(tmp: Path) -> list[str]:
        if where == "case":
            case = tmp / f"smoke{text}.yaml"
            case.write_text(Path(SMOKE).read_text())
            return ["run", str(case), "--out", "runs"]
        if where == "out":
            return ["calibrate", SMOKE, "--target", "30", "--out", f"cal{text}", "--runs", "runs"]
        if where == "runs":
            return ["run", SMOKE, "--out", f"runs{text}"]
        if where == "target-from":
            folder = tmp / f"run{text}"
            folder.mkdir()
            return ["calibrate", SMOKE, "--target-from", str(folder), "--out", "cal"]
        raise ValueError(where)

    return setup


SHELL_LINE = "\nshell touch pwned\n"


def alias_bomb(levels: int) -> str:
    """A case file whose each level refers four times to the one before: 4**levels leaves
    once expanded."""
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*{'a' if i == 1 else f'l{i - 1}'}"] * 4) + "]")
    return "\n".join(lines) + "\n"


def alias_flow(levels: int) -> str:
    """The same as one flow value for --set."""
    parts = ["&a [1, 1, 1, 1]"]
    for i in range(1, levels):
        before = "a" if i == 1 else f"l{i - 1}"
        parts.append(f"&l{i} [" + ", ".join([f"*{before}"] * 4) + "]")
    return "[" + ", ".join(parts) + "]"


def _target_run(edit_beta: bool = False, readings: bool = True) -> Setup:
    """A finished ok run (its result sealed by demcal, made without LIGGGHTS), its β
    then edited by hand, or holding no reading but its own."""

    def setup(tmp: Path) -> list[str]:
        import json

        from demcal.case import load_case
        from demcal.measure.measurement import reading_of
        from demcal.measure.repose import reading_name
        from demcal.run.result import ReadingAngles
        from demcal.run.rundir import RunDir

        from .fake_calibration import fake_result

        case = load_case(SMOKE)
        result, reading = fake_result(case, beta=30.0), reading_name(reading_of(case))
        if readings:
            angles = ReadingAngles(beta=30.0, beta_left=30.0, beta_right=30.0)
            result = result.model_copy(update={"readings": {reading: angles}})
        folder = RunDir(tmp / "run")
        folder.create()
        folder.write(result)
        if edit_beta:
            stored = json.loads(folder.result_path.read_text())
            stored["readings"][reading]["beta"] = 45.0
            folder.result_path.write_text(json.dumps(stored))
        return ["calibrate", SMOKE, "--target-from", "run", "--out", "cal", "--runs", "runs"]

    return setup


RUN_LINE = (
    '{"kind": "run", "point": "0.4/0", "mu_s": 0.4, "mu_r": 0.0, "seed": 1, "status": "ok", '
    '"beta": 30.0, "beta_fit_stderr": null, "message": null, "wall_time_s": 1.0, '
    '"run_dir": null, "mpi_ranks": 1, "cached": false}'
)
HEADER_LINE = '{"kind": "header", "case_sha256": "' + "0" * 64 + '", "target": 30.0}'


def _journal_lines(tmp: Path, *lines: str) -> list[str]:
    """A calibration folder whose journal holds a header and ``lines``."""
    (tmp / "cal").mkdir()
    (tmp / "cal" / "journal.jsonl").write_text("\n".join([HEADER_LINE, *lines]) + "\n")
    return ["calibrate", SMOKE, "--target", "30", "--out", "cal", "--runs", "runs"]


def _forged_journal(field: str) -> Setup:
    """A run line with one field forged (``"beta": NaN``)."""
    key = field.split(":")[0]
    start = RUN_LINE.index(key)
    end = RUN_LINE.index(",", start)
    return lambda tmp: _journal_lines(tmp, RUN_LINE[:start] + field + RUN_LINE[end:])


def _forged_summary(changes: dict, seal: bool = True) -> Setup:
    """A finished calibration folder whose summary was changed (and sealed again with
    its checksum, as a forger who read the code would)."""

    def setup(tmp: Path) -> list[str]:
        import json

        from demcal.calibrate.record.folder import CalibrationDir
        from demcal.core.record_file import record_checksum

        from .test_hostile_inputs import _summary

        folder = CalibrationDir(tmp / "cal")
        folder.create()
        folder.journal_path.write_text(HEADER_LINE + "\n")
        folder.write_summary(_summary(), "0" * 64)
        stored = json.loads(folder.summary_path.read_text()) | changes
        if seal:
            stored["content_sha256"] = record_checksum(stored)
        folder.summary_path.write_text(json.dumps(stored))
        return ["report", "cal"]

    return setup


def _forged_study(changes: dict) -> Setup:
    """A sweep folder (its table as demcal writes it) whose study.json was changed (and
    sealed again with its checksum, as a forger who read the code would)."""

    def setup(tmp: Path) -> list[str]:
        from .study_records import sealed_study

        (tmp / "study").mkdir()
        (tmp / "study" / "sweep.csv").write_text("key,value,beta_mean\nx,1,30\n")
        rest = dict(changes)  # the case's own changes stay as they are for the next call
        sealed_study(tmp / "study", rest.pop("kind", "sweep"), **rest)
        return ["report", "study"]

    return setup


def _target_case_seed(seed: int) -> Setup:
    """A shape case (the smoke case's own values) whose run.seed is ``seed``."""

    def setup(tmp: Path) -> list[str]:
        import yaml

        data = yaml.safe_load(Path(SMOKE).read_text())
        data.setdefault("run", {})["seed"] = seed
        (tmp / "shape.yaml").write_text(yaml.safe_dump(data))
        return ["calibrate", SMOKE, "--target-from", "shape.yaml", "--out", "cal",
                "--runs", "runs"]  # fmt: skip

    return setup


def _dask(address: str) -> Setup:
    return lambda tmp: ["calibrate", SMOKE, "--target", "30", "--out", "cal", "--runs", "runs",
                        "--executor", "dask", "--scheduler", address]  # fmt: skip


def _case_file(text: str) -> Setup:
    def setup(tmp: Path) -> list[str]:
        (tmp / "case.yaml").write_text(text)
        return ["run", "case.yaml", "--out", "runs"]

    return setup


# a table, one entry to a row or two: it reads better than the formatter's split
CATALOGUE_III: list[tuple[str, Setup, str]] = [
    # 1. files demcal writes into, planted
    ("a run's lock is a link to someone's file", _planted_run_lock("symlink"),
     "lock file is a symbolic link"),
    ("a run's lock is a FIFO", _planted_run_lock("fifo"), "lock file is a FIFO"),
    ("a run's lock is a folder", _planted_run_lock("folder"), "lock file is a folder"),
    ("a run's lock is a hard link to someone's file", _planted_run_lock("hard link"),
     "other hard link"),
    ("a run folder is a link to another folder", _planted_run_folder,
     "run folder is a symbolic link"),
    ("a calibration's lock is a link to someone's file",
     _planted_calibration(".lock", "symlink"), "lock file is a symbolic link"),
    ("a calibration's lock is a FIFO", _planted_calibration(".lock", "fifo"),
     "lock file is a FIFO"),
    ("a calibration's journal is a FIFO", _planted_calibration("journal.jsonl", "fifo"),
     "the journal is a FIFO"),
    ("a calibration's journal is a link to someone's file",
     _planted_calibration("journal.jsonl", "symlink"), "journal is a symbolic link"),
    ("a calibration's journal is a folder", _planted_calibration("journal.jsonl", "folder"),
     "the journal is a folder"),
    # 2. text from a path never reaches a generated file
    ("a newline and a shell line in a case path", _path_with(SHELL_LINE, "case"),
     "a line feed (U+000A)"),
    ("a newline in --out", _path_with(SHELL_LINE, "out"), "a line feed (U+000A)"),
    ("a carriage return in --out", _path_with("\rshell x", "out"), "a carriage return"),
    ("a line separator in --runs", _path_with("\u2028shell x", "runs"), "line separator"),
    ("an escape sequence in --runs", _path_with("\x1b[2J", "runs"), "an escape (U+001B)"),
    ("a newline in a --target-from folder", _path_with(SHELL_LINE, "target-from"),
     "a line feed (U+000A)"),
    # 3. every read goes through the one door; a target is read as the calibration reads
    ("--target-from a run whose β was edited", _target_run(edit_beta=True), "was edited"),
    ("--target-from a run without the calibration's reading", _target_run(readings=False),
     "holds no β in the calibration's reading fit 0.15-0.85 (its readings: none)"),
    # 5. check before working: nothing is written and nothing runs first
    ("calibrate --out ''", lambda t: ["calibrate", SMOKE, "--target", "30", "--out", ""],
     "argument 6 is empty"),
    ("calibrate --out a file", lambda t: (Path("f").touch(), ["calibrate", SMOKE, "--target",
     "30", "--out", "f", "--runs", "runs"])[1], "f: exists and is not a folder"),
    ("calibrate --runs a file", lambda t: (Path("r").touch(), ["calibrate", SMOKE, "--target",
     "30", "--out", "cal", "--runs", "r"])[1], "r: exists and is not a folder"),
    ("run --out a file", lambda t: (Path("f").touch(), ["run", SMOKE, "--out", "f"])[1],
     "f: exists and is not a folder"),
    ("study sweep --out a file", lambda t: (Path("f").touch(), ["study", "sweep", SMOKE,
     "--vary", "material.static_friction.pp=0.3,0.5", "--out", "f", "--runs", "runs"])[1],
     "f: exists and is not a folder"),
    ("calibrate --out under /proc", lambda t: ["calibrate", SMOKE, "--target", "30",
     "--out", "/proc/demcal", "--runs", "runs"], "writes no files under /proc"),
    ("a seed whose retries pass the top", lambda t: ["calibrate", SMOKE, "--target", "30",
     "--out", "cal", "--runs", "runs", "--set", "run.seed=999998"], "give run.seed at most"),
    ("jobs × ranks above a run's ranks", lambda t: ["calibrate", SMOKE, "--target", "30",
     "--out", "cal", "--runs", "runs", "--jobs", "300", "--oversubscribe"],
     "300 MPI ranks for a lone run"),
    ("a --target-from case whose seeds pass the top", _target_case_seed(999_999),
     "pass the largest seed 999999"),
    # 8. Dask, bounded: an address is checked before any connection
    ("a ucx:// scheduler", _dask("ucx://127.0.0.1:8786"), "the scheme must be tcp:// or tls://"),
    ("a scheduler address without a port", _dask("tcp://127.0.0.1"), "give tcp://HOST:PORT"),
    ("a broken IPv6 scheduler address", _dask("tcp://[::1"), "not an address"),
    ("a scheduler port past 65535", _dask("tcp://127.0.0.1:99999"), "not an address"),
    # 6. journals and summaries read back are typed
    ("a journal line with NaN for β", _forged_journal('"beta": NaN'),
     "line 2: not a demcal journal entry (run.beta: Input should be a finite number"),
    ("a journal line with inf for μs", _forged_journal('"mu_s": Infinity'),
     "line 2: not a demcal journal entry (run.mu_s: Input should be a finite number"),
    ("a journal line with 1e308 for μr", _forged_journal('"mu_r": 1e308'),
     "line 2: not a demcal journal entry (run.mu_r: Input should be less than or equal to 10"),
    ("a journal line with a string for a seed", _forged_journal('"seed": "1"'),
     "line 2: not a demcal journal entry (run.seed: Input should be a valid integer"),
    ("a journal line with a list for a point", _forged_journal('"point": [0.4, 0.0]'),
     "line 2: not a demcal journal entry (run.point: Input should be a valid string"),
    ("a journal line of an unknown kind", lambda t: _journal_lines(t, '{"kind": "shell"}'),
     "line 2: not a demcal journal entry (kind: Input tag 'shell' found"),
    ("a journal line nested 10 000 deep",
     lambda t: _journal_lines(t, '{"kind": "run", "x": ' + "[" * 10_000 + "]" * 10_000 + "}"),
     "line 2 is nested too deeply"),
    ("a journal line of 2 MB",
     lambda t: _journal_lines(t, '{"kind": "run", "m": "' + "x" * 2_000_000 + '"}'),
     "line 2 is over 1000000 bytes"),
    ("a calibration summary edited by hand", _forged_summary({"beta": 48.4}, seal=False),
     "calibration.json was edited"),
    ("a sealed summary with NaN for the target", _forged_summary({"target": float("nan")}),
     "target: Input should be a finite number"),
    ("a sealed summary with a string for the runs", _forged_summary({"runs": "12"}),
     "runs: Input should be a valid integer"),
    ("a study record with a string for its runs", _forged_study({"runs": "all of them"}),
     "runs: Input should be a valid list"),
    ("a study record whose reference β is a string",
     _forged_study({"kind": "fidelity", "reference": {"n_seeds": 3, "beta_mean": "30",
                    "beta_stderr": 0.1, "beta_sd": 0.2, "wall_time_s": 5.0}}),
     "reference.beta_mean: Input should be a valid number"),
    # 4. bombs stay small
    ("a billion laughs in a case file", _case_file(alias_bomb(12)), "expands to over"),
    ("a billion laughs in a --set value",
     lambda t: ["deck", SMOKE, "--set", f"particles.count={alias_flow(12)}"], "expands to over"),
    ("aliases under the bound, quoted in the error, are cut",
     lambda t: ["deck", SMOKE, "--set", f"particles.count={alias_flow(4)}"],
     "particles.count: Input should be a valid integer (got [[1, 1, 1, 1], [[1, 1, 1, 1]"),
    ("a value nested 4000 deep in --set",
     lambda t: ["deck", SMOKE, "--set", "particles.count=" + "[" * 4000 + "]" * 4000],
     "exceeded maximum nesting depth"),
]  # fmt: skip


def prepare_scratch(tmp: Path) -> None:
    """The victim every entry's scratch folder holds."""
    (tmp / VICTIM).write_text(VICTIM_TEXT)


@contextlib.contextmanager
def no_hang(seconds: int) -> Iterator[None]:
    """Fail with TimeoutError after ``seconds`` instead of hanging (main thread only)."""

    def hung(_signum: int, _frame: object) -> None:
        raise TimeoutError(f"the command hung for {seconds} s")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


# 7. the environment: each entry is (name, argv after `python -m demcal`, how stdout and
# stderr are set up, what stderr must say (None: stderr is the full device), the exit
# code). They run as real processes: a closed or full stream is a descriptor's matter.
LONG_NAME = "a" * 256
LONG_PATH = "/".join(["b" * 200] * 21)  # 4220 characters, past PATH_MAX
ENVIRONMENT_III: list[tuple[str, list[str], str, str | None, int]] = [
    ("stdout is /dev/full", ["deck", SMOKE], "stdout full", "cannot write the output", 2),
    ("stdout is closed", ["deck", SMOKE], "stdout closed", "standard output is closed", 2),
    ("stderr is /dev/full", ["run", "missing.yaml"], "stderr full", None, 2),
    ("an ASCII locale", ["shapes"], "ascii", "", 0),
    ("an ASCII locale, an error naming β", ["run", "missing-β.yaml"], "ascii",
     "missing-\\udcce\\udcb2.yaml: cannot read case file", 2),  # argv's bytes, escaped
    ("a folder name of 256 characters", ["run", SMOKE, "--out", LONG_NAME], "plain",
     "File name too long", 2),
    ("a path of over 4096 characters", ["run", SMOKE, "--out", LONG_PATH], "plain",
     "File name too long", 2),
]  # fmt: skip
