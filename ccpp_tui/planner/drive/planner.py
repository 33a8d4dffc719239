"""The drive planner: lane sweeps and the other planners' paths, the least drive time, improved.

See the package's docstring for the rules; this module plans every candidate
path, picks by the robot model's drive time, and polishes the finalists.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ccpp_tui.planner.boustrophedon import boustrophedon_path
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.drive.improve import improve
from ccpp_tui.planner.drive.lanes import SWEEPS, lane_sweep
from ccpp_tui.planner.drive.reverse import REVERSE_ROUNDS, reverse_for_turns
from ccpp_tui.planner.flat import COVERED, FREE, FlatMap
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.stepping import PathPlanner
from ccpp_tui.planner.wavefront import wavefront_path


class DrivePlanner(PathPlanner):
    """Lane sweeps with pockets first, or another planner's path: the least drive time, improved."""

    def compute_path(self, flat: FlatMap, origin: int) -> list[int]:
        robot = self.robot
        # The first sweep learns how many cells there are to cover; the others
        # stop when they have, without a last search through the whole map.
        # The first stops so too when every free cell is reachable (most maps).
        free = flat.initial == FREE
        to_cover = int(np.count_nonzero(free)) - int(free.flat[origin])
        sweeps = []
        for sweep in SWEEPS:
            path, to_cover = lane_sweep(flat, origin, sweep, to_cover)
            sweeps.append(path)
        # The other complete planners' paths: on a robot that turns quickly
        # (or a map where lanes do not pay) a path with fewer moves wins.
        others = []
        for baseline in (boustrophedon_path, wavefront_path, paper_path):
            others.append(np.asarray(baseline(flat, origin, self.order)).tolist())
        seconds = partial(path_seconds, robot=robot)
        best_sweep = min(sweeps, key=seconds)
        best_other = min(others, key=seconds)
        # The improvement pass gains more on lanes than on the others: when
        # another path is ahead before it, both are improved.
        finalists = [best_sweep]
        if seconds(best_other) < seconds(best_sweep):
            finalists.append(best_other)
        return min((polish(flat, path, robot) for path in finalists), key=seconds)


def paper_path(flat: FlatMap, origin: int, order: str) -> list[int]:
    """The paper's planner's path (``ccost``) from ``origin`` in ``order``, as flat indices."""
    covered = (flat.initial == COVERED)[1:-1, 1:-1]
    planner = CCostPlanner(flat.grid, flat.cell(origin), order, covered if covered.any() else None)
    planner.run()
    xy = planner.path_xy()
    flat_path: list[int] = ((xy[:, 1] + 1) * flat.pw + xy[:, 0] + 1).tolist()
    return flat_path


def polish(flat: FlatMap, path: list[int], robot: RobotModel) -> list[int]:
    """``path`` through the improvement pass, then stretches reversed where that saves turns."""
    path = improve(flat, path, robot)
    for _ in range(REVERSE_ROUNDS):
        reversed_path = reverse_for_turns(path, flat.pw, flat.size)
        if reversed_path is path:
            break
        path = reversed_path
    return path


def path_seconds(path: list[int], robot: RobotModel) -> float:
    """Seconds ``robot`` takes along ``path`` (flat indices), turns counted as count_turns does."""
    step = np.diff(np.asarray(path, dtype=np.intp))
    turns = np.count_nonzero(step[1:] != step[:-1]) + np.count_nonzero(step[1:] == -step[:-1])
    return robot.drive_seconds(len(path) - 1, int(turns))
