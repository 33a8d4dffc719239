"""Shortcuts: straight lines instead of a backtrack's cell moves, where they keep the radius.

A backtrack drives over covered cells, one cell move at a time, to reach
the next uncovered one: a staircase where a robot that follows metric
waypoints could drive a straight line.  Each run of backtrack moves is
pulled taut, greedily: from a pose, the farthest later pose of the run
(at most :data:`LOOKAHEAD` positions on) that a straight line reaches
keeping the robot radius (:func:`~ccpp_tui.floor.placement.segments_clear`)
is the next.  The positions an excursion leaves from, and the first visits
of cells (where later excursions may leave from), are kept.

A shortcut is an :class:`~ccpp_tui.floor.route.Excursion` that rejoins the
path further on; the floor its skipped moves swept is swept again by the
spurs (:mod:`~ccpp_tui.floor.slivers`) where nothing else does.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.floor.model import Floor
from ccpp_tui.floor.placement import segments_clear
from ccpp_tui.floor.route import EXCURSION_KINDS, LINK, Excursion, densified
from ccpp_tui.maps.grid import MapFrame
from ccpp_tui.planner import Plan

_LINK_CODE = EXCURSION_KINDS.index(LINK)
#: Positions a shortcut may skip ahead at most (a longer one is rarely clear of everything).
LOOKAHEAD = 16
#: The path's move codes of a backtrack (the plan's kinds 2 and 3).
_BACKTRACK = 2


def backtrack_shortcuts(
    plan: Plan, frame: MapFrame, floor: Floor, kept: np.ndarray
) -> list[Excursion]:
    """The shortcuts of the plan's backtracks; ``kept`` marks the path positions to keep."""
    codes = np.frombuffer(plan.codes, dtype=np.uint8)
    count = len(codes)
    if count < 3:
        return []
    # A pose may be skipped when it is reached by a backtrack move, is not kept, and the move
    # on from it is a backtrack too (the run's last pose, where the plan goes on, stays).
    skippable = np.zeros(count, dtype=bool)
    skippable[1:-1] = (codes[1:-1] >= _BACKTRACK) & (codes[2:] >= _BACKTRACK) & ~kept[1:-1]
    if not skippable.any():
        return []
    centres = floor.from_map(frame.centres(plan.xy))
    # Each stretch of skippable poses, with the pose before and after it.
    edges = np.diff(np.concatenate(([0], skippable.astype(np.int8), [0])))
    firsts = np.flatnonzero(edges == 1) - 1
    lasts = np.flatnonzero(edges == -1)
    hops = _pulled(centres, firsts, lasts, floor)
    shortcuts = []
    for start, stop in hops:
        points = np.stack((centres[start], centres[stop]))
        kinds = np.full(2, _LINK_CODE, dtype=np.uint8)
        points, kinds = densified(points, kinds, frame.cell_size)
        shortcuts.append(Excursion(start, floor.to_map(points[1:]), kinds[1:], rejoin=stop))
    return shortcuts


def _pulled(
    centres: np.ndarray, firsts: np.ndarray, lasts: np.ndarray, floor: Floor
) -> list[tuple[int, int]]:
    """The hops ``(from, to)`` of positions, each skipping at least one, that pull every stretch
    ``firsts[k]..lasts[k]`` taut; every stretch takes one greedy step a round, all at once."""
    hops = []
    at = firsts.copy()
    while len(at):
        reach = np.minimum(lasts - at, LOOKAHEAD)
        owner = np.repeat(np.arange(len(at)), reach)
        ahead = np.arange(len(owner)) - np.repeat(np.cumsum(reach) - reach, reach) + 1
        targets = at[owner] + ahead
        clear = segments_clear(floor, centres[at[owner]], centres[targets], floor.robot_radius)
        # The farthest clear target of each stretch (the next position is always clear: it
        # is a cell move of the plan).
        farthest = at + 1
        np.maximum.at(farthest, owner[clear], targets[clear])
        for start, stop in zip(at.tolist(), farthest.tolist(), strict=True):
            if stop > start + 1:
                hops.append((start, stop))
        going = farthest < lasts
        at, lasts = farthest[going], lasts[going]
    return hops
