"""The drive planner: lane sweeps and the other planners' paths, the least drive time, improved.

See the package's docstring for the rules; this module plans every candidate
path, picks by the robot model's drive time, and polishes the finalists.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from functools import partial

import numpy as np

from ccpp_tui.planner.boustrophedon import boustrophedon_path
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.drive.costs import path_turns
from ccpp_tui.planner.drive.improve import improve
from ccpp_tui.planner.drive.lanes import SWEEPS, lane_sweep
from ccpp_tui.planner.drive.reverse import REVERSE_ROUNDS, reverse_for_turns
from ccpp_tui.planner.flat import COVERED, FREE, FlatMap
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.stepping import PathPlanner
from ccpp_tui.planner.wavefront import wavefront_path


class DrivePlanner(PathPlanner):
    """Lane sweeps with pockets first, or another planner's path: the least drive time, improved."""

    def compute_path(self, flat: FlatMap, origin: int) -> np.ndarray:
        robot = self.robot
        seconds = partial(path_seconds, robot=robot)
        # The first sweep learns how many cells there are to cover; the others
        # stop when they have, without a last search through the whole map.
        # The first stops so too when every free cell is reachable (most maps).
        free = flat.initial == FREE
        to_cover = int(np.count_nonzero(free)) - int(free.flat[origin])
        # Only the best path of each kind so far is kept (the first on a tie,
        # as min() takes it): a path of a large map is tens of megabytes.
        best_sweep, best_sweep_seconds = None, math.inf
        for sweep in SWEEPS:
            path, to_cover = lane_sweep(flat, origin, sweep, to_cover)
            path_time = seconds(path)  # a pass over the path: once
            if path_time < best_sweep_seconds:
                best_sweep, best_sweep_seconds = path, path_time
            del path
        # The other complete planners' paths: on a robot that turns quickly
        # (or a map where lanes do not pay) a path with fewer moves wins.
        best_other, best_other_seconds = None, math.inf
        for baseline in (boustrophedon_path, wavefront_path, paper_path):
            # A copy, so that a walk's spare room is not kept with it.
            path = np.array(baseline(flat, origin, self.order), dtype=np.int64)
            path_time = seconds(path)
            if path_time < best_other_seconds:
                best_other, best_other_seconds = path, path_time
            del path
        assert best_sweep is not None and best_other is not None
        # The improvement pass gains more on lanes than on the others: when
        # another path is ahead before it, both are improved.
        finalists = [best_sweep]
        if best_other_seconds < best_sweep_seconds:
            finalists.append(best_other)
        del best_sweep, best_other
        return min((polish(flat, path, robot) for path in finalists), key=seconds)


def paper_path(flat: FlatMap, origin: int, order: str) -> np.ndarray:
    """The paper's planner's path (``ccost``) from ``origin`` in ``order``, as flat indices."""
    covered = (flat.initial == COVERED)[1:-1, 1:-1]
    planner = CCostPlanner(flat.grid, flat.cell(origin), order, covered if covered.any() else None)
    planner.advance(sys.maxsize)  # to the end, without the plan run() would build
    xy = planner.path_xy()
    flat_path: np.ndarray = (xy[:, 1] + 1) * flat.pw + xy[:, 0] + 1
    return flat_path


def polish(flat: FlatMap, path: np.ndarray, robot: RobotModel) -> np.ndarray:
    """``path`` through the improvement pass, then stretches reversed where that saves turns."""
    path = improve(flat, path, robot)
    for _ in range(REVERSE_ROUNDS):
        reversed_path = reverse_for_turns(path, flat.pw, flat.size)
        if reversed_path is path:
            break
        path = reversed_path
    return path


def path_seconds(path: Sequence[int] | np.ndarray, robot: RobotModel) -> float:
    """Seconds ``robot`` takes along ``path`` (flat indices), turns counted as count_turns does."""
    turns = path_turns(np.ascontiguousarray(path, dtype=np.int64))
    return robot.drive_seconds(len(path) - 1, int(turns))
