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
from dataclasses import dataclass

import numpy as np
import shapely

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
    # Move ``p`` runs from position p to p + 1; a move next to a carrying one carries none.
    moves = np.flatnonzero(codes[1:] < _BACKTRACK)
    carried = _carried(passes, moves, moves + 1, centres, floor, frame.cell_size, 1)
    joined = list(passes)
    for number, (leg, excursion) in carried.items():
        move = int(moves[leg])
        joined[number] = Excursion(move, excursion.xy, excursion.kinds, rejoin=move + 1)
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
    hops = [which for which, shortcut in enumerate(shortcuts) if shortcut.rejoin is not None]
    starts = np.array([shortcuts[which].after for which in hops], dtype=np.intp)
    stops = np.array([shortcuts[which].resumes for which in hops], dtype=np.intp)
    carried = _carried(passes, starts, stops, centres, floor, frame.cell_size, 0)
    joined = list(passes)
    dropped = set()
    for number, (leg, excursion) in carried.items():
        hop = shortcuts[hops[leg]]
        joined[number] = Excursion(hop.after, excursion.xy, excursion.kinds, rejoin=hop.rejoin)
        dropped.add(hops[leg])
    left = [hop for which, hop in enumerate(shortcuts) if which not in dropped]
    return joined, left


def _carried(
    passes: list[Excursion],
    starts: np.ndarray,
    stops: np.ndarray,
    centres: np.ndarray,
    floor: Floor,
    cell: float,
    spread: int,
) -> dict[int, tuple[int, Excursion]]:
    """Which leg (from position ``starts[k]`` to ``stops[k]``) carries which pass still driven
    out and back, and the pass driven along it: each pass, in order, on its cheapest clear
    leg not taken (a leg taken takes the ``spread`` legs on either side too).  The lines of
    every pass's candidates are tested for the robot radius at once."""
    if len(starts) == 0:
        return {}
    here, there = centres[starts], centres[stops]
    tree = shapely.STRtree(np.asarray(shapely.points(here)))
    options = [
        _options(trip, here, there, tree, centres, floor, cell) if trip.rejoin is None else None
        for trip in passes
    ]
    found = [option for option in options if option is not None]
    if not found:
        return {}
    legs = np.concatenate([option.legs for option in found])
    entries = np.concatenate([option.entries for option in found])
    exits = np.concatenate([option.exits for option in found])
    clear = segments_clear(floor, here[legs], entries, floor.robot_radius)
    clear &= segments_clear(floor, exits, there[legs], floor.robot_radius)
    taken = np.zeros(len(starts), dtype=bool)
    carried = {}
    offset = 0
    for number, option in enumerate(options):
        if option is None:
            continue
        count = len(option.legs)
        for slot in np.flatnonzero(clear[offset : offset + count]).tolist():
            leg = int(option.legs[slot])
            if taken[leg]:
                continue
            taken[max(0, leg - spread) : leg + spread + 1] = True
            drive = option.drive_of(int(option.ways[slot]))
            kinds = np.full(len(drive) + 2, _EDGE_CODE, dtype=np.uint8)
            kinds[0] = kinds[1] = kinds[-1] = _LINK_CODE  # reached by the lines to and from
            points, kinds = densified(
                np.concatenate((here[[leg]], drive, there[[leg]])), kinds, cell
            )
            trip = passes[number]
            carried[number] = (leg, Excursion(trip.after, floor.to_map(points[1:]), kinds[1:]))
            break
        offset += count
    return carried


@dataclass(frozen=True)
class _Options:
    """A pass's cheapest legs and ways, cheapest first: the leg, the way, where the way
    enters and leaves the pass, and the poses of a way."""

    legs: np.ndarray
    ways: np.ndarray
    entries: np.ndarray
    exits: np.ndarray
    drive_of: Callable[[int], np.ndarray]


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


def _options(
    trip: Excursion,
    here: np.ndarray,
    there: np.ndarray,
    tree: shapely.STRtree,
    centres: np.ndarray,
    floor: Floor,
    cell: float,
) -> _Options | None:
    """The :data:`TRIES` cheapest ways to drive the pass on a leg from ``here[k]`` to
    ``there[k]`` that enter it near the leg's start and leave it near its end and drive less
    than the pass out and back and the leg (``tree`` holds the legs' starts); ``None`` when
    there are none."""
    edges = np.flatnonzero(trip.kinds == _EDGE_CODE)
    if len(edges) < 2:
        return None
    # From the link's end (the pass's first pose, reached by the link) to its last pose.
    edge = floor.from_map(trip.xy[max(0, edges[0] - 1) : edges[-1] + 1])
    old = _length(np.concatenate((centres[[trip.after]], floor.from_map(trip.xy))))
    entries, exits, runs, drive_of = _ways_through(edge)
    reach = NEAR * cell
    way_of, leg_of = tree.query(np.asarray(shapely.points(entries)), "dwithin", distance=reach)
    out = np.hypot(*(here[leg_of] - entries[way_of]).T)
    on = np.hypot(*(there[leg_of] - exits[way_of]).T)
    step = np.hypot(*(there[leg_of] - here[leg_of]).T)
    costs = out + on + runs[way_of] - step
    near = (on <= reach) & (costs < old - 1e-9)
    leg_of, way_of, costs = leg_of[near], way_of[near], costs[near]
    if len(costs) == 0:
        return None
    order = np.argsort(costs, kind="stable")[:TRIES]
    legs, ways = leg_of[order], way_of[order]
    return _Options(legs, ways, entries[ways], exits[ways], drive_of)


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
