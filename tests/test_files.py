"""Safe writes: atomic through symlinks, devices and stdout streamed, the rest refused.

The permissions, owner, folder sync and temporary-file promises of
:func:`ccpp_tui.files.write_atomic` (issue 14, defects 12 and 17).
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

from ccpp_tui.errors import InputError
from ccpp_tui.files import check_output, write_atomic
from ccpp_tui.maps.load import load_map, save_map
from tests.helpers import MAPS_DIR, REPO

is_root = os.geteuid() == 0


def temps_in(folder: Path) -> list[str]:
    return sorted(name for name in os.listdir(folder) if name.endswith(".tmp"))


# -- symlinks and special files (defect 12) ---------------------------------------


def test_a_save_through_a_symlink_replaces_the_target_and_keeps_the_link(tmp_path: Path) -> None:
    real = tmp_path / "maps" / "room.txt"
    real.parent.mkdir()
    real.write_bytes((MAPS_DIR / "room.txt").read_bytes())
    link = tmp_path / "current.txt"
    link.symlink_to(Path("maps") / "room.txt")
    grid = load_map(link)
    grid.blocked[1, 1] = True
    save_map(grid, link)
    assert link.is_symlink() and os.readlink(link) == str(Path("maps") / "room.txt")
    assert load_map(real) == grid
    assert temps_in(real.parent) == [] and temps_in(tmp_path) == []


def test_a_chain_of_links_and_a_dangling_link_are_written_through(tmp_path: Path) -> None:
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("c")  # c does not exist yet
    write_atomic(tmp_path / "a", b"one\n")
    assert (tmp_path / "c").read_bytes() == b"one\n"
    assert (tmp_path / "a").is_symlink() and (tmp_path / "b").is_symlink()
    write_atomic(tmp_path / "a", b"two\n")
    assert (tmp_path / "c").read_bytes() == b"two\n"


def test_a_symlink_loop_is_an_input_error(tmp_path: Path) -> None:
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("a")
    with pytest.raises(InputError, match="a loop of symbolic links"):
        write_atomic(tmp_path / "a", b"x")


@pytest.mark.skipif(not is_root, reason="making a device node needs root")
def test_a_character_device_is_written_directly_and_stays_a_device(tmp_path: Path) -> None:
    null = tmp_path / "null"
    os.mknod(null, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # the null device's numbers
    write_atomic(null, b"x" * 300_000)
    assert stat.S_ISCHR(null.lstat().st_mode)
    assert os.listdir(tmp_path) == ["null"]


def test_dev_null_is_written_without_touching_dev() -> None:
    before = sorted(os.listdir("/dev"))
    write_atomic("/dev/null", b"plan\n" * 1000)
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    assert sorted(os.listdir("/dev")) == before


def test_dash_and_dev_stdout_are_standard_output(capfdbinary: pytest.CaptureFixture[bytes]) -> None:
    write_atomic("-", b"a\n")
    write_atomic("/dev/stdout", [b"b\n", b"c\n"])
    assert capfdbinary.readouterr().out == b"a\nb\nc\n"


@pytest.mark.parametrize("kind", ["fifo", "socket"])
def test_other_special_files_are_refused_without_blocking(tmp_path: Path, kind: str) -> None:
    target = tmp_path / "special"
    if kind == "fifo":
        os.mkfifo(target)
    else:
        import socket

        server = socket.socket(socket.AF_UNIX)
        server.bind(str(target))
        server.close()
    link = tmp_path / "link"
    link.symlink_to(target)
    for name in (target, link):
        with pytest.raises(InputError) as caught:
            write_atomic(name, b"x")
        assert "a FIFO (named pipe)" in str(caught.value) or "a socket" in str(caught.value)
    assert sorted(os.listdir(tmp_path)) == ["link", "special"]


@pytest.mark.parametrize(
    ("name", "found"),
    [("", "an empty file name"), ("new/", "'new/', a folder name"), (".", "'.', a directory")],
)
def test_names_that_are_no_file_are_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, found: str
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as caught:
        check_output(name, "--csv")
    assert caught.value.source == "--csv" and caught.value.found == found
    with pytest.raises(InputError):
        write_atomic(name, b"x")
    assert os.listdir(tmp_path) == []


# -- permissions, owner, durability (defect 17) -----------------------------------


def test_a_new_file_honours_the_umask(tmp_path: Path) -> None:
    old = os.umask(0o077)
    try:
        write_atomic(tmp_path / "private.txt", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "private.txt").stat().st_mode) == 0o600
    old = os.umask(0o002)
    try:
        write_atomic(tmp_path / "shared.txt", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "shared.txt").stat().st_mode) == 0o664


def test_a_replaced_file_keeps_its_mode(tmp_path: Path) -> None:
    target = tmp_path / "map.txt"
    target.write_bytes(b"old")
    target.chmod(0o640)
    write_atomic(target, b"new")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640 and target.read_bytes() == b"new"


@pytest.mark.skipif(not is_root, reason="giving a file to another user needs root")
def test_root_replacing_a_users_file_keeps_its_owner_and_group(tmp_path: Path) -> None:
    target = tmp_path / "users-map.txt"
    target.write_bytes(b"old")
    os.chown(target, 4321, 4322)
    target.chmod(0o604)
    write_atomic(target, b"new")
    info = target.stat()
    assert (info.st_uid, info.st_gid, stat.S_IMODE(info.st_mode)) == (4321, 4322, 0o604)


def test_the_folder_is_synced_after_the_rename(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    synced: list[tuple[bool, bool]] = []  # (a folder?, the target there yet?)
    real_fsync = os.fsync
    target = tmp_path / "map.txt"

    def watching_fsync(fd: int) -> None:
        synced.append((stat.S_ISDIR(os.fstat(fd).st_mode), target.exists()))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", watching_fsync)
    write_atomic(target, b"x")
    assert synced == [(False, False), (True, True)]


# -- temporary files on every error path (defect 17) -------------------------------


def test_a_failing_rename_leaves_no_temp_and_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "map.txt"
    target.write_bytes(b"old")

    def disk_full(src: object, dst: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", disk_full)
    with pytest.raises(OSError, match="No space"):
        write_atomic(target, b"new")
    assert target.read_bytes() == b"old" and temps_in(tmp_path) == []


@pytest.mark.parametrize("error", [ValueError("bad row"), KeyboardInterrupt()])
def test_a_producer_failing_half_way_leaves_no_temp(tmp_path: Path, error: BaseException) -> None:
    target = tmp_path / "plan.csv"
    target.write_bytes(b"old")

    def chunks() -> Iterator[bytes]:
        yield b"half"
        raise error

    with pytest.raises(type(error)):
        write_atomic(target, chunks())
    assert target.read_bytes() == b"old" and temps_in(tmp_path) == []


#: A save that stops half way until it is killed, as a crash or SIGKILL would.
STUCK_SAVE = textwrap.dedent(
    """
    import sys, time
    from ccpp_tui.files import write_atomic

    def chunks():
        yield b"half a file"
        print("writing", flush=True)
        time.sleep(600)
        yield b"never"

    write_atomic(sys.argv[1], chunks())
    """
)
#: A save in progress on a file system without O_TMPFILE: its named temp, locked.
LIVE_TEMP = textwrap.dedent(
    """
    import fcntl, sys, time
    handle = open(sys.argv[1], "wb")
    fcntl.flock(handle, fcntl.LOCK_EX)
    print("writing", flush=True)
    time.sleep(600)
    """
)


def start(script: str, target: Path) -> subprocess.Popen[str]:
    child = subprocess.Popen(
        [sys.executable, "-c", script, str(target)],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert child.stdout is not None and child.stdout.readline() == "writing\n"
    return child


def test_a_save_killed_half_way_leaves_the_old_file_and_no_temp(tmp_path: Path) -> None:
    target = tmp_path / "map.txt"
    target.write_bytes(b"old")
    child = start(STUCK_SAVE, target)
    child.send_signal(signal.SIGKILL)
    child.wait(30)
    assert target.read_bytes() == b"old"
    if hasattr(os, "O_TMPFILE"):
        assert temps_in(tmp_path) == []  # the half-written temp never had a name
    write_atomic(target, b"new")
    assert target.read_bytes() == b"new" and temps_in(tmp_path) == []


def test_the_next_save_sweeps_a_temp_a_killed_save_left(tmp_path: Path) -> None:
    # What a save killed between naming its temp and the rename leaves (or any
    # killed save on a file system without O_TMPFILE): a temp nobody holds.
    target = tmp_path / "map.txt"
    target.write_bytes(b"old")
    stale = tmp_path / ".map.txt.0badf00d.tmp"
    stale.write_bytes(b"half")
    other = tmp_path / ".other.txt.0badf00d.tmp"  # another file's: kept
    other.write_bytes(b"")
    write_atomic(target, b"new")
    assert target.read_bytes() == b"new"
    assert temps_in(tmp_path) == [other.name]


def test_a_temp_another_save_is_writing_is_kept(tmp_path: Path) -> None:
    target = tmp_path / "map.txt"
    target.write_bytes(b"old")
    live = tmp_path / ".map.txt.1ive1ive.tmp"
    child = start(LIVE_TEMP, live)
    try:
        write_atomic(target, b"mine")
        assert temps_in(tmp_path) == [live.name] and target.read_bytes() == b"mine"
    finally:
        child.kill()
        child.wait(30)


def test_a_map_is_never_saved_to_standard_output(capfdbinary: pytest.CaptureFixture[bytes]) -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    for name in ("-", "/dev/stdout"):
        with pytest.raises(InputError, match="found standard output, expected a map file"):
            save_map(grid, name)
    assert capfdbinary.readouterr().out == b""


def test_a_pipe_from_process_substitution_is_written_as_a_stream(tmp_path: Path) -> None:
    # bash's >(...) hands over /dev/fd/N of a pipe that has its reader: a stream, not a FIFO.
    # (`wait` waits for the reader too, so got.txt is complete when bash ends.)
    result = subprocess.run(
        [
            "/bin/bash",
            "-c",
            f"{sys.executable} -c 'import sys; from ccpp_tui.files import write_atomic;"
            ' write_atomic(sys.argv[1], [b"a\\n", b"b\\n"])\' >(cat > got.txt); wait',
        ],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "got.txt").read_bytes() == b"a\nb\n"
