"""The waypoint CSV, the nav_msgs/Path YAML and the GeoJSON, read back as their users read them."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest
import yaml

from ccpp_tui.export import metres as metric
from ccpp_tui.export.metres import (
    format_geojson,
    format_ros_path,
    format_waypoints_csv,
    frame_of,
    outline,
    write_ros_path,
)
from ccpp_tui.maps.grid import Grid, MapFrame
from ccpp_tui.planner.ccost import plan_coverage

# The paper's Figure 11 map: 5 x 5 with an L of obstacles.
FIG11 = Grid.from_rows(["S....", ".##..", ".#...", ".....", "....."][::-1])
TURNED = MapFrame(2.0, -1.0, math.pi / 2, 0.5)


def fig11_plan():  # type: ignore[no-untyped-def]
    return plan_coverage(FIG11, FIG11.effective_start)


def test_waypoints_csv_has_a_pose_per_cell_in_metres() -> None:
    plan = fig11_plan()
    rows = list(csv.reader(io.StringIO(format_waypoints_csv(plan, frame_of(FIG11, 0.25)))))
    assert rows[0] == ["x", "y", "yaw", "kind"]
    assert len(rows) == 1 + len(plan.path)
    for (x, y, yaw, kind), cell, move in zip(rows[1:], plan.path, plan.kinds, strict=True):
        assert (float(x), float(y)) == pytest.approx(
            ((cell[0] + 0.5) * 0.25, (cell[1] + 0.5) * 0.25)
        )
        assert kind == move.value
        assert -math.pi < float(yaw) <= round(math.pi, 6)  # (-pi, pi], to 6 places
    first_move = np.subtract(plan.path[1], plan.path[0])
    assert float(rows[1][2]) == pytest.approx(math.atan2(first_move[1], first_move[0]), abs=1e-6)


def test_waypoints_follow_a_turned_frame() -> None:
    grid = Grid.from_rows(["S.."])
    plan = plan_coverage(grid, (0, 0))
    rows = list(csv.reader(io.StringIO(format_waypoints_csv(plan, TURNED))))[1:]
    # Cell x runs along the map's +y: centres at (2 - 0.25, -1 + 0.25 + 0.5 i), yaw pi / 2.
    assert [float(v) for row in rows for v in row[:3]] == pytest.approx(
        [1.75, -0.75, math.pi / 2, 1.75, -0.25, math.pi / 2, 1.75, 0.25, math.pi / 2],
        abs=1e-6,
    )


def test_ros_path_is_a_nav_msgs_path_message() -> None:
    plan = fig11_plan()
    text = format_ros_path(plan, TURNED, frame_id="odom")
    message = yaml.safe_load(text)
    # The fields of nav_msgs/msg/Path and geometry_msgs/msg/PoseStamped, and nothing else:
    # `ros2 topic pub` refuses unknown fields.
    assert set(message) == {"header", "poses"}
    assert message["header"] == {"frame_id": "odom", "stamp": {"sec": 0, "nanosec": 0}}
    assert len(message["poses"]) == len(plan.path)
    csv_rows = list(csv.reader(io.StringIO(format_waypoints_csv(plan, TURNED))))[1:]
    for stamped, row in zip(message["poses"], csv_rows, strict=True):
        assert set(stamped) == {"header", "pose"}
        assert stamped["header"] == message["header"]
        assert set(stamped["pose"]) == {"position", "orientation"}
        position, orientation = stamped["pose"]["position"], stamped["pose"]["orientation"]
        assert set(position) == {"x", "y", "z"} and set(orientation) == {"x", "y", "z", "w"}
        # float64 fields are floats, never ints or strings.
        assert all(type(v) is float for v in [*position.values(), *orientation.values()])
        assert (position["x"], position["y"], position["z"]) == pytest.approx(
            (float(row[0]), float(row[1]), 0.0)
        )
        assert math.hypot(*orientation.values()) == pytest.approx(1.0, abs=1e-6)
        assert orientation["x"] == orientation["y"] == 0.0
        yaw = 2 * math.atan2(orientation["z"], orientation["w"])
        assert math.cos(yaw) == pytest.approx(math.cos(float(row[2])), abs=1e-5)
        assert math.sin(yaw) == pytest.approx(math.sin(float(row[2])), abs=1e-5)


def test_ros_path_frame_id_is_checked() -> None:
    with pytest.raises(ValueError, match="frame id"):
        format_ros_path(fig11_plan(), TURNED, frame_id="my map")


def test_ros_path_write_reports_its_size(tmp_path) -> None:  # type: ignore[no-untyped-def]
    target = tmp_path / "plan.yaml"
    size = write_ros_path(fig11_plan(), TURNED, target)
    assert size == target.stat().st_size
    assert yaml.safe_load(target.read_text())["poses"]


def polygon_area(rings: list[list[list[float]]]) -> float:
    total = 0.0
    for ring in rings:
        x, y = np.asarray(ring).T
        total += float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1])) / 2
    return total


def test_geojson_holds_the_path_and_the_covered_outline() -> None:
    plan = fig11_plan()
    data = json.loads(format_geojson(plan, TURNED))
    assert data["type"] == "FeatureCollection"
    assert "not WGS84" in data["ccpp_frame"]["note"]
    assert data["ccpp_frame"]["origin"] == [2.0, -1.0, math.pi / 2]
    path, covered = data["features"]
    assert path["geometry"]["type"] == "LineString"
    assert len(path["geometry"]["coordinates"]) == len(plan.path)
    assert covered["geometry"]["type"] == "MultiPolygon"
    polygons = covered["geometry"]["coordinates"]
    area = sum(polygon_area(polygon) for polygon in polygons)
    assert area == pytest.approx(len(set(plan.path)) * 0.25)
    for polygon in polygons:
        assert all(ring[0] == ring[-1] for ring in polygon)


def test_outline_rings_holes_and_corner_touching_cells() -> None:
    frame_mask = np.ones((3, 3), dtype=bool)
    frame_mask[1, 1] = False
    (polygon,) = outline(frame_mask)
    outer, hole = polygon
    assert len(outer) == 5 and len(hole) == 5  # two squares, closed
    # counter-clockwise outside (area +9), clockwise hole (area -1)
    assert polygon_area([outer.tolist()]) == 9 and polygon_area([hole.tolist()]) == -1
    diagonal = np.array([[1, 0], [0, 1]], dtype=bool)
    assert len(outline(diagonal)) == 2
    checkerboard = np.indices((4, 4)).sum(axis=0) % 2 == 0
    assert len(outline(checkerboard)) == 8
    # An island inside a hole inside a block: two polygons, the outer with one hole.
    nested = np.ones((5, 5), dtype=bool)
    nested[1:4, 1:4] = False
    nested[2, 2] = True
    polygons = outline(nested)
    assert sorted(len(p) for p in polygons) == [1, 2]


def test_pieces_of_any_size_make_the_same_files(monkeypatch: pytest.MonkeyPatch) -> None:
    plan = fig11_plan()
    whole = (
        format_waypoints_csv(plan, TURNED),
        format_ros_path(plan, TURNED),
        format_geojson(plan, TURNED),
    )
    for block in (1, 2, 7):
        monkeypatch.setattr(metric, "BLOCK", block)
        assert format_waypoints_csv(plan, TURNED) == whole[0]
        assert format_ros_path(plan, TURNED) == whole[1]
        assert format_geojson(plan, TURNED) == whole[2]
    assert json.loads(whole[2])["features"][0]["properties"]["poses"] == len(plan.path)


def test_a_one_cell_path() -> None:
    plan = plan_coverage(Grid.from_rows(["S"]), (0, 0))
    rows = list(csv.reader(io.StringIO(format_waypoints_csv(plan, TURNED))))
    assert rows[1][2] == f"{math.pi / 2:.6f}"  # the frame's own heading: grid east
    assert len(yaml.safe_load(format_ros_path(plan, TURNED))["poses"]) == 1
    line = json.loads(format_geojson(plan, TURNED))["features"][0]["geometry"]["coordinates"]
    assert len(line) == 2 and line[0] == line[1]
