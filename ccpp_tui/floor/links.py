"""Links: straight lines from the cells a plan covers to samples of the centre region's rings.

A link keeps the robot radius from every blocking pixel (tested against the
pixels with :func:`~ccpp_tui.floor.placement.segments_clear`), so a robot
may leave its cell along it to drive an edge pass or reach a pocket.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.maps.grid import MapFrame

#: Links reach cells this many cells away from a ring sample, each way.
LINK_REACH = 2
#: Candidate cells tried for each link, nearest first.
LINK_TRIES = 4


@dataclass(frozen=True)
class RingSamples:
    """Every ring's samples in one array (floor metres), which are the rings' own vertices,
    and where each ring starts: ring ``k`` is ``samples[bounds[k]:bounds[k + 1]]``."""

    samples: np.ndarray
    is_vertex: np.ndarray
    bounds: np.ndarray


@dataclass(frozen=True)
class Link:
    """For each ring sample: the flat index of the visited cell a straight, clear line joins
    it to (-1: none tried or none found), that line's length, and the cell's centre (floor
    metres)."""

    cell: np.ndarray
    length: np.ndarray
    centre: np.ndarray


def grid_units(frame: MapFrame, points: np.ndarray) -> np.ndarray:
    """Grid coordinates in cell units (the inverse of :meth:`MapFrame.points`) of map points."""
    cos, sin = math.cos(frame.yaw), math.sin(frame.yaw)
    dx = points[:, 0] - frame.origin_x
    dy = points[:, 1] - frame.origin_y
    units: np.ndarray = (
        np.column_stack((dx * cos + dy * sin, -dx * sin + dy * cos)) / frame.cell_size
    )
    return units


def nearest_visited(
    floor: Floor, frame: MapFrame, visited: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each floor-metre point, the ``LINK_TRIES`` nearest of the cells of ``visited`` at
    most ``LINK_REACH`` cells each way round its cell, nearest first: their ``(n, k)``
    columns and rows, and the distance in cells from the point to each one's centre
    (``inf`` where fewer are visited)."""
    height, width = visited.shape
    grid = grid_units(frame, floor.to_map(points))
    base = np.floor(grid).astype(np.intp)
    offsets = np.arange(-LINK_REACH, LINK_REACH + 1)
    ox, oy = (a.ravel() for a in np.meshgrid(offsets, offsets))
    cx = base[:, 0:1] + ox[None, :]
    cy = base[:, 1:2] + oy[None, :]
    inside = (cx >= 0) & (cx < width) & (cy >= 0) & (cy < height)
    ok = inside & visited[np.clip(cy, 0, height - 1), np.clip(cx, 0, width - 1)]
    gap = np.where(ok, np.hypot(cx + 0.5 - grid[:, 0:1], cy + 0.5 - grid[:, 1:2]), np.inf)
    # The nearest few: lines to farther cells are rarely needed.
    nearest = np.argsort(gap, axis=1)[:, :LINK_TRIES]
    rows = np.arange(len(points))[:, None]
    return cx[rows, nearest], cy[rows, nearest], gap[rows, nearest]


def link_samples(
    samples: np.ndarray, floor: Floor, frame: MapFrame, visited: np.ndarray, cell: float
) -> Link:
    """The :class:`Link` of every few samples (one a cell along the ring) to the nearest of
    the visited cells round it whose straight line to it keeps the robot radius."""
    count = len(samples)
    stride = max(1, round(cell / floor.resolution))
    tried = np.arange(0, count, stride)
    width = visited.shape[1]
    cx, cy, gap = nearest_visited(floor, frame, visited, samples[tried])
    sample_of = np.repeat(np.arange(len(tried)), gap.shape[1])
    slot = np.tile(np.arange(gap.shape[1]), len(tried))
    keep = np.isfinite(gap[sample_of, slot])
    sample_of, slot = sample_of[keep], slot[keep]
    cells = np.column_stack((cx[sample_of, slot], cy[sample_of, slot]))
    centres = floor.from_map(frame.centres(cells))
    ends = samples[tried[sample_of]]
    valid = segments_clear(floor, centres, ends, floor.robot_radius)
    lengths = np.where(valid, np.hypot(*(ends - centres).T), np.inf)
    best = Link(np.full(count, -1, dtype=np.intp), np.full(count, np.inf), np.zeros((count, 2)))
    # The shortest valid line of each tried sample: sort by length, keep each sample's first.
    by_length = np.lexsort((lengths, sample_of))
    first = np.ones(len(by_length), dtype=bool)
    first[1:] = sample_of[by_length][1:] != sample_of[by_length][:-1]
    chosen = by_length[first]
    chosen = chosen[np.isfinite(lengths[chosen])]
    target = tried[sample_of[chosen]]
    best.cell[target] = cells[chosen, 1] * width + cells[chosen, 0]
    best.length[target] = lengths[chosen]
    best.centre[target] = centres[chosen]
    return best
