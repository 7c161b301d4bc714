"""Files demcal writes into can be planted (issue 32, class 1): a link is never
followed, a special file never blocks or is written, a foreign file is never truncated."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from demcal.calibrate.record.journal import Journal, JournalHeader
from demcal.core.atomic import write_through_temporary
from demcal.core.errors import SetupError
from demcal.core.locks import LOCK_NAME, folder_lock, holder_pid
from demcal.core.owned_files import open_owned, refuse_planted, replace_owned
from demcal.run.rundir import DUMP_FOLDER, LOG_NAME, RunDir
from demcal.scene.deck import RenderedRun

PRECIOUS = "precious\n"


@pytest.fixture
def victim(tmp_path: Path) -> Path:
    path = tmp_path / "victim.txt"
    path.write_text(PRECIOUS)
    return path


@pytest.mark.parametrize(
    ("plant", "says"),
    [
        (lambda p, v: p.symlink_to(v), "is a symbolic link"),
        (lambda p, v: os.mkfifo(p), "is a FIFO"),
        (lambda p, v: p.mkdir(), "is a folder"),
        (lambda p, v: os.link(v, p), "has 1 other hard link"),
    ],
    ids=["symlink", "fifo", "folder", "hard link"],
)
def test_a_planted_file_is_refused_and_left_alone(tmp_path: Path, victim: Path, plant, says):
    path = tmp_path / "owned"
    plant(path, victim)
    for opener in (
        lambda: open_owned(path, "journal", os.O_RDWR | os.O_APPEND | os.O_CREAT),
        lambda: replace_owned(path, "journal"),
        lambda: refuse_planted(path, "journal"),
    ):
        with pytest.raises(SetupError, match=f"the journal {says}"):
            opener()
    assert victim.read_text() == PRECIOUS


def test_open_owned_never_truncates_at_open_time(tmp_path: Path):
    with pytest.raises(ValueError, match="never truncates"):
        open_owned(tmp_path / "x", "file", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)


def test_a_journal_appended_through_a_planted_link_is_refused(tmp_path: Path, victim: Path):
    (tmp_path / "journal.jsonl").symlink_to(victim)
    with pytest.raises(SetupError, match="symbolic link"):
        Journal(tmp_path / "journal.jsonl").append(JournalHeader(case_sha256="0" * 64, target=1.0))
    assert victim.read_text() == PRECIOUS


def test_the_lock_names_its_holder_to_a_waiter(tmp_path: Path):
    heard: list[str] = []
    held, release = threading.Event(), threading.Event()

    def hold() -> None:
        with folder_lock(tmp_path, 0.0, "busy"):
            held.set()
            release.wait(10)

    holder = threading.Thread(target=hold)
    holder.start()
    held.wait(10)
    fd = os.open(tmp_path / LOCK_NAME, os.O_RDONLY)
    assert holder_pid(fd) == os.getpid()
    os.close(fd)
    busy = rf"busy \(held by demcal pid {os.getpid()}\)"
    with pytest.raises(SetupError, match=busy), folder_lock(tmp_path, 0.6, "busy", heard.append):
        pass
    release.set()
    holder.join()
    assert heard == [f"waiting up to 0.6 s for demcal pid {os.getpid()}, which holds {tmp_path}"]
    with folder_lock(tmp_path, 0.0, "busy"):  # released: taken at once
        pass


def test_preparing_a_run_removes_planted_links_without_following_them(tmp_path: Path, victim: Path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "keep.txt").write_text(PRECIOUS)
    folder = RunDir(tmp_path / "run")
    folder.create()
    (folder.path / LOG_NAME).symlink_to(victim)  # LIGGGHTS would truncate it
    (folder.path / DUMP_FOLDER).symlink_to(elsewhere)  # and dump into another folder
    folder.prepare(RenderedRun(files={"in.flowbox": "# deck\n"}))
    assert not (folder.path / LOG_NAME).exists()
    assert (folder.path / DUMP_FOLDER).is_dir() and not (folder.path / DUMP_FOLDER).is_symlink()
    assert victim.read_text() == PRECIOUS
    assert (elsewhere / "keep.txt").read_text() == PRECIOUS


def test_a_run_file_in_a_linked_sub_folder_is_refused(tmp_path: Path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    folder = RunDir(tmp_path / "run")
    folder.create()
    (folder.path / "meshes").symlink_to(elsewhere)
    with pytest.raises(SetupError, match="sub-folder is a symbolic link"):
        folder.prepare(RenderedRun(files={"meshes/plate.stl": "solid plate\n"}))
    assert list(elsewhere.iterdir()) == []


def test_a_picture_is_never_written_through_a_planted_temporary_name(tmp_path: Path, victim: Path):
    # the name the old code wrote to first: .heap.tmp.png beside heap.png
    (tmp_path / ".heap.tmp.png").symlink_to(victim)
    write_through_temporary(tmp_path / "heap.png", lambda tmp: Path(tmp).write_text("png"))
    assert (tmp_path / "heap.png").read_text() == "png"
    assert victim.read_text() == PRECIOUS
