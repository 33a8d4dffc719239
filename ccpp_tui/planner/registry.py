"""Every coverage planner by name: ``--planner NAME`` and every list of planners come from here.

The CLI commands, the app, the bench and ``ccpp-tui compare`` ask this
module for the names and build planners through :func:`create`; none of them
lists planners by hand.  Every planner has the stepping interface of
:class:`Planner` and hands back the same :class:`~ccpp_tui.planner.Plan`.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import DEFAULT_ORDER, Planner
from ccpp_tui.planner.boustrophedon import BoustrophedonPlanner
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.drive import DrivePlanner
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.plan import Plan
from ccpp_tui.planner.spiral_stc import SpiralSTCPlanner
from ccpp_tui.planner.wavefront import WavefrontPlanner

#: builds a planner: (map, start, direction order, robot model, pre-covered mask)
Factory = Callable[[Grid, Cell | None, str, RobotModel, np.ndarray | None], Planner]


@dataclass(frozen=True)
class PlannerInfo:
    """One planner: its name, what it is, where it comes from."""

    name: str
    summary: str
    source: str
    factory: Factory
    #: covers every cell reachable from the start
    complete: bool
    #: plans by the C-costs of Gajjar et al., so the app's cost overlay explains its choices
    uses_costs: bool


def _paper(
    grid: Grid, start: Cell | None, order: str, robot: RobotModel, covered: np.ndarray | None
) -> Planner:
    # The paper's planner plans for coverage alone: the robot model does not enter.
    return CCostPlanner(grid, start, order, covered)


PLANNERS: dict[str, PlannerInfo] = {
    info.name: info
    for info in (
        PlannerInfo(
            "ccost",
            "the paper's C-cost rule: highest-cost neighbour first, BFS backtracking",
            "Gajjar, Bhadani, Dutta and Rastogi, IEEE RTEICT 2017",
            _paper,
            complete=True,
            uses_costs=True,
        ),
        PlannerInfo(
            "drive",
            "the least drive time of lane sweeps and the other planners' paths, improved",
            "this project; builds on Gajjar et al. and Choset's boustrophedon",
            DrivePlanner,
            complete=True,
            uses_costs=True,
        ),
        PlannerInfo(
            "boustrophedon",
            "first uncovered neighbour in direction order, BFS to the nearest at a dead end",
            "BA*, Viet, Dang, Laskar and Chung, Applied Intelligence 2013",
            BoustrophedonPlanner,
            complete=True,
            uses_costs=False,
        ),
        PlannerInfo(
            "wavefront",
            "descend a distance transform from the farthest cell, goal last",
            "Zelinsky, Jarvis, Byrne and Yuta, ICAR 1993 (PythonRobotics WavefrontCPP)",
            WavefrontPlanner,
            complete=True,
            uses_costs=False,
        ),
        PlannerInfo(
            "spiral-stc",
            "Spiral STC round a spanning tree of free 2x2 blocks; other cells uncovered",
            "Gabriely and Rimon, Annals of Mathematics and AI 2001",
            SpiralSTCPlanner,
            complete=False,
            uses_costs=False,
        ),
    )
}

DEFAULT_PLANNER = "ccost"


def planner_names() -> list[str]:
    return list(PLANNERS)


def planner_info(name: str) -> PlannerInfo:
    """The planner called ``name``; raises ValueError naming the choices."""
    try:
        return PLANNERS[name]
    except KeyError:
        raise ValueError(f"unknown planner {name!r}: choose from {', '.join(PLANNERS)}") from None


def create(
    name: str,
    grid: Grid,
    start: Cell | None = None,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
    covered: np.ndarray | None = None,
) -> Planner:
    """A planner called ``name`` over ``grid``; batch planners plan here, ready to step."""
    return planner_info(name).factory(grid, start, order, robot or RobotModel(), covered)


def plan_with(
    name: str,
    grid: Grid,
    start: Cell | None = None,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
) -> Plan:
    """Plan ``grid`` to the end with the planner ``name``; ``stats.seconds`` is all of it.

    The plan is built once (``run()`` would build one without ``robot``):
    at 4096x4096 its coordinates and turn count take a second.
    """
    began = time.perf_counter()
    planner = create(name, grid, start, order, robot)
    planner.advance(sys.maxsize)
    plan = planner.plan(robot=robot)
    seconds = time.perf_counter() - began
    return replace(plan, stats=replace(plan.stats, seconds=seconds))
