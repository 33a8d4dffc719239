"""The paper's CSV and the Arduino header: round trips, array widths, the flash limit."""

from __future__ import annotations

import csv
import dataclasses
import io
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.cli import main
from ccpp_tui.errors import InputError
from ccpp_tui.export.arduino import (
    CHUNK_STEPS,
    HOOKS_HEADER_NAME,
    MEGA2560_SKETCH_FLASH,
    PATH_FLASH_LIMIT,
    SERIAL_HEADER_NAME,
    SHARED_HEADER_NAMES,
    PathTooLarge,
    format_arduino_header,
    shipped_header,
    shipped_sketch,
    write_stream_sketch_folder,
)
from ccpp_tui.export.plan_csv import (
    BOUNDARY_HEADER,
    OBSTACLE_HEADER,
    PATH_HEADER,
    format_plan_csv,
    parse_plan_csv,
    read_plan_csv,
    write_plan_csv,
)
from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import MoveKind, Plan, RobotModel, path_arrays
from ccpp_tui.planner.ccost import plan_coverage
from tests.helpers import MAPS_DIR


def blocked_cells(grid: Grid) -> set[tuple[int, int]]:
    ys, xs = np.nonzero(grid.blocked)
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


@pytest.mark.parametrize("name", ["paper-fig11.txt", "room.txt", "arbitrary.txt"])
def test_csv_round_trip_gives_the_same_plan(tmp_path: Path, name: str) -> None:
    grid = load_map(MAPS_DIR / name)
    plan = plan_coverage(grid)
    target = tmp_path / "plan.csv"
    write_plan_csv(plan, grid, target, cell_size=0.3)

    back = read_plan_csv(target)
    assert (back.width, back.height, back.cell_size) == (plan.width, plan.height, 0.3)
    assert set(back.obstacles) == blocked_cells(grid)
    assert back.path == plan.path
    assert back.kinds == plan.kinds
    # The file describes the whole problem: planning its map again gives the same path.
    assert plan_coverage(back.grid(), order=plan.order).path == plan.path


def test_csv_module_reads_the_three_sections(tmp_path: Path) -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    plan = plan_coverage(grid)
    target = tmp_path / "fig11.csv"
    write_plan_csv(plan, grid, target)
    with open(target, newline="") as handle:
        rows = list(csv.reader(handle))
    blank = [i for i, row in enumerate(rows) if not row]
    boundary, obstacles, path = (
        rows[: blank[0]],
        rows[blank[0] + 1 : blank[1]],
        rows[blank[1] + 1 :],
    )
    assert boundary == [["width", "height", "cell_size"], ["5", "5", "0.25"]]
    assert obstacles[0] == ["obstacle_x", "obstacle_y"]
    assert {(int(x), int(y)) for x, y in obstacles[1:]} == {(2, 3), (3, 3), (2, 2)}
    assert path[0] == ["step", "x", "y", "kind"]
    assert path[1] == ["0", "0", "0", "start"]
    assert [(int(x), int(y)) for _, x, y, _ in path[1:]] == plan.path
    assert [int(step) for step, *_ in path[1:]] == list(range(len(plan.path)))
    assert path[-1][3] in {"greedy", "backtrack"}


@st.composite
def small_grids(draw: st.DrawFn) -> Grid:
    width = draw(st.integers(1, 9))
    height = draw(st.integers(1, 9))
    cells = draw(st.lists(st.booleans(), min_size=width * height, max_size=width * height))
    blocked = np.array(cells, dtype=bool).reshape(height, width)
    start_index = draw(st.integers(0, width * height - 1))
    blocked.flat[start_index] = False
    return Grid(blocked, start=(start_index % width, start_index // width))


def csv_by_the_writer(plan: Plan, grid: Grid, cell_size: float) -> str:
    """The plan CSV as Python's csv writer writes it from the plan's lists: the oracle."""
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerows([BOUNDARY_HEADER, (plan.width, plan.height, repr(cell_size)), ()])
    writer.writerow(OBSTACLE_HEADER)
    ys, xs = np.nonzero(grid.blocked)
    writer.writerows(zip(xs.tolist(), ys.tolist(), strict=True))
    writer.writerows([(), PATH_HEADER])
    rows = zip(plan.path, plan.kinds, strict=True)
    writer.writerows((step, x, y, kind.value) for step, ((x, y), kind) in enumerate(rows))
    return out.getvalue()


@given(grid=small_grids(), cell_size=st.floats(0.01, 10.0, allow_nan=False))
def test_the_csv_is_the_csv_writers_byte_for_byte(grid: Grid, cell_size: float) -> None:
    plan = plan_coverage(grid)
    assert format_plan_csv(plan, grid, cell_size) == csv_by_the_writer(plan, grid, cell_size)


def test_a_csv_of_many_chunks_is_the_csv_writers_byte_for_byte() -> None:
    blocked = np.zeros((200, 300), dtype=bool)
    blocked[3::7, 5::11] = True  # pillars: more than one chunk of rows, obstacles among them
    grid = Grid(blocked, start=(0, 0))
    plan = plan_coverage(grid)
    assert len(plan.xy) > 50_000
    written = format_plan_csv(plan, grid, 0.25)
    # From the plan's arrays: not its lists of tuples and kinds (50 s and a gigabyte
    # of Python objects for a 4096x4096 plan).
    assert "path" not in vars(plan) and "kinds" not in vars(plan)
    assert written == csv_by_the_writer(plan, grid, 0.25)


@given(grid=small_grids(), cell_size=st.floats(0.01, 10.0, allow_nan=False))
def test_csv_round_trip_property(grid: Grid, cell_size: float) -> None:
    plan = plan_coverage(grid)
    back = parse_plan_csv(format_plan_csv(plan, grid, cell_size).splitlines(keepends=True))
    assert back.cell_size == cell_size
    assert back.path == plan.path
    assert back.kinds == plan.kinds
    assert set(back.obstacles) == blocked_cells(grid)


GOOD = "width,height,cell_size\r\n3,2,0.25\r\n\r\nobstacle_x,obstacle_y\r\n2,1\r\n\r\n"
GOOD_PATH = "step,x,y,kind\r\n0,0,0,start\r\n1,1,0,greedy\r\n"


@pytest.mark.parametrize(
    ("text", "line", "says"),
    [
        (GOOD + GOOD_PATH.replace("1,1,0,greedy", "1,1,0,sideways"), 9, "kind"),
        (GOOD + GOOD_PATH.replace("1,1,0", "2,1,0"), 9, "step 1"),
        (GOOD + GOOD_PATH.replace("1,1,0", "1,3,0"), 9, "3x2 map"),
        (GOOD + GOOD_PATH.replace("1,1,0", "1,x,0"), 9, "whole number"),
        (GOOD.replace("3,2,0.25", "3,2,-1"), 2, "positive"),
        (GOOD.replace("obstacle_x", "ox") + GOOD_PATH, 4, "obstacle_x,obstacle_y"),
        (GOOD + GOOD_PATH + "\r\nextra\r\n", 10, "nothing after"),
        (GOOD, None, "step,x,y,kind"),
        (GOOD + "step,x,y,kind\r\n", None, "start cell"),
    ],
)
def test_bad_csv_names_the_line(text: str, line: int | None, says: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_plan_csv(text.splitlines(keepends=True), "plan.csv")
    assert caught.value.line == line
    assert says in str(caught.value)
    assert str(caught.value).startswith("plan.csv")


def test_reading_a_missing_csv_is_a_map_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="expected a plan CSV file"):
        read_plan_csv(tmp_path / "nope.csv")


def header_arrays(header: str) -> tuple[str, list[tuple[int, int]]]:
    """The element type and every {x, y} pair of the generated arrays, in order."""
    types = set(re.findall(r"typedef (\w+) ccpp_coord_t;", header))
    assert len(types) == 1
    bodies = re.findall(r"ccppPath\d+\[\]\[2\] CCPP_PATH_FLASH = \{(.*?)\};", header, re.S)
    pairs = [(int(x), int(y)) for body in bodies for x, y in re.findall(r"\{(\d+), (\d+)\}", body)]
    return types.pop(), pairs


def define(header: str, name: str) -> str:
    match = re.search(rf"^#define {name} (\S+)$", header, re.M)
    assert match, name
    return match.group(1)


def test_header_for_a_small_map_uses_bytes() -> None:
    grid = load_map(MAPS_DIR / "paper-fig11.txt")
    robot = RobotModel(cell_size=0.3, speed=0.15, turn_seconds=2.0)
    plan = plan_coverage(grid, robot=robot)
    header = format_arduino_header(plan, "maps/paper-fig11.txt", robot)
    ctype, pairs = header_arrays(header)
    assert ctype == "uint8_t"
    assert pairs == plan.path
    assert define(header, "CCPP_STEPS") == f"{len(plan.path)}UL"
    assert define(header, "CCPP_MAP_WIDTH") == "5U"
    assert define(header, "CCPP_MAP_HEIGHT") == "5U"
    assert define(header, "CCPP_COORD_BYTES") == "1"
    assert define(header, "CCPP_DRIVE_MS") == "2000UL"  # 0.3 m at 0.15 m/s
    assert define(header, "CCPP_TURN_MS") == "2000UL"
    comment = header.split("*/")[0]
    assert "maps/paper-fig11.txt" in comment
    assert "order NSEW" in comment
    assert "start (0, 0)" in comment
    assert f"{plan.stats.moves} moves" in comment
    assert f"{plan.stats.turns} turns" in comment


def test_header_for_a_wide_map_uses_16_bit_and_chunks() -> None:
    grid = Grid.blank(300, 15)
    plan = plan_coverage(grid)
    assert len(plan.path) > CHUNK_STEPS
    header = format_arduino_header(plan, "wide")
    ctype, pairs = header_arrays(header)
    assert ctype == "uint16_t"
    assert pairs == plan.path
    chunks = -(-len(plan.path) // CHUNK_STEPS)
    assert define(header, "CCPP_CHUNKS") == str(chunks)
    for index in range(chunks):
        assert f"pgm_get_far_address(ccppPath{index})" in header


def test_a_256_wide_map_still_fits_bytes() -> None:
    plan = plan_coverage(Grid.blank(256, 2))
    assert header_arrays(format_arduino_header(plan, "edge"))[0] == "uint8_t"
    plan = plan_coverage(Grid.blank(2, 257))
    assert header_arrays(format_arduino_header(plan, "edge"))[0] == "uint16_t"


def test_a_comment_cannot_end_the_c_comment_early() -> None:
    plan = plan_coverage(Grid.blank(2, 2))
    header = format_arduino_header(plan, "maps/*/é.txt")
    assert header.index("*/") == header.index("\n */\n") + 2
    header.encode("ascii")


def test_a_path_too_big_for_the_mega_names_the_limit() -> None:
    grid = Grid.blank(300, 200)  # 16-bit coordinates, 4 bytes a step
    plan = plan_coverage(grid)
    assert len(plan.path) * 4 > PATH_FLASH_LIMIT
    with pytest.raises(PathTooLarge) as caught:
        format_arduino_header(plan, "big")
    message = str(caught.value)
    assert f"{MEGA2560_SKETCH_FLASH:,}" in message
    assert f"{PATH_FLASH_LIMIT:,}" in message
    assert "Mega 2560" in message


def test_the_limit_is_exact() -> None:
    plan = plan_coverage(Grid.blank(4, 4))
    steps = PATH_FLASH_LIMIT // 2
    path = [(i % 2, 0) for i in range(steps)]
    kinds = [MoveKind.START] + [MoveKind.GREEDY] * (steps - 1)
    fits = dataclasses.replace(plan, **_packed(path, kinds))
    assert "CCPP_STEPS" in format_arduino_header(fits, "limit")
    over = dataclasses.replace(plan, **_packed([*path, (0, 0)], [*kinds, MoveKind.GREEDY]))
    with pytest.raises(PathTooLarge):
        format_arduino_header(over, "limit")


def _packed(path: list[tuple[int, int]], kinds: list[MoveKind]) -> dict[str, object]:
    xy, codes = path_arrays(path, kinds)
    return {"xy": xy, "codes": codes}


def test_plan_command_writes_both_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv_file = tmp_path / "room.csv"
    header_file = tmp_path / "path.h"
    status = main(
        [
            "plan",
            str(MAPS_DIR / "room.txt"),
            "--json",
            "--csv",
            str(csv_file),
            "--arduino-header",
            str(header_file),
        ]
    )
    assert status == 0
    assert '"path"' in capsys.readouterr().out
    plan = plan_coverage(load_map(MAPS_DIR / "room.txt"))
    assert read_plan_csv(csv_file).path == plan.path
    assert header_arrays(header_file.read_text())[1] == plan.path


def test_plan_command_reports_an_unwritable_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "missing-folder" / "plan.csv"
    assert main(["plan", str(MAPS_DIR / "room.txt"), "--csv", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert str(target) in err


def test_plan_command_refuses_a_path_over_the_flash_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "big.txt"
    big.write_text("\n".join(["." * 300] * 200) + "\n")
    target = tmp_path / "path.h"
    assert main(["plan", str(big), "--arduino-header", str(target)]) == 2
    err = capsys.readouterr().err
    assert "Mega 2560" in err and f"{PATH_FLASH_LIMIT:,}" in err
    assert not target.exists()


def test_the_flash_limit_error_names_the_header_asked_for(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`--arduino-header /dir/robot.h` once named `path.h`, a file nobody asked for."""
    big = tmp_path / "big.txt"
    big.write_text("\n".join(["." * 300] * 200) + "\n")
    target = tmp_path / "out" / "robot.h"
    target.parent.mkdir()
    assert main(["plan", str(big), "--arduino-header", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ccpp-tui: {target}: found a path of ") and "path.h" not in err
    assert not target.exists()


def test_firmware_command_writes_nothing_for_a_path_too_big(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "big.txt"
    big.write_text("\n".join(["." * 300] * 200) + "\n")
    assert main(["firmware", str(big), str(tmp_path / "out")]) == 2
    assert "Mega 2560" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_firmware_command_reports_a_bad_outdir(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["firmware", str(MAPS_DIR / "room.txt"), str(blocker)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a folder that can be made" in err


def test_firmware_command_writes_the_sketch_folder_and_keeps_edits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["firmware", str(MAPS_DIR / "paper-fig11.txt"), str(tmp_path)]) == 0
    folder = tmp_path / "ccpp_follower"
    sketch = folder / "ccpp_follower.ino"
    hooks = folder / HOOKS_HEADER_NAME
    assert {p.name for p in folder.iterdir()} == {
        "ccpp_follower.ino",
        HOOKS_HEADER_NAME,
        SERIAL_HEADER_NAME,
        "path.h",
        "Makefile",
    }
    assert '#include "path.h"' in sketch.read_text()
    for name in SHARED_HEADER_NAMES:
        assert f'#include "{name}"' in sketch.read_text()
        assert (folder / name).read_bytes() == shipped_header(name)
    assert "BOARD_TAG = mega" in (folder / "Makefile").read_text()

    # The motor hooks live in the shared header: an edited one is kept, as the sketch is.
    edited = hooks.read_text().replace("void setupMotors() {", "void setupMotors() { /* mine */")
    hooks.write_text(edited)
    sketch.write_text(sketch.read_text() + "// my sketch\n")
    assert main(["firmware", str(MAPS_DIR / "room.txt"), str(tmp_path)]) == 0
    assert hooks.read_text() == edited
    assert sketch.read_text().endswith("// my sketch\n")
    assert capsys.readouterr().out.count("kept") == 2
    assert "room.txt" in (folder / "path.h").read_text()

    assert main(["firmware", str(MAPS_DIR / "room.txt"), str(tmp_path), "--replace-sketch"]) == 0
    assert "/* mine */" not in hooks.read_text()
    assert sketch.read_bytes() == shipped_sketch()


def test_firmware_stream_writes_the_protocol_2_sketch_with_no_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    room = str(MAPS_DIR / "room.txt")
    assert main(["firmware", room, str(tmp_path), "--stream", "--speed", "0.5"]) == 0
    folder = tmp_path / "ccpp_stream"
    assert sorted(p.name for p in folder.iterdir()) == [
        "Makefile",
        "ccpp_stream.ino",
        HOOKS_HEADER_NAME,
        "robot.h",
        SERIAL_HEADER_NAME,
    ]
    assert (folder / "ccpp_stream.ino").read_bytes() == shipped_sketch("ccpp_stream")
    for name in SHARED_HEADER_NAMES:
        assert f'#include "{name}"' in (folder / "ccpp_stream.ino").read_text()
        assert (folder / name).read_bytes() == shipped_header(name)
    assert "TARGET = ccpp_stream" in (folder / "Makefile").read_text()
    robot_h = (folder / "robot.h").read_text()
    assert "#define CCPP_DRIVE_MS 500UL" in robot_h  # 0.25 m at 0.5 m/s
    assert "40x20" in robot_h
    assert "wrote" in capsys.readouterr().out
    # An edited sketch is kept, as the follower's is; robot.h is rewritten.
    (folder / "ccpp_stream.ino").write_text("// my motors\n")
    assert main(["firmware", room, str(tmp_path), "--stream"]) == 0
    assert (folder / "ccpp_stream.ino").read_text() == "// my motors\n"
    assert "#define CCPP_DRIVE_MS 1250UL" in (folder / "robot.h").read_text()


@pytest.mark.parametrize("stream", [False, True], ids=["follower", "stream"])
@pytest.mark.parametrize("name", SHARED_HEADER_NAMES)
def test_an_edited_shared_header_is_kept_until_replace_sketch(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, stream: bool
) -> None:
    command = ["firmware", str(MAPS_DIR / "paper-fig11.txt"), str(tmp_path)]
    command += ["--stream"] if stream else []
    folder = tmp_path / ("ccpp_stream" if stream else "ccpp_follower")
    assert main(command) == 0
    header = folder / name
    edited = header.read_text() + "/* mine */\n"
    header.write_text(edited)
    capsys.readouterr()

    assert main(command) == 0
    assert header.read_text() == edited
    kept = [line for line in capsys.readouterr().out.splitlines() if line.startswith("kept")]
    assert kept == [f"kept     {header} (edited; --replace-sketch overwrites it)"]
    other = next(other for other in SHARED_HEADER_NAMES if other != name)
    assert (folder / other).read_bytes() == shipped_header(other)

    assert main([*command, "--replace-sketch"]) == 0
    assert header.read_bytes() == shipped_header(name)
    assert "kept" not in capsys.readouterr().out


def test_firmware_stream_refuses_a_map_past_the_links_cells(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="16-bit"):
        write_stream_sketch_folder((70000, 3), tmp_path, "wide.map", RobotModel())
    assert not (tmp_path / "ccpp_stream").exists()
