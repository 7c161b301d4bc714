"""A claim that holds where flock does not (demcal.core.claims): two processes racing
for one folder never hold it at once; a claim whose holder is gone or silent is
recovered; a live one is waited for, then refused in one line."""

from __future__ import annotations

import json
import multiprocessing
import os
import socket
import time
from pathlib import Path

import pytest

from demcal.core.claims import CLAIM_NAME, folder_claim
from demcal.core.errors import SetupError


def _hold(folder: str, log: str, rounds: int) -> None:
    for _ in range(rounds):
        with folder_claim(Path(folder), wait_s=30.0, busy="busy"):
            with open(log, "a") as f:
                f.write(f"in {os.getpid()}\n")
            time.sleep(0.05)
            with open(log, "a") as f:
                f.write(f"out {os.getpid()}\n")


def test_two_processes_racing_for_one_folder_never_hold_it_at_once(tmp_path: Path):
    log = tmp_path / "log"
    context = multiprocessing.get_context("spawn")  # no flock inherited: the claim alone
    racers = [context.Process(target=_hold, args=(str(tmp_path), str(log), 8)) for _ in range(2)]
    for racer in racers:
        racer.start()
    for racer in racers:
        racer.join(60)
        assert racer.exitcode == 0
    lines = log.read_text().split("\n")[:-1]
    assert len(lines) == 2 * 2 * 8
    for enter, leave in zip(lines[::2], lines[1::2], strict=True):  # in, out, in, out …
        assert enter.startswith("in ") and leave == "out " + enter.split()[1]
    assert not (tmp_path / CLAIM_NAME).exists()  # each released its own


def _planted(folder: Path, host: str, pid: int, age_s: float = 0.0) -> Path:
    path = folder / CLAIM_NAME
    path.write_text(json.dumps({"host": host, "pid": pid, "token": "theirs"}))
    if age_s:
        old = time.time() - age_s
        os.utime(path, (old, old))
    return path


def test_a_claim_whose_holder_is_gone_is_recovered_at_once(tmp_path: Path):
    dead = multiprocessing.get_context("spawn").Process(target=time.sleep, args=(0,))
    dead.start()
    dead.join()
    _planted(tmp_path, socket.gethostname(), dead.pid)
    started = time.monotonic()
    with folder_claim(tmp_path, wait_s=5.0, busy="busy"):
        assert json.loads((tmp_path / CLAIM_NAME).read_text())["pid"] == os.getpid()
    assert time.monotonic() - started < 1.0


def test_a_silent_claim_of_another_host_is_broken_once_stale(tmp_path: Path):
    _planted(tmp_path, "a-node-far-away", 12345, age_s=10.0)
    with folder_claim(tmp_path, wait_s=5.0, busy="busy", stale_after_s=5.0):
        assert json.loads((tmp_path / CLAIM_NAME).read_text())["token"] != "theirs"


def test_a_live_claim_is_waited_for_then_refused_in_one_line(tmp_path: Path):
    _planted(tmp_path, "a-node-far-away", 12345)  # fresh: its holder may well run
    said: list[str] = []
    refused = pytest.raises(SetupError, match="claimed by demcal pid 12345 on a-node-far-away")
    with refused, folder_claim(tmp_path, wait_s=0.5, busy="busy", on_wait=said.append):
        pass
    assert len(said) == 1 and "waiting up to 0.5 s" in said[0]
    assert json.loads((tmp_path / CLAIM_NAME).read_text())["token"] == "theirs"  # untouched
