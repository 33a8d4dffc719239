"""Pockets: free cells no move joins to the plan's region, reached along the region's boundary.

A grid's free cells can fall apart into pockets that cell moves cannot join
(a gap between two pillars narrower than a cell's moves), though the robot
fits through it: the plan covers the start's region and calls the rest
unreachable.  The region the robot's centre may take still joins them, and
its boundary rings run through every gap the robot fits.  So each pocket is
planned on its own and reached by an excursion: from a covered cell, a link
to a ring, along the ring (the shorter way) to the sample nearest the
pocket, a link into the pocket, the pocket's own plan, and the same way
back (a straight line from the pocket's last cell to that sample, where one
keeps the robot radius, else back along the pocket's path).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.floor.links import Link, RingSamples, link_samples
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.route import EXCURSION_KINDS, LINK, POCKET, Excursion, densified
from ccpp_tui.maps.grid import Grid, MapFrame
from ccpp_tui.planner.ccost import plan_coverage

_LINK_CODE = EXCURSION_KINDS.index(LINK)
_POCKET_CODE = EXCURSION_KINDS.index(POCKET)


def pocket_labels(pockets: np.ndarray) -> np.ndarray:
    """4-connected regions of ``pockets`` (``(rows, columns)`` bools): each cell's region number
    (the flat index of its first cell), -1 off them.  Labels spread to the smallest neighbour
    until none changes, a numpy step per cell of the longest region's span."""
    rows, columns = pockets.shape
    labels = np.where(pockets, np.arange(rows * columns).reshape(rows, columns), -1)
    big = rows * columns
    while True:
        spread = np.where(pockets, labels, big)
        low = spread.copy()
        low[1:] = np.minimum(low[1:], spread[:-1])
        low[:-1] = np.minimum(low[:-1], spread[1:])
        low[:, 1:] = np.minimum(low[:, 1:], spread[:, :-1])
        low[:, :-1] = np.minimum(low[:, :-1], spread[:, 1:])
        low = np.where(pockets, low, -1)
        if np.array_equal(low, labels):
            return labels
        labels = low


def ring_walk(start: int, stop: int, count: int) -> np.ndarray:
    """Sample indices from ``start`` to ``stop`` along a ring of ``count``, the shorter way."""
    forward = (stop - start) % count
    if forward <= count - forward:
        return (start + np.arange(forward + 1)) % count
    return (start - np.arange(count - forward + 1)) % count


def pocket_trips(
    frame: MapFrame,
    floor: Floor,
    visited: np.ndarray,
    rings: RingSamples,
    links: Link,
    first_visit: np.ndarray,
) -> list[Excursion]:
    """An excursion into every pocket a link from some ring reaches, the cheapest way there."""
    if floor.cells is None or floor.cells.shape != visited.shape:
        return []
    pockets = floor.cells & ~visited
    if not pockets.any():
        return []
    labels = pocket_labels(pockets)
    into = link_samples(rings.samples, floor, frame, pockets, frame.cell_size)
    width = visited.shape[1]
    linked = np.flatnonzero(into.cell >= 0)
    label_of = labels.ravel()[into.cell[linked]]
    ring_of = np.searchsorted(rings.bounds, linked, side="right") - 1
    trips = []
    for label in np.unique(label_of):
        best: tuple[float, int, int, int] | None = None
        for sample, ring in zip(
            linked[label_of == label].tolist(), ring_of[label_of == label].tolist(), strict=True
        ):
            low, high = int(rings.bounds[ring]), int(rings.bounds[ring + 1])
            home = np.flatnonzero(links.cell[low:high] >= 0)
            if len(home) == 0:
                continue
            count, local = high - low, sample - low
            apart = np.minimum((home - local) % count, (local - home) % count)
            nearest = int(np.argmin(apart))
            cost = float(apart[nearest]) * floor.resolution + float(into.length[sample])
            cost += float(links.length[low + home[nearest]])
            if best is None or cost < best[0]:
                best = (cost, sample, low + int(home[nearest]), ring)
        if best is None:
            continue
        _, sample, home_sample, ring = best
        low, high = int(rings.bounds[ring]), int(rings.bounds[ring + 1])
        pocket_flat = int(into.cell[sample])
        home_flat = int(links.cell[home_sample])
        trips.append(
            pocket_excursion(
                labels == label,
                ring_walk(home_sample - low, sample - low, high - low) + low,
                rings,
                links.centre[home_sample],
                (pocket_flat % width, pocket_flat // width),
                floor,
                frame,
                int(first_visit[home_flat // width, home_flat % width]),
            )
        )
    return trips


def pocket_excursion(
    pocket: np.ndarray,
    walk: np.ndarray,
    rings: RingSamples,
    home_cell: np.ndarray,
    pocket_cell: tuple[int, int],
    floor: Floor,
    frame: MapFrame,
    after: int,
) -> Excursion:
    """The excursion from the covered cell centred at ``home_cell`` (floor metres) along the
    ring samples ``walk`` (from the one joined to that cell to the one joined to the pocket),
    into the ``pocket`` at ``pocket_cell``, over the pocket's own plan and back the same way."""
    plan = plan_coverage(Grid(~pocket, pocket_cell), pocket_cell)
    cells = floor.from_map(frame.centres(plan.xy))
    # The walk's poses: the ring's vertices, and samples often enough that none are a cell apart.
    keep = rings.is_vertex[walk].copy()
    keep[:: max(1, int(frame.cell_size / floor.resolution))] = True
    keep[0] = keep[-1] = True
    there = rings.samples[walk][keep]
    entry = there[-1:]
    straight = bool(segments_clear(floor, cells[-1:], entry, floor.robot_radius)[0])
    inside = cells if straight else np.concatenate((cells, cells[::-1][1:]))
    points = np.concatenate((home_cell.reshape(1, 2), there, inside, there[::-1], home_cell[None]))
    kinds = np.full(len(points), _LINK_CODE, dtype=np.uint8)
    kinds[1 + len(there) : 1 + len(there) + len(inside)] = _POCKET_CODE
    points, kinds = densified(points, kinds, frame.cell_size)
    return Excursion(after, floor.to_map(points[1:]), kinds[1:])
