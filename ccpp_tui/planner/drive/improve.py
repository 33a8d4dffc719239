"""The drive planner's improvement pass: sweeps reached by a trip moved to where the path passed."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner.drive.costs import path_turns
from ccpp_tui.planner.drive.improve_kernel import improve_path
from ccpp_tui.planner.flat import BLOCKED, COVERED, FlatMap
from ccpp_tui.planner.kernels import warm_up_apart
from ccpp_tui.planner.metrics import RobotModel


def improve(flat: FlatMap, path: Sequence[int] | np.ndarray, robot: RobotModel) -> np.ndarray:
    """The local improvement pass: move sweeps reached by a trip to where the path passed by.

    The path is a chain of sweeps (first visits) joined by backtracking
    trips over covered ground.  A sweep ``S`` reached by a trip often lies
    beside ground the path covered long before; then driving ``S`` as a
    detour from that earlier pass (there, round ``S``, and back, in either
    direction) and joining the cells before and after ``S`` by a shortest
    path costs less than the two trips.  Every cell stays on the path, so the
    plan stays complete; a move is made only when it saves drive time under
    ``robot``, and moves that touch the same stretch of path are not combined.
    A few rounds, each O(moves) plus small searches round the moved sweeps
    (:func:`~ccpp_tui.planner.drive.improve_kernel.improve_path`, compiled).
    Lower bounds on a detour's and a bridge's cost skip, before any routing,
    the moves that cannot pay; a later round looks only at the trips near
    what the round before changed; bridges, over cells that never change,
    are remembered from round to round.
    """
    improved: np.ndarray = improve_path(
        np.ascontiguousarray(path, dtype=np.int64),
        (flat.initial.ravel() != BLOCKED).view(np.uint8),
        (flat.initial == COVERED).ravel(),
        flat.pw,
        robot.cell_size / robot.speed,
        robot.turn_seconds,
    )
    return improved


@warm_up_apart
def _compile() -> int:
    # The pass compiles longest of all and calls no planner's kernels, so a
    # path made by hand warms it up: a trip and a revisit round a pillar.
    flat = FlatMap(Grid.from_rows(["....", ".#..", "...."]))
    cells = [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2)]
    cells += [(2, 2), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    path = np.array([flat.index(cell) for cell in cells], dtype=np.int64)
    return path_turns(improve(flat, path, RobotModel(turn_seconds=4.0)))
