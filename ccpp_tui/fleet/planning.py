"""Planning K robots over one map for the least makespan: divide, plan each, even out, clock.

1. The starts' component is divided into K connected territories of even
   size (:func:`~ccpp_tui.fleet.territories.divide`), three ways on maps up
   to :data:`SHAPE_TRIAL_CELLS` cells (:data:`SHAPES`: by travel distance,
   tall, wide); the division whose plans (step 2) end first is kept.
2. Each robot's territory is covered by the chosen planner from the
   registry, from the robot's start, with the other territories handed to it
   as covered ground: it may drive over them (to reach a part of its own by
   a shorter way) but never needs to cover them.  The planner sees only the
   territory's bounding box, so planning K territories costs about what
   planning the whole map once does.
3. The planned drive times say how long each territory takes a cell; the
   territories are divided again with sizes that would even those times out
   (fewer cells where a cell takes longer), and planned again, for up to
   :data:`ROUNDS` rounds; the division with the least makespan is kept.
   Then, on maps up to :data:`SHAPE_TRIAL_CELLS` cells, boundary moves lower
   the largest territory's planned drive time a cell at a time
   (:func:`_lower_the_largest`).
4. The fleet's clock (:mod:`ccpp_tui.fleet.schedule`) adds the waits that
   keep the robots apart where one crosses another's ground.  Should waiting
   not do (a robot parked where another must pass), the robot that strayed
   onto the other's ground is planned again inside its own territory alone,
   which no other robot's plan needs to enter, until the clock works out.

With one robot the plan is the planner's plan of the whole map, unchanged.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ccpp_tui.fleet.plan import FleetPlan, RobotPlan
from ccpp_tui.fleet.schedule import Clock, Deadlock, plan_waits
from ccpp_tui.fleet.territories import divide, movable_cells, reachable
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import DEFAULT_ORDER
from ccpp_tui.planner.metrics import PlanStats, RobotModel
from ccpp_tui.planner.plan import Plan
from ccpp_tui.planner.registry import create, plan_with

#: the planner a fleet plans with unless told otherwise: the makespan is a drive time
FLEET_PLANNER = "drive"

#: divisions tried at most (the first even by cells, then by planned drive time)
ROUNDS = 4

#: a makespan within this share of the mean drive time is balanced enough to stop
BALANCED = 0.01

#: the most robots in one fleet
MAX_ROBOTS = 64

#: the growth step costs (north-south, east-west) the first division tries: travel
#: distance, tall territories and wide ones (lanes along a territory turn less)
SHAPES = ((1, 1), (1, 3), (3, 1))

#: on maps with more reachable cells only travel distance is tried, and no boundary
#: moves, to keep the planning time near that of one robot's plan
SHAPE_TRIAL_CELLS = 100_000

#: boundary moves tried at most, and the cells they may plan again in all
MAX_TRIALS = 400
SEARCH_CELLS = 200_000

#: the cells the largest territory offers each neighbour before it gives up
OFFERS_PER_NEIGHBOUR = 3

#: planner moves between two looks at whether planning was cancelled
CANCEL_CHECK_MOVES = 20_000


class FleetCancelled(Exception):
    """Planning the fleet stopped because its ``cancelled()`` said so."""


def _never() -> bool:
    return False


def check_starts(grid: Grid, starts: Sequence[Cell]) -> np.ndarray:
    """The starts' component as a mask; raises ValueError for starts that cannot be a fleet's."""
    if not 1 <= len(starts) <= MAX_ROBOTS:
        raise ValueError(f"{len(starts)} robots; a fleet has 1 to {MAX_ROBOTS}")
    for cell in starts:
        if not grid.is_free(*cell):
            raise ValueError(f"start {cell} is not a free cell of the map")
    if len(set(starts)) < len(starts):
        raise ValueError("two robots start on one cell")
    component = reachable(grid, starts[0])
    for cell in starts[1:]:
        if not component[cell[1], cell[0]]:
            raise ValueError(f"start {cell} is not reachable from start {starts[0]}")
    return component


def plan_fleet(
    grid: Grid,
    starts: Sequence[Cell],
    planner: str = FLEET_PLANNER,
    order: str = DEFAULT_ORDER,
    robot: RobotModel | None = None,
    rounds: int = ROUNDS,
    cancelled: Callable[[], bool] = _never,
) -> FleetPlan:
    """Plan one robot from each of ``starts`` (see the module); ``stats.seconds`` is all of it.

    ``cancelled()`` is asked every :data:`CANCEL_CHECK_MOVES` moves of each
    territory's planning, and True stops it with :class:`FleetCancelled` (so
    quitting while a big map's fleet is planned in the background is quick).
    """
    began = time.perf_counter()
    robot = robot or RobotModel()
    component = check_starts(grid, starts)
    if len(starts) == 1:
        plan = plan_with(planner, grid, starts[0], order, robot)
        return _fleet(
            grid,
            planner,
            order,
            robot,
            [RobotPlan(1, plan, (), plan.stats.reachable)],
            component.astype(np.int32),
            component,
            began,
        )
    cells = int(np.count_nonzero(component))
    shapes = SHAPES if cells <= SHAPE_TRIAL_CELLS else SHAPES[:1]
    tried = [
        _tried(grid, starts, planner, order, robot, shape, None, cancelled) for shape in shapes
    ]
    best = min(tried, key=lambda trial: trial.makespan)
    latest = best
    for _ in range(max(1, rounds) - 1):
        if latest.balanced:
            break
        targets = _even_times(latest.territories, latest.paths)
        latest = _tried(grid, starts, planner, order, robot, latest.shape, targets, cancelled)
        if latest.makespan < best.makespan:
            best = latest
    territories, paths = best.territories, list(best.paths)
    if cells <= SHAPE_TRIAL_CELLS:
        trials = min(MAX_TRIALS, SEARCH_CELLS * len(starts) // (2 * cells))
        _lower_the_largest(
            grid, territories, starts, paths, planner, order, robot, trials, cancelled
        )
    plans = _scheduled(grid, territories, starts, paths, planner, order, robot, cancelled)
    return _fleet(grid, planner, order, robot, plans, territories + 1, component, began)


@dataclass(frozen=True)
class _Trial:
    """One division, planned (drive times without waits)."""

    shape: tuple[int, int]
    territories: np.ndarray
    paths: list[Plan]

    @property
    def makespan(self) -> float:
        return max(path.stats.drive_seconds for path in self.paths)

    @property
    def balanced(self) -> bool:
        times = [path.stats.drive_seconds for path in self.paths]
        return self.makespan <= (1 + BALANCED) * math.fsum(times) / len(times)


def _tried(
    grid: Grid,
    starts: Sequence[Cell],
    planner: str,
    order: str,
    robot: RobotModel,
    shape: tuple[int, int],
    targets: list[float] | None,
    cancelled: Callable[[], bool],
) -> _Trial:
    territories = divide(grid, starts, targets, shape)
    paths = [
        cover_territory(grid, territories, index, start, planner, order, robot, cancelled=cancelled)
        for index, start in enumerate(starts)
    ]
    return _Trial(shape, territories, paths)


def _even_times(territories: np.ndarray, paths: Sequence[Plan]) -> list[float]:
    """Territory sizes that would even out the drive times, at each one's time per cell.

    Halfway there (the geometric mean of the sizes and those): a territory's
    time per cell changes with its shape, so the full step overshoots.
    """
    cells = np.bincount(territories[territories >= 0], minlength=len(paths)).astype(np.float64)
    seconds = np.array([max(path.stats.drive_seconds, 1e-9) for path in paths])
    share = cells / seconds
    even = cells.sum() * share / share.sum()
    halfway = np.sqrt(cells * even)
    targets: list[float] = (halfway * cells.sum() / halfway.sum()).tolist()
    return targets


def _lower_the_largest(
    grid: Grid,
    territories: np.ndarray,
    starts: Sequence[Cell],
    paths: list[Plan],
    planner: str,
    order: str,
    robot: RobotModel,
    trials: int,
    cancelled: Callable[[], bool],
) -> None:
    """Boundary moves that lower the largest planned drive time, ``trials`` tried at most.

    The territory that takes longest offers a boundary cell (one it can give
    and stay connected, :func:`~ccpp_tui.fleet.territories.movable_cells`)
    to a neighbour, the quickest first; both are planned again, and the move
    stays if both now take less than it took.  Changes ``territories`` and
    ``paths`` in place; stops when no offer is taken.
    """
    times = [path.stats.drive_seconds for path in paths]
    while trials > 0:
        largest = max(range(len(times)), key=times.__getitem__)
        offers = movable_cells(grid, territories, starts, largest)
        taken = False
        for receiver in sorted(offers, key=times.__getitem__):
            for x, y in offers[receiver][:OFFERS_PER_NEIGHBOUR]:
                trials -= 1
                territories[y, x] = receiver
                giver, taker = (
                    cover_territory(
                        grid,
                        territories,
                        number,
                        starts[number],
                        planner,
                        order,
                        robot,
                        cancelled=cancelled,
                    )
                    for number in (largest, receiver)
                )
                if max(giver.stats.drive_seconds, taker.stats.drive_seconds) < times[largest]:
                    paths[largest], paths[receiver] = giver, taker
                    times[largest] = giver.stats.drive_seconds
                    times[receiver] = taker.stats.drive_seconds
                    taken = True
                    break
                territories[y, x] = largest
                if trials <= 0:
                    return
            if taken:
                break
        if not taken:
            return


def _scheduled(
    grid: Grid,
    territories: np.ndarray,
    starts: Sequence[Cell],
    paths: list[Plan],
    planner: str,
    order: str,
    robot: RobotModel,
    cancelled: Callable[[], bool],
) -> list[RobotPlan]:
    """The territories' paths with the waits of the fleet's clock (see the module)."""
    confined: set[int] = set()
    while True:
        try:
            waits = plan_waits([plan.xy for plan in paths], robot)
            break
        except Deadlock as deadlock:
            x, y = deadlock.cell
            owner = int(territories[y, x])
            stray = deadlock.waiting if deadlock.waiting != owner else deadlock.holding
            if stray in confined:  # cannot happen: a confined robot stays on its own ground
                raise
            confined.add(stray)
            paths[stray] = cover_territory(
                grid,
                territories,
                stray,
                starts[stray],
                planner,
                order,
                robot,
                confined=True,
                cancelled=cancelled,
            )
    clock = Clock.of(robot)
    sizes = np.bincount(territories[territories >= 0], minlength=len(starts))
    return [
        RobotPlan(
            index + 1,
            plan,
            tuple((position, clock.seconds(ticks)) for position, ticks in sorted(wait.items())),
            int(sizes[index]),
        )
        for index, (plan, wait) in enumerate(zip(paths, waits, strict=True))
    ]


def cover_territory(
    grid: Grid,
    territories: np.ndarray,
    index: int,
    start: Cell,
    planner: str,
    order: str,
    robot: RobotModel,
    confined: bool = False,
    cancelled: Callable[[], bool] = _never,
) -> Plan:
    """Robot ``index``'s plan of its territory, in the map's coordinates.

    The planner plans the territory's bounding box with the other cells in
    it as covered ground, or, ``confined``, as walls.  Raises
    :class:`FleetCancelled` when ``cancelled()`` says so.
    """
    own = territories == index
    ys, xs = np.nonzero(own)
    x0, x1, y0, y1 = int(xs.min()), int(xs.max()) + 1, int(ys.min()), int(ys.max()) + 1
    mine = own[y0:y1, x0:x1]
    blocked = grid.blocked[y0:y1, x0:x1] | (~mine if confined else False)
    box = Grid(blocked)
    others = ~mine & ~blocked
    began = time.perf_counter()
    stepper = create(
        planner, box, (start[0] - x0, start[1] - y0), order, robot, others if others.any() else None
    )
    # In slices rather than run(), to look at cancelled() between them.
    while stepper.advance(CANCEL_CHECK_MOVES):
        if cancelled():
            raise FleetCancelled
    part = stepper.plan(robot=robot)
    xy = part.xy + np.array([x0, y0], dtype=part.xy.dtype)
    visited = np.zeros_like(mine)
    visited[part.xy[:, 1], part.xy[:, 0]] = True
    covered = int(np.count_nonzero(visited & mine))
    territory = int(np.count_nonzero(mine))
    stats = part.stats
    return Plan(
        width=grid.width,
        height=grid.height,
        start=start,
        order=order,
        xy=xy,
        codes=part.codes,
        unreachable=[],
        stats=PlanStats(
            moves=stats.moves,
            covered=covered,
            reachable=territory,
            unreachable=0,
            coverage=covered / territory,
            revisits=stats.revisits,
            turns=stats.turns,
            backtracks=stats.backtracks,
            seconds=time.perf_counter() - began,
            drive_seconds=stats.drive_seconds,
        ),
        searched=part.searched,
    )


def _fleet(
    grid: Grid,
    planner: str,
    order: str,
    robot: RobotModel,
    plans: Sequence[RobotPlan],
    territories: np.ndarray,
    component: np.ndarray,
    began: float,
) -> FleetPlan:
    covered = np.zeros(grid.blocked.shape, dtype=bool)
    for plan in plans:
        covered[plan.plan.xy[:, 1], plan.plan.xy[:, 0]] = True
    left = ~grid.blocked & ~component
    ys, xs = np.nonzero(left)
    return FleetPlan(
        width=grid.width,
        height=grid.height,
        order=order,
        planner=planner,
        robot=robot,
        robots=tuple(plans),
        territories=territories,
        unreachable=list(zip(xs.tolist(), ys.tolist(), strict=True)),
        reachable=int(np.count_nonzero(component)),
        covered=int(np.count_nonzero(covered & component)),
        seconds=time.perf_counter() - began,
    )
