"""``ccpp-tui plan`` and friends on ROS maps and images, run as a user runs them."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from tests.helpers import MAPS_DIR, REPO
from tests.maps.helpers import ros_maps_dir, write_map_yaml, write_pgm


def ccpp(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )


def test_the_acceptance_command_on_depot(tmp_path: Path) -> None:
    depot = ros_maps_dir() / "depot.yaml"
    before = depot.read_bytes()
    result = ccpp(
        "plan", str(depot), "--cell-size", "0.3",
        "--png", "depot.png", "--waypoints", "depot.csv", "--ros-path", "depot.yaml",
        cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert depot.read_bytes() == before
    assert "grey 205" in result.stderr  # the saver-unknown warning
    rows = list(csv.reader((tmp_path / "depot.csv").open()))
    message = yaml.safe_load((tmp_path / "depot.yaml").read_text())
    assert rows[0] == ["x", "y", "yaw", "kind"]
    assert len(message["poses"]) == len(rows) - 1 > 4000
    with Image.open(tmp_path / "depot.png") as picture:
        assert picture.width >= 100 * 12 and picture.height > 51 * 12


def test_plan_json_reports_the_frame_and_the_covered_share(tmp_path: Path) -> None:
    grey = np.full((40, 60), 254, dtype=np.uint8)
    grey[12:18, 22:27] = 0  # not on cell edges: blocked cells keep some free pixels
    write_pgm(tmp_path / "room.pgm", grey)
    yaml_path = write_map_yaml(tmp_path, "room.pgm", resolution=0.05, origin=[-1.0, 2.0, 0.5])
    result = ccpp("plan", str(yaml_path), "--cell-size", "0.25", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["frame"] == {"origin": [-1.0, 2.0, 0.5], "cell_size": 0.25, "angle": 0.0}
    assert 0 < data["free_area_covered"] < 1
    assert data["map"] == {"width": 12, "height": 8}
    text = json.loads(ccpp("plan", str(MAPS_DIR / "room.txt"), "--json").stdout)
    assert "frame" not in text and "free_area_covered" not in text


def test_an_image_takes_resolution_and_thresholds(tmp_path: Path) -> None:
    grey = np.full((20, 20), 255, dtype=np.uint8)
    grey[:, 10:] = 150  # occ 0.41: unknown with the saver's thresholds, free from 0.45
    Image.fromarray(grey).save(tmp_path / "plan.png")
    missing = ccpp("plan", str(tmp_path / "plan.png"))
    assert missing.returncode == 2
    assert missing.stderr.strip().endswith("expected --resolution M, the metres a pixel spans")
    assert "\n" not in missing.stderr.strip()
    half = json.loads(ccpp("plan", str(tmp_path / "plan.png"), "--resolution", "0.05",
                           "--json").stdout)  # fmt: skip
    whole = json.loads(ccpp("plan", str(tmp_path / "plan.png"), "--resolution", "0.05",
                            "--free-thresh", "0.45", "--json").stdout)  # fmt: skip
    assert half["stats"]["covered"] < whole["stats"]["covered"] == 16
    free = json.loads(ccpp("plan", str(tmp_path / "plan.png"), "--resolution", "0.05",
                           "--unknown", "free", "--json").stdout)  # fmt: skip
    assert free["stats"]["covered"] == 16


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (
            ["--resolution", "0.05", "--robot-radius", "0"],
            "argument --robot-radius: expected a number above 0",
        ),
        (["--resolution", "-1"], "argument --resolution: expected a number from 1e-06 to 100"),
        (
            ["--resolution", "0.05", "--occupied-thresh", "1.2"],
            "argument --occupied-thresh: expected a number from 0 to 1",
        ),
        (["--resolution", "0.05", "--cell-size", "0.01"], "smaller than its 0.05 m pixels"),
        (["--resolution", "0.05", "--frame-id", "a b", "--ros-path", "x.yaml"], "--frame-id"),
    ],
)
def test_bad_values_are_one_line_and_exit_2(
    tmp_path: Path, arguments: list[str], message: str
) -> None:
    Image.fromarray(np.full((20, 20), 255, dtype=np.uint8)).save(tmp_path / "plan.png")
    result = ccpp("plan", str(tmp_path / "plan.png"), *arguments, cwd=tmp_path)
    assert result.returncode == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr


def test_a_duplicate_yaml_key_is_one_line_and_exit_2(tmp_path: Path) -> None:
    write_pgm(tmp_path / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    path = write_map_yaml(tmp_path, "room.pgm")
    path.write_text(path.read_text() + "resolution: 0.2\n")  # resolution: 0.1 is on line 3
    result = ccpp("plan", str(path))
    assert result.returncode == 2
    assert result.stderr == (
        f"ccpp-tui: {path}:8:1: found a second 'resolution' key (the first is on line 3, column 1),"
        " expected each key once\n"
    )


def test_no_export_overwrites_the_map_or_its_image(tmp_path: Path) -> None:
    write_pgm(tmp_path / "room.pgm", np.full((20, 20), 254, dtype=np.uint8))
    yaml_path = write_map_yaml(tmp_path, "room.pgm", name="room.yaml")
    image, yaml_text = (tmp_path / "room.pgm").read_bytes(), yaml_path.read_text()
    for option, target in (("--ros-path", "room.yaml"), ("--png", "room.pgm"),
                           ("--csv", "./room.yaml"), ("--waypoints", "room.pgm")):  # fmt: skip
        result = ccpp("plan", "room.yaml", option, target, cwd=tmp_path)
        assert result.returncode == 2, option
        assert "expected a file other than the map read" in result.stderr
    assert (tmp_path / "room.pgm").read_bytes() == image and yaml_path.read_text() == yaml_text
    clash = ccpp("plan", "room.yaml", "--png", "out", "--waypoints", "out", cwd=tmp_path)
    assert clash.returncode == 2 and "one export a file" in clash.stderr


def test_every_map_command_takes_the_import_options() -> None:
    for command in ("plan", "firmware", "monitor", "simulate", "bench"):
        result = ccpp(command, "--help")
        for option in ("--cell-size", "--robot-radius", "--resolution", "--occupied-thresh",
                       "--free-thresh", "--unknown"):  # fmt: skip
            assert option in result.stdout, (command, option)
    assert "--robot-radius" in ccpp("--help").stdout


def test_firmware_and_simulate_on_an_imported_map(tmp_path: Path) -> None:
    write_pgm(tmp_path / "room.pgm", np.full((20, 40), 254, dtype=np.uint8))
    yaml_path = write_map_yaml(tmp_path, "room.pgm")
    result = ccpp("firmware", str(yaml_path), str(tmp_path / "out"), "--cell-size", "0.2")
    assert result.returncode == 0, result.stderr
    header = (tmp_path / "out" / "ccpp_follower" / "path.h").read_text()
    assert "#define CCPP_MAP_WIDTH 20U" in header and "#define CCPP_MAP_HEIGHT 10U" in header
    simulated = ccpp("simulate", str(yaml_path), "--cell-size", "0.2", "--stdout", "--rate", "0",
                     "--boot", "0")  # fmt: skip
    assert simulated.returncode == 0, simulated.stderr
    assert simulated.stdout.count("POS") == 200


def test_bench_takes_a_folder_of_ros_maps(tmp_path: Path) -> None:
    folder = ros_maps_dir()
    for name in ("depot.yaml", "depot.pgm", "lab_ipa_furnitures.png"):
        shutil.copy(folder / name, tmp_path)
    result = ccpp("bench", "--maps", str(tmp_path), "--resolution", "0.05", "--runs", "1",
                  "--json")  # fmt: skip
    assert result.returncode == 0, result.stderr
    names = sorted(row["name"] for row in json.loads(result.stdout)["maps"])
    assert names == ["depot", "lab_ipa_furnitures"]  # depot.pgm goes through its YAML


def _furnished_room(folder: Path) -> Path:
    """A room of 3 x 2 m with a table, not on cells' edges, at 0.05 m a pixel."""
    grey = np.full((44, 64), 254, dtype=np.uint8)
    grey[:2] = grey[-2:] = grey[:, :2] = grey[:, -2:] = 0  # the walls
    grey[17:25, 27:36] = 0
    write_pgm(folder / "room.pgm", grey)
    return write_map_yaml(folder, "room.pgm", resolution=0.05, origin=[1.0, -2.0, 0.3])


def test_plan_json_reports_the_floor_the_metric_path_sweeps(tmp_path: Path) -> None:
    room = _furnished_room(tmp_path)
    with_edges = json.loads(ccpp("plan", str(room), "--cell-size", "0.3", "--json").stdout)
    cells_only = json.loads(
        ccpp("plan", str(room), "--cell-size", "0.3", "--json", "--no-edges").stdout
    )
    assert with_edges["path"] == cells_only["path"]  # the cell plan is the same
    assert cells_only["edge_passes"] == 0 < with_edges["edge_passes"]
    assert cells_only["floor_covered"] < 0.9 < 0.97 < with_edges["floor_covered"] <= 1
    assert with_edges["metric_length"] > cells_only["metric_length"]


def test_edge_passes_are_in_the_metric_exports_and_not_in_the_cell_ones(tmp_path: Path) -> None:
    room = _furnished_room(tmp_path)
    outputs = ("--waypoints", "w.csv", "--ros-path", "p.yaml", "--geojson", "g.geojson")
    cells = ("--csv", "plan.csv", "--arduino-header", "path.h")
    for folder, extra in (("edges", ()), ("cells", ("--no-edges",))):
        (tmp_path / folder).mkdir()
        result = ccpp(
            "plan", str(room), "--cell-size", "0.3", *outputs, *cells, *extra,
            cwd=tmp_path / folder,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
    for name in ("plan.csv", "path.h"):
        assert (tmp_path / "edges" / name).read_bytes() == (tmp_path / "cells" / name).read_bytes()
    edges = list(csv.DictReader((tmp_path / "edges" / "w.csv").open()))
    cells_rows = list(csv.DictReader((tmp_path / "cells" / "w.csv").open()))
    kinds = {row["kind"] for row in edges}
    assert {"edge", "link"} <= kinds and not {"edge", "link"} & {r["kind"] for r in cells_rows}
    assert [row for row in edges if row["kind"] not in ("edge", "link")][: len(cells_rows)]
    message = yaml.safe_load((tmp_path / "edges" / "p.yaml").read_text())
    assert len(message["poses"]) == len(edges)
    geojson = json.loads((tmp_path / "edges" / "g.geojson").read_text())
    line = geojson["features"][0]
    assert len(line["geometry"]["coordinates"]) == len(edges) == line["properties"]["poses"]
    # Every pose's yaw is the heading of the move into it (the start faces the first move).
    xy = np.array([[float(row["x"]), float(row["y"])] for row in edges])
    yaw = np.array([float(row["yaw"]) for row in edges])
    steps = np.diff(xy, axis=0)
    length = np.hypot(*steps.T)
    moving = length > 1e-3
    heading = np.arctan2(steps[:, 1], steps[:, 0])
    turn = np.angle(np.exp(1j * (heading - yaw[1:])))
    # Within what the six decimals of the positions allow.
    assert np.all(np.abs(turn[moving]) < 2e-6 / length[moving] + 1e-6)


def test_a_text_map_has_no_floor_fields_and_no_edge_passes(tmp_path: Path) -> None:
    result = ccpp(
        "plan", str(MAPS_DIR / "room.txt"), "--json", "--waypoints", "w.csv", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert not {"floor_covered", "edge_passes", "metric_length", "frame"} & data.keys()
    kinds = {row["kind"] for row in csv.DictReader((tmp_path / "w.csv").open())}
    assert kinds <= {"start", "greedy", "backtrack"}


def test_the_picture_paints_the_swept_floor_and_the_edge_passes(tmp_path: Path) -> None:
    from ccpp_tui.export.picture import EDGE_PASS, MISSED, SWEPT

    room = _furnished_room(tmp_path)
    counts = {}
    for name, extra in (("edges.png", ()), ("cells.png", ("--no-edges",))):
        result = ccpp("plan", str(room), "--cell-size", "0.3", "--png", name, *extra, cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        with Image.open(tmp_path / name) as picture:
            pixels = np.asarray(picture.convert("RGB")).reshape(-1, 3)
        counts[name] = {
            colour: int(np.count_nonzero((pixels == colour).all(axis=1)))
            for colour in (EDGE_PASS, SWEPT, MISSED)
        }
    edges, cells = counts["edges.png"], counts["cells.png"]
    assert edges[EDGE_PASS] > cells[EDGE_PASS] + 100  # the passes, beyond the legend's swatch
    assert edges[SWEPT] > cells[SWEPT] and edges[MISSED] < cells[MISSED]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (("--grid-offset", "0.3,0.1"), "--grid-offset: found 0.3,0.1, expected offsets below"),
        (("--grid-offset", "0.1"), "expected auto or X,Y"),
        (("--grid-angle", "north"), "expected a number from -360 to 360"),
        (("--grid-angle", "nan"), "expected a number from -360 to 360"),
    ],
)
def test_bad_placement_options_are_one_line_and_exit_2(
    tmp_path: Path, options: tuple[str, ...], message: str
) -> None:
    result = ccpp("plan", str(_furnished_room(tmp_path)), "--cell-size", "0.3", *options)
    assert result.returncode == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_turned_grid_reports_its_angle_and_its_waypoints_turn_with_it(tmp_path: Path) -> None:
    room = _furnished_room(tmp_path)
    result = ccpp(
        "plan", str(room), "--cell-size", "0.3", "--grid-angle", "20", "--grid-offset", "0,0",
        "--json", "--waypoints", "w.csv", "--no-edges", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["frame"]["angle"] == pytest.approx(20.0)
    assert data["frame"]["origin"][2] == pytest.approx(0.3 + np.radians(20))  # the YAML's yaw too
    rows = list(csv.DictReader((tmp_path / "w.csv").open()))
    yaws = {round(float(row["yaw"]), 4) for row in rows[1:]}
    # Every cell move runs along one of the turned grid's four headings.
    headings = {round(float(np.angle(np.exp(1j * (0.3 + np.radians(20) + k * np.pi / 2)))), 4)
                for k in range(4)}  # fmt: skip
    assert yaws <= headings
