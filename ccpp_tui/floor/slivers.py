"""Spurs: short drives from a covered cell to the last slivers of floor the route leaves.

After the cells, the edge passes and the pocket trips, a few pixels the
robot could sweep are still missed: the outer corner of a cell where the
path turns (a square cell's corner lies outside the tool's disc round its
centre), and slivers where a ring's pass and the cells' bands do not meet.
For each such pixel, the nearest point of the centre region
(:mod:`~ccpp_tui.floor.region`) is where the robot's centre must come to
sweep it; a spur drives from a covered cell near it, straight towards that
point, only as far as brings the pixel within half the tool, and back.

Spurs are chosen greedily, the cheapest first, each sweeping every missed
pixel within reach of its tip, so that one spur serves a cluster.  A spur
keeps the robot radius: its line is tested against the pixels
(:func:`~ccpp_tui.floor.placement.segments_clear`), and its tip lies on the
line from a cell centre to a point of the region.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from ccpp_tui.floor.links import LINK_REACH, grid_units, nearest_visited
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.region import beyond_radius
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, Excursion, densified
from ccpp_tui.maps.grid import MapFrame

_LINK_CODE = EXCURSION_KINDS.index(LINK)
_EDGE_CODE = EXCURSION_KINDS.index(EDGE)
#: Metres a spur's tip goes beyond the point that just reaches its pixel, so that the pixel's
#: centre is within half the tool by more than the rounding of the exports' coordinates.
TIP_MARGIN = 1e-5


@dataclass(frozen=True)
class Spur:
    """A drive from the centre of the covered cell at path position ``after`` (floor metres
    ``home``) to ``tip`` and back."""

    after: int
    home: np.ndarray
    tip: np.ndarray


def spurs_to_slivers(
    floor: Floor,
    frame: MapFrame,
    region: shapely.Geometry,
    missed: np.ndarray,
    visited: np.ndarray,
    first_visit: np.ndarray,
    tool_width: float,
    slack: float,
) -> list[Excursion]:
    """Spurs that sweep the ``missed`` pixels (a ``(height, width)`` mask) the tool can reach
    from the ``region`` the robot's centre may take (eroded with ``slack``), each from the
    first visit of a cell of ``visited`` nearby; as excursions."""
    reach = tool_width / 2
    ys, xs = np.nonzero(missed)
    if len(ys) == 0 or shapely.is_empty(region):
        return []
    pixels = (np.column_stack((xs, ys)) + 0.5) * floor.resolution
    pixels = pixels[_near_visited(floor, frame, visited, pixels)]
    spare = beyond_radius(floor.robot_radius, slack)
    pixels, nearest = _nearest_in(region, pixels, reach - TIP_MARGIN + spare)
    # Up to the erosion's spare metres nearer the pixel, where the region's corner is sharp
    # (a room's corner) the robot's centre may come; the spur's test says whether it may.
    towards = pixels - nearest
    apart = np.hypot(*towards.T)
    with np.errstate(divide="ignore", invalid="ignore"):
        push = np.where(apart > 0, np.minimum(spare, apart) / apart, 0.0)
    nearest = nearest + towards * push[:, None]
    close = np.hypot(*(pixels - nearest).T) <= reach - TIP_MARGIN
    pixels, nearest = pixels[close], nearest[close]
    if len(pixels) == 0:
        return []
    homes, cells, tips = _candidates(floor, frame, visited, pixels, nearest, reach)
    spurs = _chosen(pixels, homes, cells, tips, reach, first_visit)
    return [_excursion(spur, floor, frame) for spur in spurs]


def _nearest_in(
    region: shapely.Geometry, points: np.ndarray, reach: float
) -> tuple[np.ndarray, np.ndarray]:
    """The points within ``reach`` of the region, and where the robot's centre must come to
    reach each: the point itself inside the region, else the region's nearest point (found
    among the boundary's sides near it, through a tree of them)."""
    inside = shapely.contains_xy(region, points[:, 0], points[:, 1])
    nearest = points.copy()
    outside = np.flatnonzero(~inside)
    found = np.zeros(len(points), dtype=bool)
    found[inside] = True
    if len(outside):
        rings = shapely.get_rings(shapely.get_parts(region))
        coordinates, ring_of = shapely.get_coordinates(rings, return_index=True)
        same = ring_of[1:] == ring_of[:-1]
        sides = np.asarray(
            shapely.linestrings(np.stack((coordinates[:-1][same], coordinates[1:][same]), axis=1))
        )
        tree = shapely.STRtree(sides)
        queried = np.asarray(shapely.points(points[outside]))
        which, side = tree.query_nearest(queried, max_distance=reach, all_matches=False)
        lines = shapely.shortest_line(sides[side], queried[which])
        nearest[outside[which]] = shapely.get_coordinates(lines).reshape(-1, 2, 2)[:, 0]
        found[outside[which]] = shapely.length(lines) <= reach
    return points[found], nearest[found]


def _near_visited(
    floor: Floor, frame: MapFrame, visited: np.ndarray, points: np.ndarray
) -> np.ndarray:
    """Which floor-metre points lie in a cell at most ``LINK_REACH + 1`` cells each way from a
    visited one: the only ones a spur may start for (the rest cost no shapely work)."""
    near = visited.copy()
    for _ in range(LINK_REACH + 1):
        grown = near.copy()
        grown[1:] |= near[:-1]
        grown[:-1] |= near[1:]
        grown[:, 1:] |= near[:, :-1]
        grown[:, :-1] |= near[:, 1:]
        near = grown
    cells = np.floor(grid_units(frame, floor.to_map(points))).astype(np.intp)
    height, width = visited.shape
    on = (cells[:, 0] >= 0) & (cells[:, 0] < width) & (cells[:, 1] >= 0) & (cells[:, 1] < height)
    found = np.zeros(len(points), dtype=bool)
    found[on] = near[cells[on, 1], cells[on, 0]]
    return found


def _candidates(
    floor: Floor,
    frame: MapFrame,
    visited: np.ndarray,
    pixels: np.ndarray,
    nearest: np.ndarray,
    reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each pixel, the spurs from the visited cells round it whose line is clear: the
    ``(n, k, 2)`` cell centres, ``(n, k)`` flat cell indices (-1: none) and ``(n, k, 2)`` tips."""
    width = visited.shape[1]
    cx, cy, distance = nearest_visited(floor, frame, visited, nearest)
    found = np.isfinite(distance)
    flat = np.where(found, cy * width + cx, -1)
    centres = floor.from_map(frame.centres(np.column_stack((cx.ravel(), cy.ravel()))))
    homes = centres.reshape(len(pixels), -1, 2)
    tips = _tips(homes, np.broadcast_to(nearest[:, None], homes.shape), pixels, reach)
    clear = np.zeros(found.shape, dtype=bool)
    clear[found] = segments_clear(floor, homes[found], tips[found], floor.robot_radius)
    return homes, np.where(clear, flat, -1), tips


def _tips(homes: np.ndarray, targets: np.ndarray, pixels: np.ndarray, reach: float) -> np.ndarray:
    """The point nearest ``homes`` on each line from a home to its target whose distance from
    the pixel is at most ``reach`` (the target itself is within it)."""
    direction = targets - homes
    offset = homes - pixels[:, None]
    a = np.einsum("...i,...i", direction, direction)
    b = 2 * np.einsum("...i,...i", direction, offset)
    c = np.einsum("...i,...i", offset, offset) - (reach - TIP_MARGIN) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
        first = (-b - root) / (2 * a)
    fraction = np.where(c <= 0, 0.0, np.where(a > 0, np.clip(first, 0.0, 1.0), 1.0))
    tips: np.ndarray = homes + direction * fraction[..., None]
    return tips


def _chosen(
    pixels: np.ndarray,
    homes: np.ndarray,
    cells: np.ndarray,
    tips: np.ndarray,
    reach: float,
    first_visit: np.ndarray,
) -> list[Spur]:
    """The spurs, cheapest first, each skipped when an earlier one swept its pixel already."""
    width = first_visit.shape[1]
    lengths = np.where(cells >= 0, np.hypot(*(tips - homes).transpose(2, 0, 1)), np.inf)
    best = np.argmin(lengths, axis=1)
    rows = np.arange(len(pixels))
    cost = lengths[rows, best]
    swept = ~np.isfinite(cost)
    spurs = []
    for pixel in np.argsort(cost, kind="stable").tolist():
        if swept[pixel]:
            continue
        home, tip = homes[pixel, best[pixel]], tips[pixel, best[pixel]]
        swept |= _within(pixels, home, tip, reach)
        swept[pixel] = True
        flat = int(cells[pixel, best[pixel]])
        spurs.append(Spur(int(first_visit[flat // width, flat % width]), home, tip))
    return spurs


def _within(points: np.ndarray, a: np.ndarray, b: np.ndarray, reach: float) -> np.ndarray:
    """Which points lie within ``reach`` of the segment ``a``-``b``."""
    step = b - a
    length2 = float(step @ step)
    t = np.clip((points - a) @ step / length2, 0.0, 1.0) if length2 > 0 else 0.0
    closest = a + np.outer(t, step) if length2 > 0 else a[None]
    within: np.ndarray = np.hypot(*(points - closest).T) <= reach - TIP_MARGIN
    return within


def _excursion(spur: Spur, floor: Floor, frame: MapFrame) -> Excursion:
    """Out to the tip (an ``edge`` pose: it sweeps) and back (a ``link``)."""
    points = np.stack((spur.home, spur.tip, spur.home))
    kinds = np.array([_LINK_CODE, _EDGE_CODE, _LINK_CODE], dtype=np.uint8)
    points, kinds = densified(points, kinds, frame.cell_size)
    return Excursion(spur.after, floor.to_map(points[1:]), kinds[1:])
