"""The path in metres, in the map's own frame: waypoint CSV, a ROS ``nav_msgs/Path``, GeoJSON.

Every pose is a cell centre of the path, one per move (straight runs are not
thinned: controllers such as Nav2's abort on sparse paths), in the grid's
:class:`~ccpp_tui.grid.MapFrame`; a grid without one (a text map) is taken
at the origin with the robot model's cell size.  A pose's yaw is the heading
of the move into its cell, and the start pose faces the first move.

The formats are documented in ``docs/maps.md`` ("Export formats").
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ccpp_tui.files import write_atomic
from ccpp_tui.grid import Grid, MapFrame
from ccpp_tui.planner import Plan

#: The waypoint CSV's header row.
WAYPOINT_HEADER = "x,y,yaw,kind"
DEFAULT_FRAME_ID = "map"
#: Decimals written for metres and radians: micrometres and microradians.
DECIMALS = 6


def frame_of(grid: Grid, cell_size: float) -> MapFrame:
    """The grid's metric frame, or one at the origin with ``cell_size`` cells for a text map."""
    return grid.frame if grid.frame is not None else MapFrame(0.0, 0.0, 0.0, cell_size)


#: Grid steps (dx, dy) by heading code: east, north, west, south.
_STEPS = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])


def heading_codes(plan: Plan) -> np.ndarray:
    """Each pose's heading as a code into :data:`_STEPS`: the move into it, the first move for
    the start (east for a path of one cell)."""
    steps = np.diff(plan.xy, axis=0)
    if len(steps) == 0:
        return np.zeros(1, dtype=np.intp)
    steps = np.concatenate((steps[:1], steps))
    # (dx, dy) -> 0..3 for E, N, W, S: dx + 1 is 2, 1, 0, 1 and dy tells N from S.
    return np.where(steps[:, 0] != 0, 1 - steps[:, 0], 2 - steps[:, 1]).astype(np.intp)


def poses(plan: Plan, frame: MapFrame) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 2)`` map-frame positions of the path's cell centres and their ``(n,)`` yaws."""
    return frame.centres(plan.xy), frame.headings(_STEPS)[heading_codes(plan)]


def _rounded(values: np.ndarray) -> list[float]:
    """``values`` rounded to :data:`DECIMALS` places as Python floats, ``-0.0`` made ``0.0``."""
    rounded: list[float] = (np.round(values, DECIMALS) + 0.0).tolist()
    return rounded


#: Fixed-point, never an exponent (PyYAML reads ``1e-06`` as a string).
_NUMBER = f"{{:.{DECIMALS}f}}"
_KIND_NAMES = np.array(["start", "greedy", "backtrack", "backtrack"], dtype=object)


def format_waypoints_csv(plan: Plan, frame: MapFrame) -> str:
    """One row per pose: ``x,y,yaw,kind`` (metres, radians in (-pi, pi], the move kind).

    Formatted with one ``str.format`` per row over precomputed columns, which
    keeps a 16-million-pose path to about a microsecond a row.
    """
    xy, yaw = poses(plan, frame)
    kinds = _KIND_NAMES[np.frombuffer(plan.codes, dtype=np.uint8)].tolist()
    row = ",".join([_NUMBER] * 3) + ",{}"
    lines = map(row.format, _rounded(xy[:, 0]), _rounded(xy[:, 1]), _rounded(yaw), kinds)
    return WAYPOINT_HEADER + "\n" + "\n".join(lines) + "\n"


def check_frame_id(frame_id: str) -> str:
    """A ROS frame id: not empty, printable, no spaces; raises ``ValueError``."""
    if not frame_id or not frame_id.isprintable() or any(ch.isspace() for ch in frame_id):
        raise ValueError(f"expected a frame id without spaces, got {frame_id!r}")
    return frame_id


#: The longest single argument Linux passes to a program (MAX_ARG_STRLEN): a
#: ``--ros-path`` file longer than this cannot go through ``"$(cat FILE)"``.
ARGUMENT_LIMIT = 128 * 1024


def format_ros_path(plan: Plan, frame: MapFrame, frame_id: str = DEFAULT_FRAME_ID) -> str:
    """A ``nav_msgs/msg/Path`` as YAML, as ``ros2 topic pub /plan nav_msgs/msg/Path`` takes it.

    The stamps are zero ("the latest transform" to tf); each pose's
    orientation is the quaternion of its yaw about z.  One pose a line in
    flow style; the header and the few distinct orientations are written
    once as YAML anchors and repeated as aliases, which YAML readers
    (ros2cli's PyYAML among them) expand, so the file stays about half as long.
    """
    name = json.dumps(check_frame_id(frame_id))  # a JSON string is a YAML string
    xy = frame.centres(plan.xy)
    head = f"header: &h {{frame_id: {name}, stamp: {{sec: 0, nanosec: 0}}}}\nposes:"
    if len(xy) == 0:
        return head + " []\n"
    codes = heading_codes(plan)
    yaw = frame.headings(_STEPS)
    z, w = _rounded(np.sin(yaw / 2)), _rounded(np.cos(yaw / 2))
    # Each heading's quaternion is written out (as an anchor) where it first occurs.
    orientation = np.array([f"*q{k}" for k in range(4)], dtype=object)[codes]
    for k in range(4):
        first = np.flatnonzero(codes == k)[:1]
        orientation[first] = (
            f"&q{k} {{x: 0.0, y: 0.0, z: {_NUMBER.format(z[k])}, w: {_NUMBER.format(w[k])}}}"
        )
    pose = (
        f"- {{{{header: *h, pose: {{{{position: {{{{x: {_NUMBER}, y: {_NUMBER}, z: 0.0}}}},"
        " orientation: {}}}}}"
    )
    lines = map(pose.format, _rounded(xy[:, 0]), _rounded(xy[:, 1]), orientation.tolist())
    return head + "\n" + "\n".join(lines) + "\n"


def format_geojson(plan: Plan, frame: MapFrame, frame_id: str = DEFAULT_FRAME_ID) -> str:
    """The path as a LineString and the covered cells' outline as a MultiPolygon, in metres.

    Coordinates are ``[x, y]`` in the map frame, *not* WGS84 longitude and
    latitude as RFC 7946 expects; the collection says so in its
    ``ccpp_frame`` member.  Outer rings run counter-clockwise, holes
    clockwise (the right-hand rule).
    """
    xy, _ = poses(plan, frame)
    covered = np.zeros((plan.height, plan.width), dtype=bool)
    covered[plan.xy[:, 1], plan.xy[:, 0]] = True
    polygons = [
        [_ring_coordinates(ring, frame) for ring in polygon] for polygon in outline(covered)
    ]
    if len(xy) == 1:
        xy = np.concatenate((xy, xy))  # a LineString needs two positions; the robot stands still
    collection = {
        "type": "FeatureCollection",
        "ccpp_frame": {
            "frame_id": check_frame_id(frame_id),
            "units": "metres",
            "note": "map-frame x, y; not WGS84 longitude, latitude",
            **frame.to_json(),
        },
        "features": [
            {
                "type": "Feature",
                "properties": {"name": "path", "poses": len(xy), "moves": plan.stats.moves},
                "geometry": {"type": "LineString", "coordinates": _PLACEHOLDER},
            },
            {
                "type": "Feature",
                "properties": {"name": "covered", "cells": int(np.count_nonzero(covered))},
                "geometry": {"type": "MultiPolygon", "coordinates": polygons},
            },
        ],
    }
    text = json.dumps(collection, separators=(",", ":"))
    # The path's positions are formatted in one pass rather than built as lists for json.
    line = "[" + ",".join(map(_POSITION.format, _rounded(xy[:, 0]), _rounded(xy[:, 1]))) + "]"
    return text.replace(json.dumps(_PLACEHOLDER), line, 1) + "\n"


#: Stands for the path's positions in the JSON text; a frame id cannot hold a NUL.
_PLACEHOLDER = "\0path\0"
_POSITION = f"[{_NUMBER},{_NUMBER}]"


def _ring_coordinates(ring: np.ndarray, frame: MapFrame) -> list[list[float]]:
    points = frame.points(ring)
    return [list(pair) for pair in zip(_rounded(points[:, 0]), _rounded(points[:, 1]), strict=True)]


def outline(mask: np.ndarray) -> list[list[np.ndarray]]:
    """The outline of the set cells of a ``(height, width)`` mask (row 0 at the bottom).

    A list of polygons, each a list of closed rings of ``(x, y)`` grid
    corners: the outer ring counter-clockwise first, then its holes
    clockwise.  Cells that touch only at a corner belong to separate
    polygons.  O(cells) with numpy, plus a Python walk over the boundary.
    """
    rings = _boundary_rings(mask)
    outers: list[np.ndarray] = []
    holes: list[np.ndarray] = []
    for ring in rings:
        (outers if _signed_area(ring) > 0 else holes).append(ring)
    polygons: list[list[np.ndarray]] = [[ring] for ring in outers]
    areas = [_signed_area(ring) for ring in outers]
    for hole in holes:
        # The set cell on the left of the hole's first edge lies in the polygon that holds the
        # hole: the smallest outer ring around that cell's centre.
        (x0, y0), (x1, y1) = hole[0], hole[1]
        dx, dy = np.sign(x1 - x0), np.sign(y1 - y0)  # the first edge's unit direction
        inside = (x0 + dx * 0.5 - dy * 0.5, y0 + dy * 0.5 + dx * 0.5)
        owner = min(
            (i for i, ring in enumerate(outers) if _contains(ring, inside)),
            key=lambda i: areas[i],
        )
        polygons[owner].append(hole)
    return polygons


# Outgoing boundary edges by direction: east, north, west, south.
_DIRECTIONS = ((1, 0), (0, 1), (-1, 0), (0, -1))


def _boundary_rings(mask: np.ndarray) -> list[np.ndarray]:
    """Closed rings of unit edges with the set cells on their left, collinear corners dropped."""
    height, width = mask.shape
    padded = np.zeros((height + 2, width + 2), dtype=bool)
    padded[1:-1, 1:-1] = mask
    inner = padded[1:-1, 1:-1]
    # Each edge starts at a corner: bottom edges run east from (x, y), right edges north from
    # (x + 1, y), top edges west from (x + 1, y + 1), left edges south from (x, y + 1).
    starts = {
        0: np.nonzero(inner & ~padded[:-2, 1:-1]),
        1: np.nonzero(inner & ~padded[1:-1, 2:]),
        2: np.nonzero(inner & ~padded[2:, 1:-1]),
        3: np.nonzero(inner & ~padded[1:-1, :-2]),
    }
    corner_offset = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)}
    outgoing: dict[tuple[int, int], list[int]] = {}
    for direction, (ys, xs) in starts.items():
        ox, oy = corner_offset[direction]
        for x, y in zip((xs + ox).tolist(), (ys + oy).tolist(), strict=True):
            outgoing.setdefault((x, y), []).append(direction)
    rings = []
    while outgoing:
        start = next(iter(outgoing))
        first = outgoing[start][0]
        corner, heading = start, -1
        ring = []
        while True:
            choices = outgoing.get(corner, [])
            if heading < 0:
                direction = first
            else:
                # At a corner two set cells share diagonally, turn left, so that each cell's
                # outline stays its own; back at the start, the first edge closes the ring.
                options = [*choices, first] if corner == start else choices
                direction = next(
                    d for d in ((heading + 1) % 4, heading, (heading + 3) % 4) if d in options
                )
                if corner == start and direction == first:
                    break
            choices.remove(direction)
            if not choices:
                del outgoing[corner]
            if direction != heading:
                ring.append(corner)
            heading = direction
            dx, dy = _DIRECTIONS[direction]
            corner = (corner[0] + dx, corner[1] + dy)
        ring.append(ring[0])
        rings.append(np.asarray(ring, dtype=np.float64))
    return rings


def _signed_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1])) / 2


def _contains(ring: np.ndarray, point: tuple[float, float]) -> bool:
    """Even-odd ray cast from ``point`` (never on a grid line: it is a cell centre)."""
    px, py = point
    x0, y0, x1, y1 = ring[:-1, 0], ring[:-1, 1], ring[1:, 0], ring[1:, 1]
    crosses = (y0 > py) != (y1 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
    return bool(np.count_nonzero(crosses & (at > px)) % 2)


def write_waypoints_csv(plan: Plan, frame: MapFrame, path: str | os.PathLike[str]) -> None:
    write_atomic(Path(path), format_waypoints_csv(plan, frame).encode("ascii"))


def write_ros_path(
    plan: Plan, frame: MapFrame, path: str | os.PathLike[str], frame_id: str = DEFAULT_FRAME_ID
) -> int:
    """Write :func:`format_ros_path` atomically; returns the file's size in bytes."""
    data = format_ros_path(plan, frame, frame_id).encode("utf-8")
    write_atomic(Path(path), data)
    return len(data)


def write_geojson(
    plan: Plan, frame: MapFrame, path: str | os.PathLike[str], frame_id: str = DEFAULT_FRAME_ID
) -> None:
    write_atomic(Path(path), format_geojson(plan, frame, frame_id).encode("utf-8"))
