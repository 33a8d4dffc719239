"""Sharing out what is left to cover among the robots still running, from where each one stands.

When a robot of a running fleet fails (or one comes back), the fleet's plan no
longer holds: the cells nobody has covered yet are divided again among the
robots that can take them.  The division grows a region from each robot's
cell, a breadth-first layer at a time over the free cells of the known map
(covered ones too: they join the regions as ground to cross), and the robot
with the fewest cells left to cover in its region grows next, by a layer or,
where a layer holds more, by :data:`TURNS`-th of a mean share of it, spread
along its front.  It is the multi-source region growing by travel distance of
:mod:`ccpp_tui.fleet.territories` (after the balanced growth of Kapoutsis et
al.'s DARP, J. Intelligent & Robotic Systems 2017), counting only the cells
still to cover: each region is connected and holds its robot, and the shares
of the cells left are even to within that where the map lets them be.  A
robot's drive time is mostly its cells, so even shares are even times.

A share is the cells still to cover in a region; the robot's replan
(:func:`ccpp_tui.robot.coverage.replan_rest`) covers them and may drive over
the rest of its region, or others', between them.  Cost: O(cells) for the cells
entered, plus the fronts looked at again after a part of a layer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ccpp_tui.fleet.territories import PaddedMap
from ccpp_tui.maps.grid import Cell, Grid

#: turns a mean share takes at least: a turn grows a region by at most 1/TURNS of one
TURNS = 64

#: no robot: a cell no running robot can reach, or one not left to cover
NOBODY = -1


def share_out(grid: Grid, positions: Sequence[Cell | None], left: np.ndarray) -> np.ndarray:
    """Each cell of ``left`` given to a robot: its index in ``positions``, or :data:`NOBODY`.

    ``positions`` holds where each robot stands, ``None`` for a robot that
    takes no share (a failed one); two robots may not stand on one cell.
    ``left`` is the ``(height, width)`` mask of the cells to share.  A cell of
    ``left`` that no robot can reach over the free cells of ``grid`` stays
    :data:`NOBODY`.  The result has ``left``'s shape.
    """
    padded = PaddedMap(grid)
    wanted = np.zeros(padded.free.shape, dtype=bool)
    padded.unpadded(wanted)[...] = left & ~grid.blocked
    region = np.full(padded.free.shape, NOBODY, dtype=np.int32)
    fronts: dict[int, np.ndarray] = {}
    counts: dict[int, int] = {}
    for robot, cell in enumerate(positions):
        if cell is None:
            continue
        origin = padded.index(cell)
        region[origin] = robot
        fronts[robot] = np.array([origin], dtype=np.intp)
        counts[robot] = int(wanted[origin])
    steps = padded.steps
    pick = max(1, -(-int(np.count_nonzero(wanted)) // (max(1, len(fronts)) * TURNS)))
    spread = np.random.default_rng(0)
    while fronts:
        robot = min(fronts, key=lambda each: (counts[each], each))
        front = fronts[robot]
        around = (front[:, None] + steps).ravel()
        grown = np.unique(around[padded.free[around] & (region[around] == NOBODY)])
        if not len(grown):
            del fronts[robot]
            continue
        to_cover = np.flatnonzero(wanted[grown])
        if len(to_cover) > pick:
            # Part of the layer: the rest stays open, to this robot or another.
            # Spread along the whole front (a part taken in index order would
            # race along a row and wall the neighbours in), repeatably.
            chosen = spread.choice(to_cover, size=pick, replace=False)
            grown = np.concatenate([grown[~wanted[grown]], grown[chosen]])
            front = np.concatenate([front, grown])
        else:
            front = grown
        region[grown] = robot
        counts[robot] += min(len(to_cover), pick)
        fronts[robot] = front
    labels: np.ndarray = padded.unpadded(np.where(wanted, region, NOBODY)).astype(np.int32)
    return labels
