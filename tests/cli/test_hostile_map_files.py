"""Map files the commands must read once, bounded, or refuse in one line (issue 23)."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from ccpp_tui.maps.ros_yaml import MAX_MAP_YAML_BYTES
from tests.helpers import REPO, one_line_exit_2, run_capped
from tests.maps.helpers import write_map_yaml, write_room


def feed_fifo(fifo: Path, data: bytes, times: int = 1) -> threading.Thread:
    """Write ``data`` into ``fifo`` for each of ``times`` readers, in a daemon thread.

    Daemon: a reader that never comes leaves a blocked thread, not a hung test run.
    """

    def write() -> None:
        for _ in range(times):
            with fifo.open("wb") as pipe:
                pipe.write(data)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    return writer


# -- the export-target check reads no map (item 12) -------------------------------


@pytest.mark.parametrize("command", ["plan", "compare"])
def test_a_yaml_name_on_an_endless_device_is_one_line_in_the_export_check(
    tmp_path: Path, command: str
) -> None:
    zero = tmp_path / "z.yaml"
    zero.symlink_to("/dev/zero")
    result = run_capped([command, str(zero), "--csv", str(tmp_path / "out.csv")], timeout=60)
    stderr = one_line_exit_2(result)
    assert f"found a map YAML of more than {MAX_MAP_YAML_BYTES:,} bytes" in stderr
    assert not (tmp_path / "out.csv").exists()


@pytest.mark.parametrize("command", ["plan", "compare"])
def test_a_fifo_named_yaml_is_read_once_by_the_map_read(tmp_path: Path, command: str) -> None:
    """The export check once ate the FIFO's content, and the map read then waited for ever."""
    yaml_text = write_room(tmp_path).read_bytes()
    fifo = tmp_path / "m.yaml"
    os.mkfifo(fifo)
    feed_fifo(fifo, yaml_text.replace(b"image: room.pgm", f"image: {tmp_path}/room.pgm".encode()))
    out = tmp_path / "out.csv"
    result = run_capped([command, str(fifo), "--csv", str(out)], timeout=60)
    assert result.returncode == 0, result.stderr[-2000:]
    assert out.stat().st_size > 0


# -- images that are special files or pipes (items 13, 14) ---------------------------


def test_an_image_that_is_a_fifo_is_refused_in_one_line(tmp_path: Path) -> None:
    yaml = write_room(tmp_path)
    pgm = (tmp_path / "room.pgm").read_bytes()
    (tmp_path / "room.pgm").unlink()
    os.mkfifo(tmp_path / "room.pgm")
    # Even with a whole PGM written into it the read once hung: it opened the image again.
    feed_fifo(tmp_path / "room.pgm", pgm, times=2)
    stderr = one_line_exit_2(run_capped(["plan", str(yaml)], timeout=60))
    assert f"{tmp_path / 'room.pgm'}: found a FIFO (named pipe), expected a regular image file" in (
        stderr
    )


def test_an_image_that_is_a_device_is_refused_in_one_line(tmp_path: Path) -> None:
    yaml = write_map_yaml(tmp_path, "/dev/zero", "zero.yaml")
    stderr = one_line_exit_2(run_capped(["plan", str(yaml)], timeout=60))
    assert "/dev/zero: found a character device, expected a regular image file" in stderr


def test_an_image_through_a_pipe_is_read(tmp_path: Path) -> None:
    """`plan <(cat room.pgm) --resolution 0.1`: the format check and the reader share one read."""
    write_room(tmp_path)
    script = 'exec "$0" -m ccpp_tui plan <(cat "$1") --resolution 0.1 --json'
    result = subprocess.run(
        ["bash", "-c", script, sys.executable, str(tmp_path / "room.pgm")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert '"covered":64' in result.stdout.replace(" ", "")


def test_an_image_fifo_given_as_the_map_is_read_as_cat_would(tmp_path: Path) -> None:
    write_room(tmp_path)
    fifo = tmp_path / "image-fifo"
    os.mkfifo(fifo)
    feed_fifo(fifo, (tmp_path / "room.pgm").read_bytes())
    result = run_capped(["plan", str(fifo), "--resolution", "0.1", "--json"], timeout=60)
    assert result.returncode == 0, result.stderr[-2000:]


# -- names over 255 bytes (item 16) -------------------------------------------------

#: A file name over the 255 bytes a Linux file system allows in one path component.
LONG = "x" * 300


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "LONG_IMAGE_YAML"],
        ["compare", "LONG_IMAGE_YAML"],
        ["simulate", "LONG_IMAGE_YAML", "--stdout", "--rate", "0", "--boot", "0"],
        ["firmware", "LONG_IMAGE_YAML", "OUTDIR"],
        ["monitor", "LONG_IMAGE_YAML", "--no-ui", "--exec", "true"],
        ["plan", f"{LONG}.txt"],
        ["plan", f"{LONG}.yaml", "--csv", "out.csv"],
        ["compare", "ROOM", f"{LONG}.txt"],
        ["firmware", "ROOM", f"OUTDIR/{LONG}"],
        ["bench", "--maps", LONG],
        ["bench", "--quick", "--save", LONG],
        ["bench", "--planners", LONG],
    ],
    ids=lambda argv: "-".join(a if len(a) < 20 else "LONG" for a in argv[:3]),
)
def test_a_name_over_255_bytes_is_one_line_in_every_command(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
) -> None:
    from ccpp_tui.cli import main

    monkeypatch.chdir(tmp_path)
    long_image = write_map_yaml(tmp_path, f"{LONG}.pgm", "long-image.yaml")
    room_map = tmp_path / "room.txt"
    room_map.write_text("....\n.S..\n")
    names = {
        "LONG_IMAGE_YAML": str(long_image),
        "ROOM": str(room_map),
        "OUTDIR": str(tmp_path / "fw"),
    }
    argv = [names.get(a, a).replace("OUTDIR", str(tmp_path / "fw")) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ccpp-tui: "), err
    assert "x" * 60 in err  # the name is said
