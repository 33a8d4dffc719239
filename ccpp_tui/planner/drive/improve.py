"""The drive planner's improvement pass: sweeps reached by a trip moved to where the path passed."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ccpp_tui.planner.drive.improve_kernel import improve_path
from ccpp_tui.planner.flat import BLOCKED, COVERED, FlatMap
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
