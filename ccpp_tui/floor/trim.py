"""Trimming: edge passes cut to the stretches that sweep floor nothing else sweeps.

A pass is planned over the samples of a ring whose tool disc reaches a
strip the cells leave, joined across short gaps, stretched to the samples
a link reaches, or driven once round a ring that is mostly marked.  Once
all the passes and pocket trips are known, much of that is driven over
floor another piece sweeps too: the ends stretched to a link, a pillar's
ring where the cells pass close on one side, the stretch of a ring beside
another ring's pass.  Each pass, longest first, keeps only the stretch
from its first to its last piece that sweeps a pixel no other piece
sweeps (of a ring driven once round, the longest stretch of such pieces
is cut out, so that the pass starts and ends beside it), when straight
links from its cell to the new ends keep the robot radius
(:func:`~ccpp_tui.floor.placement.segments_clear`) and the new drive is
shorter.  A pass that sweeps nothing of its own is dropped.  The pixels a
piece sweeps are counted over all pieces, so a pixel two passes share
stays with the one trimmed later.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, Excursion, densified
from ccpp_tui.floor.sweep import near_marked, swept_pixels

_LINK_CODE = EXCURSION_KINDS.index(LINK)
_EDGE_CODE = EXCURSION_KINDS.index(EDGE)


def trimmed_passes(
    passes: list[Excursion],
    homes: np.ndarray,
    others: np.ndarray,
    floor: Floor,
    tool_width: float,
    spacing: float,
) -> list[Excursion]:
    """The edge ``passes`` (each leaving from the floor-metre cell centre ``homes[k]``) trimmed
    to the stretches that sweep pixels neither another pass nor the ``others`` mask (the
    pixels the cells and pocket trips sweep) does; no two poses more than ``spacing`` apart."""
    reach = tool_width / 2
    driven = [_driven(trip, home, floor) for trip, home in zip(passes, homes, strict=True)]
    sweeps = [swept_pixels(floor, points, reach) for points in driven]
    counts = np.zeros(floor.shape, dtype=np.int32)
    for swept in sweeps:
        counts += swept
    wanted = floor.passable & ~others
    kept: dict[int, Excursion] = {}
    for number in sorted(range(len(passes)), key=lambda k: -_length(driven[k])):
        counts -= sweeps[number]
        own = wanted & sweeps[number] & (counts == 0)
        trimmed = _trimmed(passes[number], homes[number], own, floor, reach, spacing)
        if trimmed is not None:
            counts += swept_pixels(floor, _driven(trimmed, homes[number], floor), reach)
            kept[number] = trimmed
    return [kept[number] for number in range(len(passes)) if number in kept]


def _driven(trip: Excursion, home: np.ndarray, floor: Floor) -> np.ndarray:
    """The excursion as the floor-metre polyline it drives from its cell's centre ``home``."""
    return np.concatenate((home.reshape(1, 2), floor.from_map(trip.xy)))


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


def _needed(floor: Floor, own: np.ndarray, edge: np.ndarray, reach: float) -> np.ndarray:
    """Which segments of the polyline ``edge`` come within ``reach`` of an ``own`` pixel,
    tested at points half a pixel apart along each."""
    steps = np.diff(edge, axis=0)
    counts = np.ceil(np.hypot(*steps.T) / (floor.resolution / 2)).astype(np.intp) + 1
    which = np.repeat(np.arange(len(steps)), counts)
    part = np.arange(len(which)) - np.repeat(np.cumsum(counts) - counts, counts)
    fraction = (part / np.maximum(counts[which] - 1, 1))[:, None]
    near = near_marked(floor, own, edge[which] + steps[which] * fraction, reach)
    needed = np.zeros(len(steps), dtype=bool)
    np.logical_or.at(needed, which, near)
    return needed


def _trimmed(
    trip: Excursion,
    home: np.ndarray,
    own: np.ndarray,
    floor: Floor,
    reach: float,
    spacing: float,
) -> Excursion | None:
    """The pass cut to its pieces from the first to the last that sweep an ``own`` pixel and
    driven the shortest clear way from ``home`` and back; ``None`` when it sweeps none; the
    pass as it was when no cut drives less."""
    points = floor.from_map(trip.xy)
    edges = np.flatnonzero(trip.kinds == _EDGE_CODE)
    if len(edges) == 0:
        return trip
    # From the link's end (the pass's first pose, reached by the link) to its last pose.
    edge = points[max(0, edges[0] - 1) : edges[-1] + 1]
    if len(edge) < 2:
        return trip
    needed = _needed(floor, own, edge, reach)
    if not needed.any():
        return None
    count = len(needed)
    if float(np.hypot(*(edge[0] - edge[-1]))) < 1e-9 and not needed.all():
        # Once round a ring: start just after the longest stretch that sweeps nothing of its own.
        start, gap = _longest_idle(needed)
        first = (start + gap) % count
        order = (first + np.arange(count - gap)) % count
        arcs = [np.concatenate((edge[order], edge[(order[-1] + 1) % count][None]))]
    else:
        used = np.flatnonzero(needed)
        first, last = int(used[0]), int(used[-1]) + 1
        arcs = [edge[a : b + 1] for a in sorted({0, first}) for b in sorted({count, last})]
    old = _length(_driven(trip, home, floor))
    candidates = sorted(
        (
            (_length(drive), straight, arc, drive, kinds)
            for arc in arcs
            for straight in (True, False)
            for drive, kinds in [_drive(home, arc, straight)]
        ),
        key=lambda candidate: candidate[0],
    )
    for length, straight, arc, drive, kinds in candidates:
        if length >= old - 1e-9:
            break
        ends = np.stack((arc[0], arc[-1])) if straight else arc[:1]
        starts = np.repeat(home[None], len(ends), axis=0)
        if not segments_clear(floor, starts, ends, floor.robot_radius).all():
            continue
        # The lines to and from the cell sweep too: the cut must leave none of its own.
        if (own & ~swept_pixels(floor, drive, reach)).any():
            continue
        drive, kinds = densified(drive, kinds, spacing)
        return Excursion(trip.after, floor.to_map(drive[1:]), kinds[1:])
    return trip


def _longest_idle(needed: np.ndarray) -> tuple[int, int]:
    """The start and length of the longest run of ``False`` in the cyclic ``needed``."""
    count = len(needed)
    shift = int(np.flatnonzero(needed)[0])
    rolled = np.roll(needed, -shift)
    best_start, best_gap, run_start = 0, 0, None
    for index, value in enumerate([*rolled.tolist(), True]):
        if not value and run_start is None:
            run_start = index
        elif value and run_start is not None:
            if index - run_start > best_gap:
                best_start, best_gap = run_start, index - run_start
            run_start = None
    return (best_start + shift) % count, best_gap


def _drive(home: np.ndarray, arc: np.ndarray, straight: bool) -> tuple[np.ndarray, np.ndarray]:
    """Poses and kinds: out to the arc, along it, and home straight or back along the arc."""
    back = arc[:0] if straight else arc[::-1][1:]
    drive = np.concatenate((home[None], arc, back, home[None]))
    kinds = np.full(len(drive), _EDGE_CODE, dtype=np.uint8)
    kinds[0] = kinds[1] = kinds[-1] = _LINK_CODE
    kinds[len(arc) + 1 : -1] = _LINK_CODE
    return drive, kinds
