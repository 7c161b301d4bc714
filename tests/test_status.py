"""Run status from crafted logs (no LIGGGHTS needed)."""

import pytest

from demcal.case import case_from_dict
from demcal.run.launch import Execution
from demcal.run.logscan import scan_log
from demcal.run.status import decide_status
from demcal.scene.plan import plan_scene

SCENE = plan_scene(case_from_dict({"particles": {"count": 200}}))

HEAD = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2022-01-26-19:42:32 by buildd)
DEMCAL stage fill
    Step    Atoms         KinEng            CPU
       0        0              0              0
    2686      100   0.0012345678     0.12345678
"""
INSERTED = "DEMCAL inserted 200 of 200\nDEMCAL stage rest\n"
CHECK = "DEMCAL check time=3.1 ke_grain=1e-12 plate=40 grains=41 quiet=3\n"
TAIL = "DEMCAL at_rest time=4.25\nDEMCAL escaped 0\nDEMCAL done\n"


def status_of(text: str, exit_code: int = 0, timed_out: bool = False) -> tuple[str, str]:
    execution = Execution(
        exit_code=exit_code, wall_s=1.0, timed_out=timed_out, scan=scan_log(text),
        wall_clock_limit_s=60.0,
    )  # fmt: skip
    finding = decide_status(execution, SCENE)
    return finding.status, finding.message


def test_a_complete_log_is_ok():
    status, message = status_of(HEAD + INSERTED + CHECK + TAIL)
    assert status == "ok"
    assert "4.25" in message
    scan = scan_log(HEAD + INSERTED + CHECK + TAIL)
    assert scan.liggghts_version == "LIGGGHTS-PUBLIC 3.8.0"
    assert scan.checks[0].on_plate == 40
    assert scan.end_time_s == 4.25


@pytest.mark.parametrize(
    ("text", "exit_code", "status", "hint"),
    [
        (
            HEAD + "ERROR: Lost atoms: original 100 current 99 (../thermo.cpp:396)\n",
            1,
            "failed",
            "Lost",
        ),
        (HEAD + INSERTED + CHECK, 139, "failed", "code 139"),
        (HEAD + "DEMCAL inserted 87 of 200\n" + TAIL, 0, "failed", "inserted 87 of 200"),
        (HEAD, 0, "failed", "before the fill finished"),
        (HEAD + INSERTED + CHECK, 0, "failed", "before writing the final state"),
        (
            HEAD + INSERTED + "DEMCAL at_rest time=4\nDEMCAL escaped 3\nDEMCAL done\n",
            0,
            "failed",
            "3 grains",
        ),
        (
            HEAD + INSERTED + "DEMCAL not_settled time=20.0\nDEMCAL escaped 0\nDEMCAL done\n",
            0,
            "not_settled",
            "not at rest after 20.00 s",
        ),
        (
            "WARNING: time-step is 499.452020 % of rayleigh time (./src/fix_check.cpp:200)\n"
            + HEAD
            + "DEMCAL inserted 0 of 200\n"
            + TAIL,
            0,
            "unstable",
            "499 % of the Rayleigh time",
        ),
        (
            HEAD + "  5372      100            nan     0.5\n" + INSERTED + TAIL,
            0,
            "unstable",
            "NaN",
        ),
        (
            HEAD + "    5372      100   1234.5     0.5\n" + INSERTED + TAIL,
            0,
            "unstable",
            "more than the fall can give",
        ),
        ("garbage \x00 output\nSegmentation fault\n", -11, "failed", "killed by SIGSEGV"),
    ],
)
def test_failures_from_logs(text, exit_code, status, hint):
    got, message = status_of(text, exit_code)
    assert got == status
    assert hint in message


def test_timeout_is_failed_even_with_a_clean_log():
    status, message = status_of(HEAD + INSERTED, exit_code=-15, timed_out=True)
    assert status == "failed"
    assert "wall-clock limit" in message


def test_whitelist_warnings_are_not_instability():
    text = "WARNING: \n\tThe contact model you specified is not located in any whitelist.\n"
    status, _ = status_of(text + HEAD + INSERTED + TAIL)
    assert status == "ok"
