"""Option values and export targets built to break the commands (issue 14, defects 10, 16, 18, 20).

Every numeric option is finite and in its documented range, or it is one line
and exit 2; export targets that would destroy the map, write nothing or write
somewhere else than asked are refused before planning; ``firmware`` refuses
special files in the sketch folder instead of blocking on them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ccpp_tui.cli import main
from tests.cli.helpers import tiny_recording
from tests.helpers import MAPS_DIR, REPO

ROOM = str(MAPS_DIR / "room.txt")
FIG11 = str(MAPS_DIR / "paper-fig11.txt")

#: (the command line up to the option, the option, its range as the error gives it);
#: OUTDIR becomes a fresh folder and REC a short recording
NUMERIC_OPTIONS = [
    (["plan", FIG11], "--cell-size", "from 0.001 to 100"),
    (["plan", FIG11], "--speed", "from 0.001 to 100"),
    (["plan", FIG11], "--turn-time", "from 0 to 3600"),
    (["firmware", FIG11, "OUTDIR"], "--cell-size", "from 0.001 to 100"),
    (["firmware", FIG11, "OUTDIR"], "--speed", "from 0.001 to 100"),
    (["firmware", FIG11, "OUTDIR"], "--turn-time", "from 0 to 3600"),
    (["simulate", FIG11, "--stdout"], "--rate", "0 or a number from 0.001 to 1e+06"),
    (["simulate", FIG11, "--stdout"], "--drop", "from 0 to 1"),
    (["simulate", FIG11, "--stdout"], "--garble", "from 0 to 1"),
    (["simulate", FIG11, "--stdout"], "--boot", "from 0 to 3600"),
    (["simulate", FIG11, "--stdout"], "--seed", "from 0 to 4294967295"),
    (
        ["monitor", FIG11, "--no-ui", "--port", "loop://"],
        "--retry-for",
        "above 0 and at most 86400",
    ),
    (["monitor", FIG11, "--no-ui", "--port", "loop://"], "--baud", "from 1 to 12000000"),
    (["monitor", FIG11, "--no-ui"], "--replay-speed", "from 0.001 to 1e+06"),
    (["bench", "--maps", str(MAPS_DIR)], "--runs", "from 1 to 1000"),
    (["bench"], "--seed", "from 0 to 4294967295"),
]
HOSTILE_NUMBERS = ["nan", "NaN", "inf", "-inf", "infinity", "1e400", "-1e400", "1e-400",
                   "5e-324", "-1", "9" * 5000, "", "3³", "½", "0x10"]  # fmt: skip


@pytest.mark.parametrize(("prefix", "option", "bounds"), NUMERIC_OPTIONS)
@pytest.mark.parametrize("value", HOSTILE_NUMBERS)
def test_every_numeric_option_refuses_non_finite_and_out_of_range_values(
    prefix: list[str],
    option: str,
    bounds: str,
    value: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    if value == "1e-400" and bounds.startswith(("from 0 ", "0 or")):
        pytest.skip("1e-400 is 0.0, inside a range from 0")
    if value == "5e-324" and bounds.startswith(("from 0 ", "above 0 ")):
        pytest.skip("the smallest denormal is inside a range from 0")
    recording = str(tiny_recording(tmp_path / "run.jsonl"))
    places = {"OUTDIR": str(tmp_path), "REC": recording}
    prefix = [places.get(word, word) for word in prefix]
    with pytest.raises(SystemExit) as stopped:
        main([*prefix, f"{option}={value}"])
    assert stopped.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 300, err
    assert f"argument {option}: expected " in err and bounds in err


def test_the_numbers_at_the_ends_of_the_ranges_give_finite_json_and_sketch_constants(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    header = tmp_path / "path.h"
    argv = ["plan", FIG11, "--json", "--cell-size", "100", "--speed", "0.001"]
    assert main([*argv, "--turn-time", "3600", "--arduino-header", str(header)]) == 0

    def refuse(constant: str) -> None:
        raise AssertionError(f"{constant} in the JSON")

    data = json.loads(capsys.readouterr().out, parse_constant=refuse)
    assert data["stats"]["drive_seconds"] > 0
    text = header.read_text()
    assert "#define CCPP_DRIVE_MS 100000000UL" in text  # fits the sketch's 32-bit unsigned long
    assert "#define CCPP_TURN_MS 3600000UL" in text


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", FIG11, "--stdout", "--boot", "nan"],
        ["simulate", FIG11, "--stdout", "--boot", "inf"],
        ["simulate", FIG11, "--stdout", "--drop", "nan"],
        ["monitor", FIG11, "--no-ui", "--port", "/dev/ccpp-no-such-port", "--retry-for", "nan"],
    ],
)
def test_the_shared_number_check_refuses_nan(argv: list[str]) -> None:
    # Defect 16: these crashed with a traceback, or never gave up (hence a child and a timeout).
    result = subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *argv],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=60,
        stdin=subprocess.DEVNULL,
    )
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "expected a number" in result.stderr


# -- export targets (defect 18) --------------------------------------------------


def test_csv_onto_the_map_itself_is_refused_and_the_map_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "room.txt"
    target.write_bytes(Path(ROOM).read_bytes())
    link = tmp_path / "room-link.txt"
    link.symlink_to(target.name)
    for option in ("--csv", "--arduino-header"):
        for same in (str(target), str(link), str(tmp_path / "." / "room.txt")):
            assert main(["plan", str(target), option, same]) == 2
            err = capsys.readouterr().err
            assert err.startswith(f"ccpp-tui: {option}: found ") and "the map being planned" in err
    assert target.read_bytes() == Path(ROOM).read_bytes()


@pytest.mark.parametrize("option", ["--csv", "--arduino-header"])
@pytest.mark.parametrize(
    ("value", "found"),
    [("", "an empty file name"), ("new/", "'new/', a folder name"), (".", "'.', a directory")],
)
def test_empty_and_folder_names_are_refused_with_one_line(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    option: str,
    value: str,
    found: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["plan", ROOM, option, value]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ccpp-tui: {option}: found {found}, expected ") and err.count("\n") == 1
    assert os.listdir(tmp_path) == []


def test_both_exports_to_one_file_or_json_beside_stdout_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "out")
    assert main(["plan", ROOM, "--csv", out, "--arduino-header", out]) == 2
    assert "the same file as --csv" in capsys.readouterr().err
    assert main(["plan", ROOM, "--csv", "-", "--json"]) == 2
    assert "--json: found an export on standard output too" in capsys.readouterr().err
    assert not os.path.exists(out)
    # Both to the null device is fine: nothing is lost.
    assert main(["plan", FIG11, "--csv", os.devnull, "--arduino-header", os.devnull]) == 0


def test_csv_dash_is_the_csv_on_stdout_and_the_table_on_stderr(
    capfd: pytest.CaptureFixture[str],
) -> None:
    assert main(["plan", FIG11, "--csv", "-"]) == 0
    out, err = capfd.readouterr()
    assert out.startswith("width,height,cell_size\r\n5,5,0.25\r\n")
    assert "moves" in err and "moves" not in out


def test_csv_dash_into_head_stops_quietly(tmp_path: Path) -> None:
    big = tmp_path / "big.txt"
    big.write_text(("." * 300 + "\n") * 300)
    pipeline = subprocess.run(
        f"{sys.executable} -m ccpp_tui plan {big} --csv - 2>err.txt | head -c 64 > /dev/null;"
        " echo ${PIPESTATUS[0]}",
        shell=True,
        executable="/bin/bash",
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert pipeline.stdout.strip() == "141"  # as a tool SIGPIPE stopped
    assert (tmp_path / "err.txt").read_text() == ""


# -- firmware and special files (defect 20) --------------------------------------


@pytest.mark.parametrize(
    "name", ["Makefile", "ccpp_follower.ino", "motor_hooks.h", "serial_lines.h", "path.h"]
)
def test_firmware_refuses_a_fifo_in_the_sketch_folder_instead_of_blocking(
    tmp_path: Path, name: str
) -> None:
    folder = tmp_path / "out" / "ccpp_follower"
    folder.mkdir(parents=True)
    os.mkfifo(folder / name)
    result = subprocess.run(
        [sys.executable, "-m", "ccpp_tui", "firmware", FIG11, str(tmp_path / "out")],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=60,  # a regression blocks on the FIFO: the timeout fails the test
    )
    assert result.returncode == 2
    assert result.stderr == (
        f"ccpp-tui: {folder / name}: found a FIFO (named pipe),"
        " expected a regular file (the sketch folder's own)\n"
    )
    assert sorted(os.listdir(folder)) == [name]


def test_firmware_refuses_an_empty_outdir(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["firmware", FIG11, ""]) == 2
    assert capsys.readouterr().err.startswith("ccpp-tui: OUTDIR: found an empty folder name")


def test_control_characters_in_a_name_are_printed_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = str(tmp_path / "evil\x1b]52;c;AAAA\x07\x1b[31m\nmap.txt")
    assert main(["plan", name]) == 2
    err = capsys.readouterr().err
    assert "\x1b" not in err and "\x07" not in err and err.count("\n") == 1
    assert "evil\\x1b]52;c;AAAA\\x07\\x1b[31m\\nmap.txt: found no such file" in err


def test_compare_refuses_its_csv_onto_a_map_it_reads_or_an_empty_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    second = tmp_path / "second.txt"
    second.write_bytes(Path(FIG11).read_bytes())
    assert main(["compare", FIG11, str(second), "--csv", str(second)]) == 2
    assert "the map being planned" in capsys.readouterr().err
    assert second.read_bytes() == Path(FIG11).read_bytes()
    assert main(["compare", FIG11, "--csv", ""]) == 2
    assert "found an empty file name" in capsys.readouterr().err


def test_csv_onto_a_symlink_writes_the_file_it_names(tmp_path: Path) -> None:
    real = tmp_path / "exports" / "plan.csv"
    real.parent.mkdir()
    real.write_text("old\n")
    link = tmp_path / "latest.csv"
    link.symlink_to(real)
    assert main(["plan", FIG11, "--csv", str(link)]) == 0
    assert link.is_symlink() and real.read_text().startswith("width,height,cell_size")


def test_an_argument_with_control_characters_is_refused_on_one_escaped_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit):
        main(["plan", FIG11, "--nope=a\nb\x1b[2J"])
    err = capsys.readouterr().err
    assert err == (
        "ccpp-tui plan: unrecognized arguments: --nope=a\\nb\\x1b[2J (see ccpp-tui plan --help)\n"
    )


@pytest.mark.parametrize(
    ("folder", "found"),
    [("/no/such/folder", "no such folder"), ("/proc/sys", "no permission to write there")],
)
def test_compare_and_plan_find_an_unwritable_target_before_reading_or_planning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], folder: str, found: str
) -> None:
    """`compare --csv` on a read-only place once failed only after planning every map:
    here the second map does not exist, and the target is still what is refused."""
    if found != "no such folder" and not Path(folder).is_dir():
        pytest.skip(f"no {folder} here")
    target = f"{folder}/rows.csv"
    not_yet = str(tmp_path / "not-yet.txt")
    for argv in (["compare", FIG11, not_yet, "--csv", target], ["plan", not_yet, "--csv", target]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert (
            err
            == f"ccpp-tui: {target}: found {found}, expected a file that can be written for --csv\n"
        )
