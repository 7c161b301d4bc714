"""Error paths of the runner with a fake `liggghts` (crash, hang, garbage) and no binary."""

import json
import os
import shutil
import time
from pathlib import Path

import pytest

from demcal.case import case_from_dict, load_case
from demcal.core.errors import SetupError
from demcal.run.profile import Profile, load_profile
from demcal.run.rundir import RESULT_NAME, RunDir
from demcal.run.runner import run_case

from .conftest import CASES

FAST = ["run.wall_clock_limit_s=2"]


def smoke(overrides=()):
    return load_case(CASES / "smoke.yaml", [*FAST, *overrides])


def test_crash_is_failed_and_not_reused(tmp_path: Path, fake_liggghts):
    fake_liggghts(
        """
        import sys
        print("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, fake)")
        print("ERROR: Cannot open input script in.flowbox (fake)")
        sys.exit(1)
        """
    )
    result = run_case(smoke(), tmp_path)
    assert result.status == "failed"
    assert "Cannot open input script" in result.message
    assert result.beta is None and result.heap is None and result.final_dump_sha256 is None
    stored = json.loads((Path(result.run_dir) / RESULT_NAME).read_text())
    assert stored["status"] == "failed"
    assert stored["reproducible"] is False  # it did not run the deck to its end
    again = run_case(smoke(), tmp_path)
    assert again.cached is False  # a crash is run again


def test_hang_is_killed_with_its_process_group(tmp_path: Path, fake_liggghts):
    pid_file = tmp_path / "child.pid"
    fake_liggghts(
        f"""
        import subprocess, time
        child = subprocess.Popen(["sleep", "300"])
        open({str(pid_file)!r}, "w").write(str(child.pid))
        print("DEMCAL stage fill", flush=True)
        time.sleep(300)
        """
    )
    started = time.monotonic()
    result = run_case(smoke(), tmp_path)
    assert time.monotonic() - started < 30
    assert result.status == "failed"
    assert "wall-clock limit of 2 s reached (run.wall_clock_limit_s)" in result.message
    child = int(pid_file.read_text())
    time.sleep(0.2)
    assert not alive(child)  # the grandchild is gone too


def alive(pid: int) -> bool:
    """Whether a process runs (a zombie waiting for its reaper does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def test_garbage_output_is_failed(tmp_path: Path, fake_liggghts):
    fake_liggghts(
        """
        import sys
        sys.stdout.buffer.write(b"\\x00\\xff garbage\\nDEMCAL inserted lots\\n12 34 nonsense\\n")
        """
    )
    result = run_case(smoke(), tmp_path)
    assert result.status == "failed"
    assert "before the fill finished" in result.message


def test_missing_liggghts_names_make_setup(tmp_path: Path):
    profile = Profile(liggghts=("no-such-liggghts-binary",))
    with pytest.raises(SetupError, match="make setup"):
        run_case(smoke(), tmp_path, profile=profile)
    assert not list(tmp_path.iterdir())  # refused before a run directory or lock was made


def test_missing_mpirun_for_ranks(tmp_path: Path):
    profile = Profile(liggghts=("true",), mpirun=("no-such-mpirun",))
    with pytest.raises(SetupError, match="mpirun not found"):
        run_case(case_from_dict({"mpi_ranks": 2}), tmp_path, profile=profile)


def test_config_file_profile(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    config = tmp_path / "c.toml"
    config.write_text('[profile]\nliggghts = ["/opt/lmp", "-echo", "none"]\nmpirun = ["mpiexec"]\n')
    monkeypatch.setenv("DEMCAL_CONFIG", str(config))
    assert load_profile() == Profile(liggghts=("/opt/lmp", "-echo", "none"), mpirun=("mpiexec",))
    config.write_text('[profile]\nliggghts = "rm -rf /"\n')
    with pytest.raises(SetupError, match="list of strings"):
        load_profile()
    monkeypatch.setenv("DEMCAL_CONFIG", str(tmp_path / "missing.toml"))
    with pytest.raises(SetupError, match="does not exist"):
        load_profile()


def test_mpirun_command_line_as_root():
    command = Profile(liggghts=("true",), mpirun=("true",)).command("in.flowbox", 2)
    assert command[0] == "true"
    # LIGGGHTS' screen line-buffered through coreutils' stdbuf, so progress arrives live
    unbuffered = ["stdbuf", "-oL"] if shutil.which("stdbuf") else []
    assert command[-5 - len(unbuffered) :] == ["-np", "2", *unbuffered, "true", "-in", "in.flowbox"]
    assert Profile(liggghts=("true",)).command("in.flowbox", 1) == [
        *unbuffered,
        "true",
        "-in",
        "in.flowbox",
    ]
    if os.geteuid() == 0:
        assert "--allow-run-as-root" in command


def test_a_second_demcal_waits_for_the_run_directory(tmp_path: Path):
    import threading

    order = []

    def holder():
        with RunDir(tmp_path).lock(wait_s=5):
            order.append("first in")
            time.sleep(0.8)
            order.append("first out")

    thread = threading.Thread(target=holder)
    thread.start()
    time.sleep(0.2)
    with RunDir(tmp_path).lock(wait_s=5):
        order.append("second in")
    thread.join()
    assert order == ["first in", "first out", "second in"]
    # and refuses once the wait is over
    thread = threading.Thread(target=holder)
    thread.start()
    time.sleep(0.2)
    with pytest.raises(SetupError, match="try again"), RunDir(tmp_path).lock(wait_s=0.1):
        pass
    thread.join()


@pytest.mark.parametrize(
    ("message", "failure"),
    [
        ("measurement: no heap at the front wall: the free surface is 10.0 mm high", "no_heap"),
        ("measurement: no heap at the back wall: ... the bed did not flow off into a heap",
         "did_not_flow"),
        ("measurement: only 3 profile points on the left flank", "measurement"),
        ("LIGGGHTS exited with code 1 in stage run", "simulation"),
    ],
)  # fmt: skip
def test_a_result_stored_before_failure_was_a_field_gets_it_from_its_message(
    message: str, failure: str
):
    from demcal.run.result import RunResult

    from .fake_calibration import fake_result

    stored = fake_result(load_case("smoke"), status="failed").stored()
    del stored["failure"]
    assert RunResult.model_validate(stored | {"message": message}).failure == failure
    # once a field, the field is what counts: the message is not read again
    typed = stored | {"message": message, "failure": "simulation"}
    assert RunResult.model_validate(typed).failure == "simulation"
