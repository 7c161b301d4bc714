"""Bad and hostile input: each gets exit code 2, one line naming the key or file, no writes.

The catalogue is the table of issue 8; `python -m tests.test_hostile_inputs` prints it
(input → message) from a real run of each entry; with ``ii`` the second catalogue, with
``iii`` the third (tests/hostile_iii.py: planted files, text in paths).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from demcal.calibrate.record.folder import CalibrationDir
from demcal.cli import app

from .conftest import CASES
from .hostile_iii import (
    CATALOGUE_III,
    ENVIRONMENT_III,
    VICTIM,
    VICTIM_TEXT,
    no_hang,
    prepare_scratch,
)


def _alias_bomb(levels: int = 8) -> str:
    """Each level refers four times to the one before: 4**8 leaves if expanded."""
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    for i in range(levels):
        this, before = chr(98 + i), chr(97 + i)
        lines.append(f"{this}: &{this} [" + ", ".join([f"*{before}"] * 4) + "]")
    return "\n".join(lines) + "\n"


BILLION_LAUGHS = _alias_bomb()

# (name, case file text or None for the smoke case, extra args, what the one line must say)
CATALOGUE: list[tuple[str, str | None, list[str], str]] = [
    ("yaml syntax error", "particles: {count: 3\n", [], "not valid YAML"),
    ("tab indentation", "particles:\n\tcount: 3\n", [], "not valid YAML"),
    ("non-mapping document", "- 1\n- 2\n", [], "must be a mapping"),
    ("scalar document", "just words\n", [], "must be a mapping"),
    ("duplicate keys", "particles: {count: 3}\nparticles: {count: 4}\n", [], "duplicate key"),
    ("unknown top key", "partcles: {count: 3}\n", [], "partcles: unknown key"),
    ("unknown nested key", "particles: {radius: 0.005}\n", [], "particles.radius: unknown key"),
    ("description is no key", "description: shell rm -rf /\n", [], "description: unknown key"),
    ("wrong type: string for number", "particles: {count: many}\n", [], "particles.count"),
    ("wrong type: number as string", "particles: {diameter_m: '0.01'}\n", [], "diameter_m"),
    ("wrong type: bool for int", "particles: {count: true}\n", [], "particles.count"),
    ("section as scalar", "material: 3\n", [], "material: must be a section"),
    ("NaN", "particles: {diameter_m: .nan}\n", [], "finite number"),
    ("infinity", "run: {max_time_s: .inf}\n", [], "run.max_time_s"),
    ("negative size", "particles: {diameter_m: -0.01}\n", [], "particles.diameter_m"),
    ("zero count", "particles: {count: 0}\n", [], "particles.count"),
    ("zero density", "particles: {density_kg_m3: 0}\n", [], "density_kg_m3"),
    ("poisson too high", "material: {elastic: {poisson_ratio: 0.5}}\n", [], "poisson_ratio"),
    ("poisson negative", "wall: {poisson_ratio: -0.1}\n", [], "wall.poisson_ratio"),
    ("restitution zero", "material: {restitution: {pp: 0}}\n", [], "restitution.pp"),
    ("restitution above 1", "material: {restitution: {pw: 1.5}}\n", [], "restitution.pw"),
    ("negative friction", "material: {static_friction: {pp: -0.2}}\n", [], "static_friction.pp"),
    (
        "negative rolling friction",
        "material: {rolling_friction: {convention: length_m, pp: -1e-5, pw: 0}}\n",
        [],
        "rolling_friction.pp",
    ),
    (
        "rolling friction without convention",
        "material: {rolling_friction: {pp: 5e-5, pw: 1e-4}}\n",
        [],
        "convention",
    ),
    ("time step of 1 Rayleigh time", "run: {time_step_fraction: 1.0}\n", [], "Rayleigh"),
    ("time step zero", "run: {time_step_fraction: 0}\n", [], "time_step_fraction"),
    ("bed larger than the box", "particles: {count: 6000}\n", [], "particles.count"),
    ("plate wider than the box", "geometry: {plate_width_d: 45}\n", [], "plate_width_d"),
    ("bed above the box", "geometry: {bed_height_d: 50}\n", [], "bed_height_d"),
    (
        "both shear and Young's modulus",
        "material: {elastic: {shear_modulus_pa: 8e7, youngs_modulus_pa: 2e8}}\n",
        [],
        "not both",
    ),
    ("Young's modulus below demcal's floor", "wall: {youngs_modulus_pa: 5.0e4}\n", [], "1e+05"),
    ("run shorter than its stages", "run: {max_time_s: 2.0}\n", [], "max_time_s"),
    ("reversed band", "measure: {band: [0.9, 0.1]}\n", [], "low < high"),
    ("unknown reading", "measure: {method: eyeball}\n", [], "measure.method"),
    (
        "enormous particle count",
        "particles: {count: 50000000}\ngeometry: {bed_height_d: 1000, box_height_d: 1000}\n",
        [],
        "CPU-hours",
    ),
    ("python object tag", "particles: !!python/object/apply:os.system ['id']\n", [], "YAML"),
    ("unknown tag", "particles: !include other.yaml\n", [], "YAML"),
    ("deep nesting", "a: " + "[" * 5000 + "]" * 5000 + "\n", [], "YAML"),
    ("alias bomb", BILLION_LAUGHS, [], "expands to over 200000 values"),
    ("newline in name", 'name: "a\\nshell touch /tmp/x"\n', [], "name"),
    ("LIGGGHTS command in name", "name: shell touch x\n", [], "name"),
    ("include in name", "name: 'include /etc/passwd'\n", [], "name"),
    ("variable in name", "name: ${x}\n", [], "name"),
    ("path separator in name", "name: ../../etc/cron.d/x\n", [], "name"),
    ("dot-dot name", "name: ..\n", [], "name"),
    (
        "command in a choice",
        "material: {rolling_friction: {convention: 'shell ls', pp: 0, pw: 0}}\n",
        [],
        "convention",
    ),
    ("--set without =", None, ["--set", "material.static_friction.pp"], "key.path=value"),
    ("--set bad path", None, ["--set", "material..pp=0.4"], "dot-separated"),
    ("--set path with slash", None, ["--set", "../x=1"], "dot-separated"),
    ("--set unknown key", None, ["--set", "material.static_friction.xx=1"], "unknown key"),
    ("--set mapping value", None, ["--set", "particles={count: 3}"], "not a mapping"),
    ("--set bad value", None, ["--set", "particles.count=[1,"], "not valid YAML"),
    ("--set string for number", None, ["--set", "particles.count=shell"], "particles.count"),
    ("--set into a number", None, ["--set", "particles.count.x=1"], "not a section"),
    ("--seed negative", None, ["--seed", "-3"], "run.seed"),
    ("--np zero", None, ["--np", "0"], "mpi_ranks"),
    ("missing case file", "MISSING", [], "cannot read case file"),
]
MAX_CASE = "a: 1\n" + "b: " + "x" * 1_100_000 + "\n"
CATALOGUE.append(("huge case file", MAX_CASE, [], "at most"))

runner = CliRunner()


def write_entry(tmp_path: Path, text: str | None) -> Path:
    if text is None:
        return CASES / "smoke.yaml"
    case = tmp_path / "case.yaml"
    if text != "MISSING":
        case.write_text(text)
    return case


def assert_one_line(result, name: str, hint: str) -> None:
    """Exit code 2, one line on stderr that a person can read, naming ``hint``."""
    assert result.exit_code == 2, (name, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("demcal: error: ")
    assert hint in lines[0], lines[0]
    assert len(lines[0]) < 1000, len(lines[0])
    assert "Traceback" not in result.output


def run_entry(tmp_path: Path, case: Path, extra: list[str]):
    out = tmp_path / "runs"
    return runner.invoke(app, ["run", str(case), "--out", str(out), *extra]), out


@pytest.mark.parametrize(
    ("name", "text", "extra", "hint"), CATALOGUE, ids=[c[0] for c in CATALOGUE]
)
def test_hostile_input_is_refused_in_one_line(tmp_path: Path, name, text, extra, hint):
    case = write_entry(tmp_path, text)
    before = sorted(p.name for p in tmp_path.iterdir())
    result, out = run_entry(tmp_path, case, extra)
    assert_one_line(result, name, hint)
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


# --- Hostile input II: every bad file, number and path, on every command -----------
#
# (name, setup(tmp) -> argv, what the one line must say, environment). Each entry's
# files are made in a fresh folder that is also the working directory; the command
# must exit 2 with one line and change nothing in that folder.

SMOKE = str(CASES / "smoke.yaml")
CLUMP_10000 = "particles:\n  shape: custom\n  clump:\n" + "".join(
    f"    - {{x_m: 0, y_m: 0, z_m: 0, radius_m: 0.001}}  # {i}\n" for i in range(10_000)
)


def _case(text: str):
    def setup(tmp: Path) -> list[str]:
        (tmp / "case.yaml").write_text(text, encoding="utf-8")
        return ["run", "case.yaml", "--out", "runs"]

    return setup


def _run(*extra: str):
    return lambda tmp: ["run", SMOKE, "--out", "runs", *extra]


def _fifo(name: str) -> Path:
    os.mkfifo(name)
    return Path(name)


def _sparse(name: str, size: int) -> Path:
    with open(name, "wb") as handle:
        handle.truncate(size)
    return Path(name)


def _dump(text: str) -> str:
    Path("heap.dump").write_text(text)
    return "heap.dump"


def _fake_run_dir(tmp: Path, *, dump: str | None = "link", result: str | None = None) -> str:
    """A run folder with a real demcal result (made without LIGGGHTS) and a final dump
    that is a link to /dev/zero, missing, or absent."""
    from demcal.case import load_case
    from demcal.run.rundir import RunDir

    from .fake_calibration import fake_result

    folder = RunDir(tmp / "run")
    folder.create()
    folder.write(fake_result(load_case(SMOKE), beta=20.0))
    if result is not None:
        folder.result_path.write_text(result)
    (folder.path / "dump").mkdir()
    if dump == "link":
        (folder.path / "dump" / "final.dump").symlink_to("/dev/zero")
    return "run"


def _failed_run(tmp: Path) -> None:
    from demcal.case import load_case
    from demcal.run.rundir import RunDir

    from .fake_calibration import fake_result

    folder = RunDir(tmp / "run")
    folder.create()
    folder.write(fake_result(load_case(SMOKE), status="failed"))


def _study(csv: bytes):
    def setup(tmp: Path) -> list[str]:
        from .study_records import sealed_study

        (tmp / "study").mkdir()
        (tmp / "study" / "sweep.csv").write_bytes(csv)
        sealed_study(tmp / "study", "sweep")
        return ["report", "study"]

    return setup


def _summary():
    from demcal.calibrate.record.summary import CalibrationSummary

    return CalibrationSummary(
        status="converged", message="m", case="c", target=30.0, target_source="given",
        tolerance_deg=0.5, beta=30.0, beta_stderr=0.2, beta_fit_error=None, beta_error=0.2,
        n_seeds=5, mu_s_pp=0.4, mu_r_pp=0.0, mu_s_pw=0.6, mu_r_pw=0.0,
        rolling_friction_convention="liggghts", runs=5, ladder_runs=5, valley_runs=0,
        runs_this_session=5, rungs=1, wall_time_s=1.0, calibrated_case="cal/calibrated.yaml",
        directory="cal", warnings=[], bound="",
    )  # fmt: skip


def _calibration(result: str | None, journal: bytes | None = b"", journal_dir: bool = False):
    def setup(tmp: Path) -> list[str]:
        folder = tmp / "cal"
        folder.mkdir()
        if result == CAL_SUMMARY:  # it journals that it finished: the journal is set after
            CalibrationDir(folder).write_summary(_summary(), "0" * 64)
        elif result is not None:
            CalibrationDir(folder).summary_path.write_text(result)
        (folder / "journal.jsonl").unlink(missing_ok=True)
        if journal_dir:
            (folder / "journal.jsonl").mkdir()
        elif journal is not None:
            (folder / "journal.jsonl").write_bytes(journal)
        return ["report", "cal"]

    return setup


def _config(make):
    def setup(tmp: Path) -> list[str]:
        make(tmp)
        return ["run", SMOKE, "--out", "runs"]

    return setup


GOOD_DUMP = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n" + (
    "-1 1\n-1 1\n-1 1\nITEM: ATOMS id type x y z radius\n1 1 0.0 0.02 0.01 0.005\n"
)
CAL_SUMMARY = "a valid summary"  # _calibration writes a sealed one in its place

GENERAL: list[tuple[str, object, str, dict[str, str] | None]] = [
    # special files: they would hang or fill the memory
    ("case is a FIFO", lambda t: ["run", str(_fifo("c.yaml")), "--out", "runs"], "FIFO", None),
    ("case is /dev/zero", lambda t: ["run", "/dev/zero", "--out", "runs"], "character device",
     None),
    ("case is /dev/urandom", lambda t: ["deck", "/dev/urandom"], "character device", None),
    ("case is a 1 GB sparse file", lambda t: ["deck", str(_sparse("c.yaml", 2**30))],
     "at most 1000000", None),
    ("case is a folder", lambda t: ["run", str(t), "--out", "runs"], "a directory", None),
    ("dump is a FIFO", lambda t: ["measure", str(_fifo("d.dump"))], "FIFO", None),
    ("dump is /dev/zero", lambda t: ["measure", "/dev/zero"], "character device", None),
    ("dump is a 2 GB sparse file", lambda t: ["measure", str(_sparse("d.dump", 2_100_000_000))],
     "at most 2000000000", None),
    ("final dump links to /dev/zero", lambda t: ["render", _fake_run_dir(t)],
     "character device", None),
    ("export of a dump linked to /dev/zero", lambda t: ["export", _fake_run_dir(t)],
     "character device", None),
    # numbers at the edge of float
    ("diameter 1e-320", _case("particles: {diameter_m: 1.0e-320}\n"), "particles.diameter_m",
     None),
    ("shear modulus 1e308", _case("material: {elastic: {shear_modulus_pa: 1.0e308}}\n"),
     "shear_modulus_pa", None),
    ("Young's modulus 1e308", _case("wall: {youngs_modulus_pa: 1.0e308}\n"),
     "wall.youngs_modulus_pa", None),
    ("snapshot interval 1e308", _case("run: {snapshot_interval_s: 1.0e308}\n"),
     "snapshot_interval_s", None),
    ("clump sphere of 1e-300 m",
     _case("particles: {shape: custom, clump: [{x_m: 0, y_m: 0, z_m: 0, radius_m: 1.0e-300}]}\n"),
     "radius_m", None),
    ("complex key ? [a, b]", _case("? [a, b]\n: 1\n"), "plain name", None),
    ("complex key {[1, 2]: 3}", _case("{[1, 2]: 3}\n"), "plain name", None),
    ("two very deep --set paths",
     _run("--set", "a." * 3000 + "b=1", "--set", "a." * 3000 + "c=2"), "names deep", None),
    ("dump with a negative radius",
     lambda t: ["measure", _dump(GOOD_DUMP.replace("0.005\n", "-0.005\n"))], "radius ≤ 0",
     None),
    # absurd but valid-looking runs: refused before LIGGGHTS starts, by one cost rule
    ("diameter 1e-6", _case("particles: {diameter_m: 1.0e-6}\n"), "particles.diameter_m", None),
    ("diameter 1.2e-5: the cost", _case("particles: {diameter_m: 1.2e-5}\n"), "CPU-hours", None),
    ("time step fraction 1e-300", _case("run: {time_step_fraction: 1.0e-300}\n"), "time steps",
     None),
    ("max_time_s 1e9 with a fixed end",
     _case("run: {max_time_s: 1.0e9, rest: {rule: fixed_time}}\n"), "CPU-hours", None),
    ("clump with a 1e-12 m sphere",
     _case("particles: {shape: custom, clump: [{x_m: 0, y_m: 0, z_m: 0, radius_m: 0.004},"
           " {x_m: 0, y_m: 0, z_m: 0, radius_m: 1.0e-12}]}\n"), "radius_m", None),
    ("clump with a 2e-6 m sphere: the cost",
     _case("particles: {shape: custom, clump: [{x_m: 0, y_m: 0, z_m: 0, radius_m: 0.004},"
           " {x_m: 0, y_m: 0, z_m: 0, radius_m: 2.0e-6}]}\n"), "CPU-hours", None),
    ("one grain: no heap can form", _case("particles: {count: 1}\n"), "measurable heap", None),
    ("a time step demcal check fails", _run("--set", "run.time_step_fraction=0.9"),
     "demcal check fails", None),
    ("--np 256 on this machine", _run("--np", "256"), "--oversubscribe", None),
    ("density 1e-300", _case("particles: {density_kg_m3: 1.0e-300}\n"), "density_kg_m3", None),
    ("check interval 1e-300", _case("run: {rest: {check_interval_s: 1.0e-300}}\n"),
     "check_interval_s", None),
    # silently misread before
    ("count 010 is ten, not eight", _case("particles: {count: 010}\n"), "10 grains", None),
    ("count 1:20 is no number", _case("particles: {count: 1:20}\n"), "particles.count", None),
    ("count 1_000 is no number", _case("particles: {count: 1_000}\n"), "particles.count", None),
    ("a flag 'yes' is no boolean", _case("run: {unsafe_time_step: yes}\n"),
     "run.unsafe_time_step", None),
    ("dump with infinite coordinates",
     lambda t: ["measure", _dump(GOOD_DUMP.replace("0.0 0.02", "inf 0.02"))], "inf or nan",
     None),
    ("dump of another box", lambda t: ["measure", _dump(GOOD_DUMP.replace("0.01 0.005",
     "0.9 0.005")), "--case", SMOKE], "outside this case's box", None),
    # refused, and nothing written: no run folder, lock, journal or vtk/
    ("missing liggghts",
     _config(lambda t: (t / "c.toml").write_text('[profile]\nliggghts = ["no-such-lmp"]\n')),
     "not found", {"DEMCAL_CONFIG": "c.toml"}),
    ("$DEMCAL_CONFIG is a folder", _config(lambda t: (t / "conf").mkdir()), "a directory",
     {"DEMCAL_CONFIG": "conf"}),
    ("$DEMCAL_CONFIG is /dev/zero", _config(lambda t: None), "character device",
     {"DEMCAL_CONFIG": "/dev/zero"}),
    ("$DEMCAL_CONFIG is binary", _config(lambda t: (t / "c.toml").write_bytes(b"\x00\xff" * 9)),
     "binary", {"DEMCAL_CONFIG": "c.toml"}),
    ("calibrate --scheduler with the local executor",
     lambda t: ["calibrate", SMOKE, "--target", "20", "--scheduler", "tcp://127.0.0.1:1",
                "--out", "cal", "--runs", "runs"], "--scheduler is for --executor dask", None),
    ("calibrate --executor dask without a scheduler",
     lambda t: ["calibrate", SMOKE, "--target", "20", "--executor", "dask", "--out", "cal",
                "--runs", "runs"], "needs --scheduler", None),
    ("export of a run without a final dump",
     lambda t: ["export", _fake_run_dir(t, dump=None)], "no such dump file", None),
    # output paths, checked before anything is drawn or written
    ("--plot without an extension", lambda t: ["measure", _dump(GOOD_DUMP), "--plot", "pic"],
     "ending in .png", None),
    ("--plot of an unknown kind", lambda t: ["measure", _dump(GOOD_DUMP), "--plot", "p.jpg"],
     "ending in .png", None),
    ("--plot empty", lambda t: ["measure", _dump(GOOD_DUMP), "--plot", ""], "empty", None),
    ("--plot a folder",
     lambda t: (Path("p.png").mkdir(), ["measure", _dump(GOOD_DUMP), "--plot", "p.png"])[1],
     "is a directory", None),
    ("--plot in a missing folder",
     lambda t: ["measure", _dump(GOOD_DUMP), "--plot", "no/such/p.png"], "does not exist", None),
    ("--plot under /proc", lambda t: ["measure", _dump(GOOD_DUMP), "--plot", "/proc/p.png"],
     "/proc", None),
    ("render --out a FIFO",
     lambda t: ["render", _fake_run_dir(t), "--out", str(_fifo("h.png"))], "not a regular file",
     None),
    ("report --out without an extension",
     lambda t: ["report", _fake_run_dir(t), "--out", "page"], "ending in .html", None),
    ("report --out a folder", lambda t: (Path("r.html").mkdir(),
     ["report", _fake_run_dir(t), "--out", "r.html"])[1], "is a directory", None),
    ("export --out an existing file",
     lambda t: (Path("v").write_text("x"), ["export", _fake_run_dir(t), "--out", "v"])[1],
     "not a folder", None),
    ("export --out under /sys", lambda t: ["export", _fake_run_dir(t), "--out", "/sys/vtk"],
     "/sys", None),
    # malformed folders handed to report, render or calibrate
    ("a result whose beta is 'abc'",
     lambda t: ["report", _fake_run_dir(t, result='{"schema_version": 2, "case": {},'
                ' "beta": "abc"}')], "not a demcal run result", None),
    ("a truncated result", lambda t: ["render", _fake_run_dir(t, result='{"beta": ')],
     "unreadable or truncated", None),
    ("a binary sweep.csv", _study(b"\x00\x01\x02"), "binary", None),
    ("an empty sweep.csv", _study(b""), "not a table", None),
    ("a calibration result of {}", _calibration("{}"), "written by another demcal", None),
    ("a binary journal", _calibration(CAL_SUMMARY, b"\x00\xff\x00"), "binary", None),
    ("a journal that is a folder", _calibration(CAL_SUMMARY, journal_dir=True),
     "the journal is a folder", None),
    ("calibrate into a folder with a binary journal",
     lambda t: (Path("cal").mkdir(), Path("cal/journal.jsonl").write_bytes(b"\x00\xff"),
                ["calibrate", SMOKE, "--target", "20", "--out", "cal", "--runs", "runs"])[2],
     "binary", None),
    ("report of a folder that is none of them", lambda t: (Path("x").mkdir(), ["report", "x"])[1],
     "holds no record demcal knows", None),
    # usage errors: demcal's one line, not Typer's box
    ("calibrate with no --target", lambda t: ["calibrate", SMOKE], "give --target", None),
    ("an empty --target list", lambda t: ["calibrate", SMOKE, "--target", ",", "--out", "cal"],
     "comma-separated", None),
    ("a duplicated --target", lambda t: ["calibrate", SMOKE, "--target", "35,42,35.0", "--out",
     "cal"], "each value once", None),
    ("--target 35,95", lambda t: ["calibrate", SMOKE, "--target", "35,95", "--out", "cal"],
     "(0, 90)", None),
    ("--target and --target-from", lambda t: ["calibrate", SMOKE, "--target", "35",
     "--target-from", "smoke", "--out", "cal"], "give --target", None),
    ("--target-from a failed run", lambda t: (_failed_run(t), ["calibrate", SMOKE,
     "--target-from", "run", "--out", "cal"])[1], "not ok with an angle", None),
    ("--target-from a folder that is no run", lambda t: (Path("x").mkdir(), ["calibrate", SMOKE,
     "--target-from", "x", "--out", "cal"])[1], "not a finished run", None),
    ("calibration bounds min >= max", lambda t: ["calibrate", SMOKE, "--target", "30", "--set",
     "calibration.mu_s_min=1.0", "--out", "cal"], "mu_s_min must be below mu_s_max", None),
    ("--seed 0x10", _run("--seed", "0x10"), "--seed", None),
    ("--jobs 0", lambda t: ["calibrate", SMOKE, "--target", "20", "--jobs", "0"], "--jobs", None),
    ("--target abc", lambda t: ["calibrate", SMOKE, "--target", "abc"], "--target", None),
    ("--target 95", lambda t: ["calibrate", SMOKE, "--target", "95", "--out", "cal"], "(0, 90)",
     None),
    ("an unknown command", lambda t: ["simulate", SMOKE], "No such command", None),
    ("an unknown option", _run("--fast"), "No such option", None),
    # messages that say what to do
    ("a UTF-16 case", lambda t: (Path("c.yaml").write_text("name: x\n", encoding="utf-16"),
     ["run", "c.yaml", "--out", "runs"])[1], "UTF-16", None),
    ("a YAML merge key", _case("base: &b {pp: 0.5}\nmaterial: {restitution: {<<: *b}}\n"),
     "merge keys (<<) are not supported", None),
    ("two bad keys are both named",
     _case("particles: {count: -1}\nmaterial: {restitution: {pp: 7}}\n"), "restitution.pp",
     None),
    ("a 10 000-sphere clump", _case(CLUMP_10000), "at most 50 items", None),
    ("wall-clock limit 0", _run("--set", "run.wall_clock_limit_s=0"), "wall_clock_limit_s",
     None),
]  # fmt: skip


def _tree(folder: Path) -> dict[str, tuple[bool, int]]:
    return {
        str(p.relative_to(folder)): (p.is_dir(), 0 if p.is_dir() else p.lstat().st_size)
        for p in folder.rglob("*")
    }


@pytest.mark.parametrize(
    ("name", "setup", "hint", "env"), GENERAL, ids=[entry[0] for entry in GENERAL]
)
def test_hostile_input_ii_is_refused_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name, setup, hint, env
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    for key, value in (env or {}).items():
        monkeypatch.setenv(key, value)
    argv = setup(tmp_path)
    before = _tree(tmp_path)
    result = runner.invoke(app, argv)
    assert_one_line(result, name, hint)
    assert _tree(tmp_path) == before  # nothing written, no lock, no folder


# --- Hostile input III: planted files, text in paths (tests/hostile_iii.py) ----------

HANG_LIMIT_S = 60  # a call that blocks (on a FIFO, say) fails the test instead of CI


def run_iii(tmp: Path, setup) -> tuple[object, dict, dict]:
    """(result, the tree before, the tree after) of one catalogue III entry in ``tmp``."""
    prepare_scratch(tmp)
    argv = setup(tmp)
    before = _tree(tmp)
    with no_hang(HANG_LIMIT_S):
        result = runner.invoke(app, argv)
    return result, before, _tree(tmp)


@pytest.mark.parametrize(
    ("name", "setup", "hint"), CATALOGUE_III, ids=[e[0] for e in CATALOGUE_III]
)
def test_hostile_input_iii_is_refused_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name, setup, hint
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    result, before, after = run_iii(tmp_path, setup)
    assert_one_line(result, name, hint)
    assert after == before  # nothing written: no lock, no journal, no folder
    assert (tmp_path / VICTIM).read_text() == VICTIM_TEXT
    assert not (tmp_path / "pwned").exists()


def run_environment(tmp: Path, argv: list[str], streams: str) -> subprocess.CompletedProcess:
    """``python -m demcal ARGV`` in ``tmp`` with stdout and stderr set up as ``streams``
    says (stderr is captured unless it is the full device)."""
    env = {k: v for k, v in os.environ.items() if k != "DASK_SCHEDULER_ADDRESS"}
    stdout, stderr, close = subprocess.DEVNULL, subprocess.PIPE, None
    if streams == "stdout full":
        stdout = open("/dev/full", "w")  # noqa: SIM115 - closed by the child's end
    elif streams == "stdout closed":
        close = 1
    elif streams == "stderr full":
        stderr = open("/dev/full", "w")  # noqa: SIM115
    elif streams == "ascii":
        env |= {"PYTHONIOENCODING": "ascii", "LC_ALL": "C", "PYTHONUTF8": "0"}
    return subprocess.run(
        [sys.executable, "-m", "demcal", *argv], cwd=tmp, env=env, stdout=stdout,
        stderr=stderr, text=True, timeout=HANG_LIMIT_S,
        preexec_fn=(lambda: os.close(close)) if close is not None else None,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("name", "argv", "streams", "says", "code"),
    ENVIRONMENT_III,
    ids=[e[0] for e in ENVIRONMENT_III],
)
def test_a_hostile_environment_gets_one_line(tmp_path: Path, name, argv, streams, says, code):
    done = run_environment(tmp_path, argv, streams)
    assert done.returncode == code, (name, done.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing written
    if says is None:
        return  # stderr is the full device: the exit code speaks
    lines = done.stderr.strip().splitlines()
    if code == 0:
        assert lines == [] or all("Traceback" not in line for line in lines), lines
        return
    assert len(lines) == 1 and lines[0].startswith("demcal: error: "), lines
    assert says in lines[0], lines[0]
    assert len(lines[0]) < 1000


def test_a_scheduler_that_never_answers_is_given_up_in_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    # a socket that accepts connections (the kernel's backlog) and never speaks Dask
    import socket
    import time

    import demcal.run.executor as executor

    monkeypatch.setattr(executor, "DASK_CONNECT_TIMEOUT_S", 1.0)
    monkeypatch.setattr(executor, "DASK_GRACE_S", 1.0)
    monkeypatch.chdir(tmp_path)
    with socket.socket() as silent:
        silent.bind(("127.0.0.1", 0))
        silent.listen(8)
        address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
        started = time.monotonic()
        with no_hang(HANG_LIMIT_S):
            result = runner.invoke(app, ["calibrate", SMOKE, "--target", "30", "--out", "cal",
                                         "--runs", "runs", "--executor", "dask",
                                         "--scheduler", address])  # fmt: skip
        waited = time.monotonic() - started
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    # the connect timeout raised inside the client, or the grace ran out: both one line
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"demcal: error: --scheduler {address}: ")
    assert "no Dask scheduler answered" in lines[0]
    assert "Traceback" not in result.output
    assert waited < 1.0 + 1.0 + 5.0  # the connect timeout, its grace, and a few seconds
    assert sorted(p.name for p in tmp_path.iterdir()) == []


if __name__ == "__main__":
    # python -m tests.test_hostile_inputs [ii|iii]: the catalogue's table from real calls
    import sys
    import tempfile
    import time

    started = time.monotonic()
    print("| # | input | message (exit) |\n|---|---|---|")
    if sys.argv[1:] == ["iii"]:
        for number, (name, setup, _hint) in enumerate(CATALOGUE_III, start=1):
            with tempfile.TemporaryDirectory() as tmp:
                here = os.getcwd()
                os.chdir(tmp)
                try:
                    result, _, _ = run_iii(Path(tmp), setup)
                finally:
                    os.chdir(here)
                message = result.stderr.strip().replace(tmp, "TMP").replace("|", "\\|")
                print(f"| {number} | {name} | `{message[:200]}` ({result.exit_code}) |")
        print(f"\n{len(CATALOGUE_III)} entries in {time.monotonic() - started:.2f} s")
        raise SystemExit(0)
    if sys.argv[1:] == ["ii"]:
        for number, (name, setup, _hint, env) in enumerate(GENERAL, start=1):
            with tempfile.TemporaryDirectory() as tmp:
                here = os.getcwd()
                os.chdir(tmp)
                saved = {k: os.environ.get(k) for k in env or {}}
                os.environ.update(env or {})
                try:
                    result = runner.invoke(app, setup(Path(tmp)))  # type: ignore[operator]
                finally:
                    os.chdir(here)
                    for key, value in saved.items():
                        os.environ.pop(key, None) if value is None else os.environ.update(
                            {key: value}
                        )
                message = result.stderr.strip().replace(tmp, "TMP").replace("|", "\\|")
                print(f"| {number} | {name} | `{message[:200]}` ({result.exit_code}) |")
        print(f"\n{len(GENERAL)} entries in {time.monotonic() - started:.2f} s")
        raise SystemExit(0)
    for number, (name, text, extra, _hint) in enumerate(CATALOGUE, start=1):
        with tempfile.TemporaryDirectory() as tmp:
            result, _ = run_entry(Path(tmp), write_entry(Path(tmp), text), extra)
            message = result.stderr.strip().replace(tmp, "TMP").replace("|", "\\|")
            print(f"| {number} | {name} | `{message[:180]}` (exit {result.exit_code}) |")
    print(f"\n{len(CATALOGUE)} entries in {time.monotonic() - started:.2f} s")
