"""Edge passes: drive along the boundary of the centre region over the strips no cell reaches.

After the cells, the floor the tool has not swept lies in strips along
walls and round furniture.  The boundary of the region the robot's centre
may take (:mod:`~ccpp_tui.floor.region`) is the contour a robot follows at
its radius from them, so the passes run along it:

1. Sweep the tool along the cell path (:func:`~ccpp_tui.floor.sweep.swept_pixels`);
   the passable pixels left are the strips.
2. Sample each boundary ring of the region the path lies in every pixel, and
   mark the samples whose tool disc reaches a pixel of a strip.
3. Runs of marked samples, joined across gaps shorter than :data:`JOIN_GAP`
   cell sizes (one pass drives a short gap in less time than a second
   link takes), and the whole ring when little of it is left unmarked.
4. Each run is stretched along its ring to the nearest samples a straight
   link from a covered cell reaches keeping the robot radius, and becomes an
   :class:`~ccpp_tui.floor.route.Excursion` from that cell: the link out,
   the pass, and back to the cell by a straight line when the region holds
   one, else back along the pass.  Of the pass's two directions, the one of
   less driving is taken.
5. Each pass is driven on the way between two cells the plan moves between
   where that drives less (:mod:`~ccpp_tui.floor.joins`).
6. The backtracks are pulled taut into straight lines where they keep the
   radius (:mod:`~ccpp_tui.floor.shortcuts`), passes still out and back ride
   on those lines where that drives less, and spurs reach the slivers the
   whole route still leaves (:mod:`~ccpp_tui.floor.slivers`).

Every piece of an excursion keeps the robot radius from every blocked
pixel: links are tested against the pixels
(:func:`~ccpp_tui.floor.placement.segments_clear`), and passes run on the
region's boundary simplified by less than the slack it was eroded with.
The ring tests, the link tests and the sweeps are numpy, each step over
the samples of every ring at once; the region is shapely 2.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import shapely

from ccpp_tui.floor.joins import joined_on_shortcuts, joined_passes
from ccpp_tui.floor.links import Link, RingSamples, link_samples
from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.pockets import pocket_trips
from ccpp_tui.floor.region import centre_region
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, Excursion, Route, densified
from ccpp_tui.floor.shortcuts import backtrack_shortcuts
from ccpp_tui.floor.slivers import spurs_to_slivers
from ccpp_tui.floor.sweep import near_marked, swept_by_paths, swept_pixels
from ccpp_tui.maps.grid import MapFrame
from ccpp_tui.planner import Plan

#: Marked runs of a ring closer than this many cell sizes become one pass.
JOIN_GAP = 2.0
#: A ring whose unmarked part is shorter than this many cell sizes is driven whole: once
#: round starts anywhere, so it rides on the cell move that passes it closest
#: (:mod:`~ccpp_tui.floor.joins`), where open passes each need their own.
WHOLE_RING_GAP = 8.0
_LINK_CODE = EXCURSION_KINDS.index(LINK)
_EDGE_CODE = EXCURSION_KINDS.index(EDGE)


@dataclass(frozen=True)
class EdgeSettings:
    """The tool and how exactly the passes keep clear.

    ``slack`` metres: the region is eroded this much beyond the robot radius
    and its boundary simplified by as much (at most a tenth of a pixel, so
    the pixels along a wall stay within the tool's reach).
    """

    tool_width: float
    slack: float


def settings_for(floor: Floor, tool_width: float) -> EdgeSettings:
    return EdgeSettings(tool_width, min(0.001, floor.resolution / 50))


def with_edge_passes(
    plan: Plan, frame: MapFrame, floor: Floor, tool_width: float | None = None
) -> Route:
    """The plan's route with trips into the pockets its moves do not reach
    (:mod:`~ccpp_tui.floor.pockets`), edge passes over the strips its cells leave, its
    backtracks' shortcuts and the spurs to the last slivers."""
    settings = settings_for(floor, frame.cell_size if tool_width is None else tool_width)
    region = centre_region(floor, slack=settings.slack)
    if shapely.is_empty(region) or len(plan.xy) == 0:
        return Route(plan, frame)
    cells_floor = floor.from_map(frame.centres(plan.xy))
    swept = swept_pixels(floor, cells_floor, settings.tool_width / 2)
    strips = floor.passable & ~swept
    if not strips.any():
        return Route(plan, frame)
    visited = np.zeros((plan.height, plan.width), dtype=bool)
    visited[plan.xy[:, 1], plan.xy[:, 0]] = True
    first_visit = np.full((plan.height, plan.width), -1, dtype=np.intp)
    # Reversed, so that the first visit's position is the one written last.
    order = np.arange(len(plan.xy))[::-1]
    first_visit[plan.xy[order, 1], plan.xy[order, 0]] = order
    held = _parts_holding(region, cells_floor)
    rings = _rings_of(shapely.simplify(held, settings.slack))
    if not rings:
        return Route(plan, frame)
    # Every ring's samples in one array, so that each numpy step runs once over all of them.
    dense = [densify(ring, floor.resolution) for ring in rings]
    samples = RingSamples(
        np.concatenate([points for points, _ in dense]),
        np.concatenate([vertex for _, vertex in dense]),
        np.cumsum([0] + [len(points) for points, _ in dense]),
    )
    links = link_samples(samples.samples, floor, frame, visited, frame.cell_size)
    excursions = pocket_trips(frame, floor, visited, samples, links, first_visit)
    strips &= ~swept_by_paths(
        floor, _driven(plan, frame, floor, excursions), settings.tool_width / 2
    )
    marked = near_marked(floor, strips, samples.samples, settings.tool_width / 2)
    passes: list[np.ndarray] = []
    for first, last in itertools.pairwise(samples.bounds.tolist()):
        ring = slice(first, last)
        ring_links = Link(links.cell[ring], links.length[ring], links.centre[ring])
        along = samples.samples[ring]
        for order_along in _ring_runs(along, marked[ring], ring_links, frame.cell_size):
            passes.append(first + order_along)
    edges = _excursions(
        passes, links, samples.samples, samples.is_vertex, floor, frame, first_visit
    )
    kept = np.zeros(len(plan.xy), dtype=bool)
    kept[[excursion.after for excursion in excursions + edges]] = True
    kept[first_visit[first_visit >= 0]] = True
    edges, kept = joined_passes(edges, plan, frame, floor, kept)
    edges, shortcuts = joined_on_shortcuts(
        edges, backtrack_shortcuts(plan, frame, floor, kept), plan, frame, floor
    )
    excursions += edges + shortcuts
    driven = Route(plan, frame, _in_order(excursions)).points()
    strips = floor.passable & ~swept_pixels(floor, floor.from_map(driven), settings.tool_width / 2)
    excursions += spurs_to_slivers(
        floor, frame, held, strips, visited, first_visit, settings.tool_width, settings.slack
    )
    return Route(plan, frame, _in_order(excursions))


def _in_order(excursions: list[Excursion]) -> list[Excursion]:
    """By the position each leaves from; of those leaving from one, the shortcut last (the
    others come back to the cell it leaves)."""
    return sorted(excursions, key=lambda trip: (trip.after, trip.rejoin is not None))


def _driven(plan: Plan, frame: MapFrame, floor: Floor, trips: list[Excursion]) -> list[np.ndarray]:
    """Each excursion as the polyline it drives from its cell's centre, in floor metres."""
    return [
        floor.from_map(np.concatenate((frame.centres(plan.xy[trip.after][None]), trip.xy)))
        for trip in trips
    ]


def _parts_holding(region: shapely.Geometry, points: np.ndarray) -> shapely.Geometry:
    """The region's parts that hold at least one of ``points`` (floor metres)."""
    parts = [
        part
        for part in shapely.get_parts(region)
        if shapely.contains_xy(part, points[:, 0], points[:, 1]).any()
    ]
    return shapely.multipolygons(parts) if parts else shapely.MultiPolygon()


def _rings_of(region: shapely.Geometry) -> list[np.ndarray]:
    """The boundary rings of the region's parts (floor metres, open: no repeated last point)."""
    rings = []
    for part in shapely.get_parts(region):
        for ring in (part.exterior, *part.interiors):
            coordinates = shapely.get_coordinates(ring)[:-1]
            if len(coordinates) >= 3:
                rings.append(coordinates)
    return rings


def densify(ring: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along the closed ``ring`` at most ``spacing`` apart, and which are its vertices."""
    following = np.roll(ring, -1, axis=0)
    lengths = np.hypot(*(following - ring).T)
    counts = np.maximum(1, np.ceil(lengths / spacing)).astype(np.intp)
    which = np.repeat(np.arange(len(ring)), counts)
    part = np.arange(len(which)) - np.repeat(np.cumsum(counts) - counts, counts)
    fraction = (part / counts[which])[:, None]
    points = ring[which] + (following - ring)[which] * fraction
    return points, part == 0


def _ring_runs(
    samples: np.ndarray, marked: np.ndarray, links: Link, cell: float
) -> list[np.ndarray]:
    """The passes of one ring: each the sample indices it drives, in order."""
    count = len(samples)
    if not marked.any():
        return []
    linkable = np.flatnonzero(links.cell >= 0)
    if len(linkable) == 0:
        return []
    steps = np.hypot(*(np.roll(samples, -1, axis=0) - samples).T)
    runs = _runs(marked, steps, JOIN_GAP * cell)
    unmarked = sum(_length(steps, stop, start) for start, stop in _gaps(runs, count))
    if unmarked >= WHOLE_RING_GAP * cell:
        runs = _merge(
            [_stretch(start, stop, linkable, count) for start, stop in runs],
            steps,
            JOIN_GAP * cell,
        )
        # An open pass is driven there and back (at worst); once round the ring comes home
        # by itself, so it is taken when the passes would drive more than the ring.
        there_and_back = sum(
            2 * _length(steps, start % count, stop % count) for start, stop in runs
        )
        if there_and_back < float(steps.sum()):
            return [np.arange(start, stop + 1) % count for start, stop in runs]
    best = int(linkable[np.argmin(links.length[linkable])])
    return [np.arange(best, best + count + 1) % count]  # once round, back to the start


def _length(steps: np.ndarray, start: int, stop: int) -> float:
    """Metres along the ring from sample ``start`` to sample ``stop`` (forward, wrapping)."""
    count = len(steps)
    if stop < start:
        stop += count
    index = np.arange(start, stop) % count
    return float(steps[index].sum())


def _runs(marked: np.ndarray, steps: np.ndarray, join: float) -> list[tuple[int, int]]:
    """Runs ``(start, stop)`` of marked samples, stop inclusive and possibly past the ring's
    end (wrapping); runs closer than ``join`` metres along the ring are joined."""
    count = len(marked)
    if marked.all():
        return [(0, count - 1)]
    # Start the scan just after an unmarked sample so that no run wraps across the scan's start.
    shift = int(np.flatnonzero(~marked)[0]) + 1
    rolled = np.roll(marked, -shift)
    edges = np.diff(np.concatenate(([0], rolled.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    runs = [(int(a) + shift, int(b) + shift) for a, b in zip(starts, stops, strict=True)]
    return _merge(runs, steps, join)


def _merge(runs: list[tuple[int, int]], steps: np.ndarray, join: float) -> list[tuple[int, int]]:
    """Runs in ring order, overlapping or closer than ``join`` metres joined into one."""
    count = len(steps)
    if not runs:
        return []
    runs = sorted(runs)
    merged = [runs[0]]
    for start, stop in runs[1:]:
        last_start, last_stop = merged[-1]
        if start <= last_stop or _length(steps, last_stop % count, start % count) < join:
            merged[-1] = (last_start, max(last_stop, stop))
        else:
            merged.append((start, stop))
    # The last run may reach round to the first.
    while len(merged) > 1:
        first_start, first_stop = merged[0]
        last_start, last_stop = merged[-1]
        if last_stop >= first_start + count or (
            _length(steps, last_stop % count, first_start % count) < join
        ):
            merged = [(last_start, max(last_stop, first_stop + count)), *merged[1:-1]]
        else:
            break
    if len(merged) == 1 and merged[0][1] - merged[0][0] >= count:
        return [(merged[0][0], merged[0][0] + count)]
    return merged


def _gaps(runs: list[tuple[int, int]], count: int) -> list[tuple[int, int]]:
    """The unmarked stretches between consecutive runs, as ``(after, before)`` samples."""
    if not runs:
        return [(0, count)]
    ordered = sorted(runs)
    return [
        (ordered[k][1] % count, ordered[(k + 1) % len(ordered)][0] % count)
        for k in range(len(ordered))
    ]


def _stretch(start: int, stop: int, linkable: np.ndarray, count: int) -> tuple[int, int]:
    """The run stretched to the nearest linkable samples before ``start`` and after ``stop``."""
    before = linkable[linkable <= start % count]
    new_start = int(before[-1]) if len(before) else int(linkable[-1]) - count
    after = linkable[linkable >= stop % count]
    new_stop = int(after[0]) if len(after) else int(linkable[0]) + count
    shift = start - start % count
    new_start += shift
    new_stop += stop - stop % count
    if new_stop < new_start:
        new_stop += count
    return new_start, min(new_stop, new_start + count)


def _excursions(
    passes: list[np.ndarray],
    links: Link,
    samples: np.ndarray,
    is_vertex: np.ndarray,
    floor: Floor,
    frame: MapFrame,
    first_visit: np.ndarray,
) -> list[Excursion]:
    """Each pass (sample indices along its ring) as an excursion, driven the cheaper way round.

    A pass starts at one of its ends' links; home is that cell again, by a
    straight line from the far end where it keeps the robot radius, else back
    along the pass.  The straight lines of all passes are tested at once.
    """
    if not passes:
        return []
    orders = [order for forward in passes for order in (forward, forward[::-1])]
    leave = np.array([int(order[0]) for order in orders])
    arrive = np.array([int(order[-1]) for order in orders])
    straight = segments_clear(floor, samples[arrive], links.centre[leave], floor.robot_radius)
    excursions = []
    for number in range(len(passes)):
        options = []
        for choice in (2 * number, 2 * number + 1):
            order = orders[choice]
            run = float(np.hypot(*np.diff(samples[order], axis=0).T).sum())
            out = float(links.length[leave[choice]])
            home = (
                float(np.hypot(*(samples[arrive[choice]] - links.centre[leave[choice]])))
                if straight[choice]
                else run + out
            )
            options.append((out + run + home, choice))
        _, choice = min(options)
        home_straight = bool(straight[choice])
        excursion = _excursion(
            orders[choice], home_straight, samples, is_vertex, links, floor, frame, first_visit
        )
        excursions.append(excursion)
    return excursions


def _excursion(
    order: np.ndarray,
    straight: bool,
    samples: np.ndarray,
    is_vertex: np.ndarray,
    links: Link,
    floor: Floor,
    frame: MapFrame,
    first_visit: np.ndarray,
) -> Excursion:
    """The excursion that drives samples ``order`` from the link of its first one."""
    cell = frame.cell_size
    leave = int(order[0])
    home = links.centre[leave]
    # Poses: the pass's vertices, and samples often enough that no two are a cell apart.
    keep = is_vertex[order].copy()
    keep[:: max(1, int(cell / floor.resolution))] = True
    keep[0] = keep[-1] = True
    edge = samples[order][keep]
    back = edge[:0] if straight else edge[::-1][1:]
    points = np.concatenate([home.reshape(1, 2), edge, back, home.reshape(1, 2)])
    kinds = np.full(len(points), _EDGE_CODE, dtype=np.uint8)
    kinds[1] = kinds[-1] = _LINK_CODE  # reached by the links out and home
    if not straight:
        kinds[len(edge) + 1 : -1] = _LINK_CODE
    points, kinds = densified(points, kinds, cell)
    width = first_visit.shape[1]
    flat = int(links.cell[leave])
    after = int(first_visit[flat // width, flat % width])
    return Excursion(after, floor.to_map(points[1:]), kinds[1:])
