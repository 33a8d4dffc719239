"""The path in metres, in the map's own frame: waypoint CSV, a ROS ``nav_msgs/Path``, GeoJSON.

Every pose is a cell centre of the path, one per move (straight runs are not
thinned: controllers such as Nav2's abort on sparse paths), in the grid's
:class:`~ccpp_tui.maps.grid.MapFrame`; a grid without one (a text map) is taken
at the origin with the robot model's cell size.  A pose's yaw is the heading
of the move into its cell, and the start pose faces the first move.  The
edge passes of an imported map (:mod:`ccpp_tui.floor.edges`), given as
``excursions``, are spliced in where they leave the path: their poses are
``link`` (to and from a pass) and ``edge`` (along it), at most a cell apart.

The formats are documented in ``docs/occupancy.md`` ("Export formats").  Each
is made in pieces of :data:`BLOCK` poses and written as they come, so a path
of millions of poses never sits in memory as one text.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from ccpp_tui.files import write_atomic
from ccpp_tui.fleet.plan import FleetPlan
from ccpp_tui.floor.route import EXCURSION_KINDS, CellPiece, Excursion, Route, excursion_yaws
from ccpp_tui.maps.grid import Grid, MapFrame
from ccpp_tui.planner import Plan

Excursions = Sequence[Excursion]

#: The waypoint CSV's header row.
WAYPOINT_HEADER = "x,y,yaw,kind"
DEFAULT_FRAME_ID = "map"
#: Decimals written for metres and radians: micrometres and microradians.
DECIMALS = 6


def frame_of(grid: Grid, cell_size: float) -> MapFrame:
    """The grid's metric frame, or one at the origin with ``cell_size`` cells for a text map."""
    return grid.frame if grid.frame is not None else MapFrame(0.0, 0.0, 0.0, cell_size)


def route_of(plan: Plan, grid: Grid, cell_size: float, edges: bool = True) -> Route:
    """The plan's metric path: with edge passes (unless ``edges`` is false) for a grid imported
    from an occupancy image and not edited since; its cells alone for any other."""
    from ccpp_tui.floor.edges import with_edge_passes

    frame = frame_of(grid, cell_size)
    floor = frame.floor
    cells = None if floor is None else floor.cells
    if edges and floor is not None and cells is not None and np.array_equal(cells, ~grid.blocked):
        return with_edge_passes(plan, frame, floor)
    return Route(plan, frame)


#: Grid steps (dx, dy) by heading code: east, north, west, south.
_STEPS = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])


#: Poses formatted at a time: the text of a 16-million-pose path is written in pieces of a
#: few MB, never held whole.
BLOCK = 1 << 16


def heading_codes(xy: np.ndarray, start: int = 0, stop: int | None = None) -> np.ndarray:
    """The headings of poses ``start..stop-1`` of path ``xy`` as codes into :data:`_STEPS`.

    A pose faces the move into it; the start faces the first move (east for a
    path of one cell).  Raises ``ValueError`` for a step that is not one cell.
    """
    stop = len(xy) if stop is None else stop
    steps = np.diff(xy[max(start - 1, 0) : max(stop, 2)], axis=0)
    if len(steps) == 0:
        return np.zeros(stop - start, dtype=np.intp)
    if start == 0:
        steps = np.concatenate((steps[:1], steps))
    steps = steps[: stop - start]
    jumps = np.flatnonzero(np.abs(steps).sum(axis=1) != 1)
    if len(jumps):  # every planner moves one cell at a time; say so if one ever does not
        raise ValueError(f"path step {start + int(jumps[0])} is not one cell N, S, E or W")
    # (dx, dy) -> 0..3 for E, N, W, S: 1 - dx is 0 or 2 for E, W; 2 - dy is 1 or 3 for N, S.
    return np.where(steps[:, 0] != 0, 1 - steps[:, 0], 2 - steps[:, 1]).astype(np.intp)


def poses(plan: Plan, frame: MapFrame) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 2)`` map-frame positions of the path's cell centres and their ``(n,)`` yaws."""
    return frame.centres(plan.xy), frame.headings(_STEPS)[heading_codes(plan.xy)]


def _rounded(values: np.ndarray) -> list[float]:
    """``values`` rounded to :data:`DECIMALS` places as Python floats, ``-0.0`` made ``0.0``."""
    rounded: list[float] = (np.round(values, DECIMALS) + 0.0).tolist()
    return rounded


#: Fixed-point, never an exponent (PyYAML reads ``1e-06`` as a string).
_NUMBER = f"{{:.{DECIMALS}f}}"
_KIND_NAMES = np.array(["start", "greedy", "backtrack", "backtrack"], dtype=object)


def pose_blocks(
    plan: Plan, frame: MapFrame, excursions: Excursions = ()
) -> Iterator[tuple[np.ndarray, np.ndarray, list[str], np.ndarray | None]]:
    """The route's poses in blocks of at most :data:`BLOCK`: ``(xy, yaw, kinds, codes)``.

    ``xy`` map-frame metres, ``yaw`` radians, ``kinds`` the kind names;
    ``codes`` are the heading codes into :data:`_STEPS` for a block of cells,
    ``None`` for a block of an excursion (whose yaws are any angle).
    """
    yaws = frame.headings(_STEPS)
    kinds = np.frombuffer(plan.codes, dtype=np.uint8)
    route = Route(plan, frame, list(excursions))
    excursion_names = np.array(EXCURSION_KINDS, dtype=object)
    for piece in route.pieces():
        if isinstance(piece, CellPiece):
            for start in range(piece.start, piece.stop, BLOCK):
                stop = min(piece.stop, start + BLOCK)
                codes = heading_codes(plan.xy, start, stop)
                names = _KIND_NAMES[kinds[start:stop]].tolist()
                yield frame.centres(plan.xy[start:stop]), yaws[codes], names, codes
        else:
            yaw = excursion_yaws(piece, route.cell_centre(piece.after))
            names = excursion_names[piece.kinds].tolist()
            if piece.rejoin is not None:
                # Its last pose is the centre of the cell it rejoins the path on: that cell's
                # pose, named by the plan's move onto it (a pass driven between two cells
                # ends on a new, greedy cell).
                names[-1] = _KIND_NAMES[kinds[piece.rejoin]]
            yield piece.xy, yaw, names, None


def iter_waypoints_csv(plan: Plan, frame: MapFrame, excursions: Excursions = ()) -> Iterator[str]:
    """The waypoint CSV in pieces: one row per pose, ``x,y,yaw,kind``.

    Metres, radians in (-pi, pi], the move kind.  Each piece is formatted
    with one ``str.format`` per row over columns numpy made, about two
    microseconds a row.
    """
    yield WAYPOINT_HEADER + "\n"
    row = ",".join([_NUMBER] * 3) + ",{}"
    for xy, yaw, names, _codes in pose_blocks(plan, frame, excursions):
        rows = map(row.format, _rounded(xy[:, 0]), _rounded(xy[:, 1]), _rounded(yaw), names)
        yield "\n".join(rows) + "\n"


def format_waypoints_csv(plan: Plan, frame: MapFrame, excursions: Excursions = ()) -> str:
    """:func:`iter_waypoints_csv` as one string."""
    return "".join(iter_waypoints_csv(plan, frame, excursions))


def check_frame_id(frame_id: str) -> str:
    """A ROS frame id: not empty, printable, no spaces; raises ``ValueError``."""
    if not frame_id or not frame_id.isprintable() or any(ch.isspace() for ch in frame_id):
        raise ValueError(f"expected a frame id without spaces, got {frame_id!r}")
    return frame_id


#: The longest single argument Linux passes to a program (MAX_ARG_STRLEN): a
#: ``--ros-path`` file longer than this cannot go through ``"$(cat FILE)"``.
ARGUMENT_LIMIT = 128 * 1024


def iter_ros_path(
    plan: Plan,
    frame: MapFrame,
    frame_id: str = DEFAULT_FRAME_ID,
    excursions: Excursions = (),
) -> Iterator[str]:
    """A ``nav_msgs/msg/Path`` as YAML, in pieces, as ``ros2 topic pub`` takes it.

    The stamps are zero ("the latest transform" to tf); each pose's
    orientation is the quaternion of its yaw about z.  One pose a line in
    flow style; the header and the four orientations of the cell moves are
    written once as YAML anchors and repeated as aliases, which YAML readers
    (ros2cli's PyYAML among them) expand, so the file stays about half as
    long.  An edge pass's poses, of any heading, spell their own.
    """
    name = json.dumps(check_frame_id(frame_id))  # a JSON string is a YAML string
    yield f"header: &h {{frame_id: {name}, stamp: {{sec: 0, nanosec: 0}}}}\nposes:"
    if len(plan.xy) == 0:
        yield " []\n"
        return
    yield "\n"
    yaw = frame.headings(_STEPS)
    z, w = _rounded(np.sin(yaw / 2)), _rounded(np.cos(yaw / 2))
    aliases = np.array([f"*q{k}" for k in range(4)], dtype=object)
    pose = (
        f"- {{{{header: *h, pose: {{{{position: {{{{x: {_NUMBER}, y: {_NUMBER}, z: 0.0}}}},"
        " orientation: {}}}}}"
    )
    quaternion = f"{{{{x: 0.0, y: 0.0, z: {_NUMBER}, w: {_NUMBER}}}}}"
    anchored: set[int] = set()
    for xy, yaws, _names, codes in pose_blocks(plan, frame, excursions):
        if codes is None:
            orientation = np.array(
                list(
                    map(quaternion.format, _rounded(np.sin(yaws / 2)), _rounded(np.cos(yaws / 2)))
                ),
                dtype=object,
            )
        else:
            orientation = aliases[codes]
            for k in set(range(4)) - anchored:
                # Each heading's quaternion is written out, as an anchor, where it first occurs.
                first = np.flatnonzero(codes == k)[:1]
                if len(first):
                    anchored.add(k)
                    orientation[first] = f"&q{k} " + quaternion.format(z[k], w[k])
        lines = map(pose.format, _rounded(xy[:, 0]), _rounded(xy[:, 1]), orientation.tolist())
        yield "\n".join(lines) + "\n"


def format_ros_path(
    plan: Plan, frame: MapFrame, frame_id: str = DEFAULT_FRAME_ID, excursions: Excursions = ()
) -> str:
    """:func:`iter_ros_path` as one string."""
    return "".join(iter_ros_path(plan, frame, frame_id, excursions))


def iter_geojson(
    plan: Plan,
    frame: MapFrame,
    frame_id: str = DEFAULT_FRAME_ID,
    excursions: Excursions = (),
) -> Iterator[str]:
    """The path as a LineString and the covered cells' outline as a MultiPolygon, in pieces.

    Coordinates are ``[x, y]`` metres in the map frame, *not* WGS84 longitude
    and latitude as RFC 7946 expects; the collection says so in its
    ``ccpp_frame`` member.  Outer rings run counter-clockwise, holes
    clockwise (the right-hand rule).
    """
    covered = np.zeros((plan.height, plan.width), dtype=bool)
    covered[plan.xy[:, 1], plan.xy[:, 0]] = True
    polygons = [
        [_ring_coordinates(ring, frame) for ring in polygon] for polygon in outline(covered)
    ]
    # A LineString needs two positions: a robot that stands still gives its cell twice.
    poses = Route(plan, frame, list(excursions)).poses
    doubled = poses == 1
    collection = _collection(frame, frame_id)
    collection["features"] = [
        {
            "type": "Feature",
            "properties": {
                "name": "path",
                "poses": 2 if doubled else poses,
                "moves": plan.stats.moves,
                "edge_passes": len(excursions),
            },
            "geometry": {"type": "LineString", "coordinates": _PLACEHOLDER % 0},
        },
        {
            "type": "Feature",
            "properties": {"name": "covered", "cells": int(np.count_nonzero(covered))},
            "geometry": {"type": "MultiPolygon", "coordinates": polygons},
        },
    ]
    before, after = json.dumps(collection, separators=(",", ":")).split(
        json.dumps(_PLACEHOLDER % 0), 1
    )
    # The path's positions are formatted block by block rather than built as lists for json.
    yield before + "["
    separator = ""
    for xy, _yaw, _names, _codes in pose_blocks(plan, frame, excursions):
        if doubled:
            xy = np.concatenate((xy, xy))
        yield separator + ",".join(map(_POSITION.format, _rounded(xy[:, 0]), _rounded(xy[:, 1])))
        separator = ","
    yield "]" + after + "\n"


def _collection(frame: MapFrame, frame_id: str) -> dict[str, object]:
    """A FeatureCollection's head: the frame its coordinates are in, and no features yet."""
    return {
        "type": "FeatureCollection",
        "ccpp_frame": {
            "frame_id": check_frame_id(frame_id),
            "units": "metres",
            "note": "map-frame x, y; not WGS84 longitude, latitude",
            **frame.to_json(),
        },
    }


def iter_fleet_geojson(
    fleet: FleetPlan, frame: MapFrame, frame_id: str = DEFAULT_FRAME_ID
) -> Iterator[str]:
    """:func:`iter_geojson` for a fleet: each robot's path (its cells), then its territory.

    Every feature's properties name its ``robot`` (from 1); a path's also
    give its drive time with the waits.  Edge passes are a single robot's:
    a fleet's paths are its cells.
    """
    features: list[dict[str, object]] = []
    for number, robot in enumerate(fleet.robots):
        plan = robot.plan
        mask = fleet.territories == robot.number
        polygons = [
            [_ring_coordinates(ring, frame) for ring in polygon] for polygon in outline(mask)
        ]
        path = {
            "name": "path",
            "robot": robot.number,
            "poses": max(len(plan.xy), 2),
            "moves": plan.stats.moves,
            "drive_seconds": robot.drive_seconds,
        }
        area = {"name": "territory", "robot": robot.number, "cells": robot.territory_cells}
        features.append(
            {
                "type": "Feature",
                "properties": path,
                "geometry": {"type": "LineString", "coordinates": _PLACEHOLDER % number},
            }
        )
        features.append(
            {
                "type": "Feature",
                "properties": area,
                "geometry": {"type": "MultiPolygon", "coordinates": polygons},
            }
        )
    collection = _collection(frame, frame_id)
    collection["features"] = features
    text = json.dumps(collection, separators=(",", ":"))
    for number, robot in enumerate(fleet.robots):
        xy = robot.plan.xy
        before, text = text.split(json.dumps(_PLACEHOLDER % number), 1)
        # A LineString needs two positions: a robot that stands still gives its cell twice.
        cells = xy if len(xy) > 1 else np.concatenate((xy, xy))
        # The path's positions are formatted block by block rather than built as lists for json.
        yield before + "["
        for start in range(0, len(cells), BLOCK):
            centres = frame.centres(cells[start : start + BLOCK])
            positions = ",".join(
                map(_POSITION.format, _rounded(centres[:, 0]), _rounded(centres[:, 1]))
            )
            yield ("," if start else "") + positions
        yield "]"
    yield text + "\n"


def write_fleet_geojson(
    fleet: FleetPlan,
    frame: MapFrame,
    path: str | os.PathLike[str],
    frame_id: str = DEFAULT_FRAME_ID,
) -> None:
    """Write :func:`iter_fleet_geojson` atomically, a piece at a time."""
    write_atomic(
        Path(path), (piece.encode("utf-8") for piece in iter_fleet_geojson(fleet, frame, frame_id))
    )


def format_geojson(
    plan: Plan, frame: MapFrame, frame_id: str = DEFAULT_FRAME_ID, excursions: Excursions = ()
) -> str:
    """:func:`iter_geojson` as one string."""
    return "".join(iter_geojson(plan, frame, frame_id, excursions))


#: Stands for path number N's positions in the JSON text; a frame id cannot hold a NUL.
_PLACEHOLDER = "\0path %d\0"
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


def write_waypoints_csv(
    plan: Plan, frame: MapFrame, path: str | os.PathLike[str], excursions: Excursions = ()
) -> None:
    """Write :func:`iter_waypoints_csv` atomically, a piece at a time."""
    pieces = iter_waypoints_csv(plan, frame, excursions)
    write_atomic(Path(path), (piece.encode("ascii") for piece in pieces))


def write_ros_path(
    plan: Plan,
    frame: MapFrame,
    path: str | os.PathLike[str],
    frame_id: str = DEFAULT_FRAME_ID,
    excursions: Excursions = (),
) -> int:
    """Write :func:`iter_ros_path` atomically; returns the file's size in bytes."""
    size = 0

    def pieces() -> Iterator[bytes]:
        nonlocal size
        for piece in iter_ros_path(plan, frame, frame_id, excursions):
            data = piece.encode("utf-8")
            size += len(data)
            yield data

    write_atomic(Path(path), pieces())
    return size


def write_geojson(
    plan: Plan,
    frame: MapFrame,
    path: str | os.PathLike[str],
    frame_id: str = DEFAULT_FRAME_ID,
    excursions: Excursions = (),
) -> None:
    """Write :func:`iter_geojson` atomically, a piece at a time."""
    pieces = iter_geojson(plan, frame, frame_id, excursions)
    write_atomic(Path(path), (piece.encode("utf-8") for piece in pieces))
