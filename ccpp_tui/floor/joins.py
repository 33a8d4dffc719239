"""Joins: an edge pass driven on the way between two cells, not out and back from one.

A pass leaves a cell's centre and comes back to it.  Where the plan moves
from a cell to the next past the pass (round a pillar, along a wall), the
pass can instead be driven on the way: from the first cell to the pass,
along it, and on to the next cell, the move between them left out
(:func:`joined_passes`).  A ring driven once round may start at any sample,
and may stop a sample short of it either way round (the piece left out lies
beside the lines from and to the cells, and the spurs sweep what they
leave).  For each pass, the move and the way are those of the least drive,
among the plan's moves that are not backtracks (which the shortcuts pull
taut) and whose cells lie within a few cells of the pass; they are taken
where both lines keep the robot radius
(:func:`~ccpp_tui.floor.placement.segments_clear`) and drive less than the
pass out and back and the move.  Each move carries one pass at most.  A
pass left out and back may then ride on a backtrack's shortcut the same way
(:func:`joined_on_shortcuts`), the shortcut dropped.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.route import EDGE, EXCURSION_KINDS, LINK, Excursion, densified
from ccpp_tui.maps.grid import MapFrame
from ccpp_tui.planner import Plan

_LINK_CODE = EXCURSION_KINDS.index(LINK)
_EDGE_CODE = EXCURSION_KINDS.index(EDGE)
#: The plan's move codes from this one up are backtracks.
_BACKTRACK = 2
#: Cells whose centre lies farther than this many cell sizes from a pass do not carry it.
NEAR = 2.0
#: The cheapest detours tried, in order, until both lines of one keep the radius.
TRIES = 24
#: Leg-by-way distances computed at a time.
_BLOCK = 1 << 18


def joined_passes(
    passes: list[Excursion], plan: Plan, frame: MapFrame, floor: Floor, kept: np.ndarray
) -> tuple[list[Excursion], np.ndarray]:
    """The ``passes``, each driven on the way between two cells where that drives less, and
    ``kept`` with both cells of each carrying move marked (no shortcut may skip them)."""
    codes = np.frombuffer(plan.codes, dtype=np.uint8)
    kept = kept.copy()
    if len(codes) < 2:
        return passes, kept
    centres = floor.from_map(frame.centres(plan.xy))
    # Move ``p`` runs from position p to p + 1.
    free = codes[1:] < _BACKTRACK
    joined = list(passes)
    for number, trip in enumerate(passes):
        moves = np.flatnonzero(free)
        found = _join(trip, centres[moves], centres[moves + 1], centres, floor, frame.cell_size)
        if found is None:
            continue
        which, excursion = found
        move = int(moves[which])
        joined[number] = Excursion(move, excursion.xy, excursion.kinds, rejoin=move + 1)
        free[max(0, move - 1) : move + 2] = False
        kept[move : move + 2] = True
    return joined, kept


def joined_on_shortcuts(
    passes: list[Excursion],
    shortcuts: list[Excursion],
    plan: Plan,
    frame: MapFrame,
    floor: Floor,
) -> tuple[list[Excursion], list[Excursion]]:
    """The ``passes`` still driven out and back, each driven instead on the way along one of
    the ``shortcuts`` where that drives less (the shortcut then dropped)."""
    centres = floor.from_map(frame.centres(plan.xy))
    free = [which for which, shortcut in enumerate(shortcuts) if shortcut.rejoin is not None]
    joined = list(passes)
    dropped = set()
    for number, trip in enumerate(passes):
        if not free:
            break
        starts = np.array([shortcuts[which].after for which in free])
        stops = np.array([shortcuts[which].resumes for which in free])
        found = _join(trip, centres[starts], centres[stops], centres, floor, frame.cell_size)
        if found is None:
            continue
        index, excursion = found
        which = free.pop(index)
        hop = shortcuts[which]
        joined[number] = Excursion(hop.after, excursion.xy, excursion.kinds, rejoin=hop.rejoin)
        dropped.add(which)
    left = [hop for which, hop in enumerate(shortcuts) if which not in dropped]
    return joined, left


def _join(
    trip: Excursion,
    here: np.ndarray,
    there: np.ndarray,
    centres: np.ndarray,
    floor: Floor,
    cell: float,
) -> tuple[int, Excursion] | None:
    """The leg (of those from ``here[k]`` to ``there[k]``, floor metres) that carries the pass
    ``trip`` for the least detour, and the pass driven along it (from ``here[k]``, its poses
    ending on ``there[k]``); ``None`` when none clear drives less than the pass out and back."""
    if trip.rejoin is not None or len(here) == 0:
        return None
    edges = np.flatnonzero(trip.kinds == _EDGE_CODE)
    if len(edges) < 2:
        return None
    # From the link's end (the pass's first pose, reached by the link) to its last pose.
    edge = floor.from_map(trip.xy[max(0, edges[0] - 1) : edges[-1] + 1])
    old = _length(np.concatenate((centres[[trip.after]], floor.from_map(trip.xy))))
    found = _best_join(edge, here, there, floor, cell, old)
    if found is None:
        return None
    leg, drive = found
    kinds = np.full(len(drive) + 2, _EDGE_CODE, dtype=np.uint8)
    kinds[0] = kinds[1] = kinds[-1] = _LINK_CODE  # reached by the lines from and to the cells
    points, kinds = densified(np.concatenate((here[[leg]], drive, there[[leg]])), kinds, cell)
    return leg, Excursion(trip.after, floor.to_map(points[1:]), kinds[1:])


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


def _best_join(
    edge: np.ndarray,
    here: np.ndarray,
    there: np.ndarray,
    floor: Floor,
    cell: float,
    old: float,
) -> tuple[int, np.ndarray] | None:
    """The leg and the pass's poses (rotated, or reversed) of the least drive, if any clear
    one drives less than ``old`` metres; ``None`` else."""
    low, high = edge.min(axis=0) - NEAR * cell, edge.max(axis=0) + NEAR * cell
    near = np.all((here >= low) & (here <= high), axis=1)
    near &= np.all((there >= low) & (there <= high), axis=1)
    legs = np.flatnonzero(near)
    if len(legs) == 0:
        return None
    start, stop = here[legs], there[legs]
    step = np.hypot(*(stop - start).T)
    entries, exits, runs, drive_of = _ways_through(edge)
    # The drive beyond the move's, leg by way, in blocks of legs (a long ring has many ways).
    block = max(1, _BLOCK // len(runs))
    found_rows, found_columns, found_extra = [], [], []
    for first in range(0, len(legs), block):
        part = slice(first, first + block)
        out = np.hypot(*(start[part, None] - entries[None]).transpose(2, 0, 1))
        on = np.hypot(*(stop[part, None] - exits[None]).transpose(2, 0, 1))
        extra = out + on + runs[None] - step[part, None]
        order = np.argsort(extra, axis=None, kind="stable")[:TRIES]
        rows, columns = np.unravel_index(order, extra.shape)
        found_rows.append(rows + first)
        found_columns.append(columns)
        found_extra.append(extra[rows, columns])
    costs = np.concatenate(found_extra)
    order = np.argsort(costs, kind="stable")[:TRIES]
    rows, columns = np.concatenate(found_rows)[order], np.concatenate(found_columns)[order]
    cheaper = costs[order] < old - 1e-9
    rows, columns = rows[cheaper], columns[cheaper]
    if len(rows) == 0:
        return None
    clear = segments_clear(floor, start[rows], entries[columns], floor.robot_radius)
    clear &= segments_clear(floor, exits[columns], stop[rows], floor.robot_radius)
    if not clear.any():
        return None
    pick = int(np.flatnonzero(clear)[0])
    return int(legs[rows[pick]]), drive_of(int(columns[pick]))


def _ways_through(
    edge: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Callable[[int], np.ndarray]]:
    """The ways to drive the pass ``edge``: their first and last poses, metres, and a function
    giving the poses of way ``k``.  An open pass either way; a ring (its last pose its first)
    from any sample once round, or round to the sample before it either way (the one piece
    left out lies beside the lines from and to the cells, and the spurs sweep what they
    leave)."""
    if len(edge) < 3 or float(np.hypot(*(edge[0] - edge[-1]))) >= 1e-9:
        run = _length(edge)
        ways = (edge, edge[::-1])
        return (
            np.stack((edge[0], edge[-1])),
            np.stack((edge[-1], edge[0])),
            np.array([run, run]),
            lambda k: ways[k],
        )
    ring = edge[:-1]
    count = len(ring)
    pieces = np.hypot(*(np.roll(ring, -1, axis=0) - ring).T)  # piece k: sample k to k + 1
    whole = float(pieces.sum())
    samples = np.arange(count)
    # Way 3k: from sample k once round; 3k + 1: forward to k - 1; 3k + 2: backward to k + 1.
    entries = np.repeat(ring, 3, axis=0)
    exits = np.stack((ring, ring[(samples - 1) % count], ring[(samples + 1) % count]), axis=1)
    runs = np.stack(
        (np.full(count, whole), whole - pieces[(samples - 1) % count], whole - pieces), axis=1
    )

    def drive_of(way: int) -> np.ndarray:
        first, kind = divmod(way, 3)
        order = (first + np.arange(count + 1)) % count
        if kind == 1:
            order = order[:-1]
        elif kind == 2:
            order = order[::-1][:-1]
        return ring[order]

    return entries, exits.reshape(-1, 2), runs.reshape(-1), drive_of
