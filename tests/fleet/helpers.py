"""Checks of a fleet plan written apart from the planner: paths, cover, territories, the clock."""

from __future__ import annotations

from collections import deque
from fractions import Fraction
from itertools import pairwise

import numpy as np

from ccpp_tui.fleet import FleetPlan
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import RobotModel


def component(grid: Grid, start: Cell) -> set[Cell]:
    """The free cells 4-connected to ``start``, by a plain breadth-first search."""
    seen = {start}
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        for cell in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if cell not in seen and grid.is_free(*cell):
                seen.add(cell)
                queue.append(cell)
    return seen


def is_connected(cells: set[Cell]) -> bool:
    if not cells:
        return False
    first = next(iter(cells))
    seen = {first}
    queue = deque([first])
    while queue:
        x, y = queue.popleft()
        for cell in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if cell in cells and cell not in seen:
                seen.add(cell)
                queue.append(cell)
    return len(seen) == len(cells)


def territory_cells(territories: np.ndarray, number: int) -> set[Cell]:
    """The cells whose entry is ``number``, as ``(x, y)``."""
    ys, xs = np.nonzero(territories == number)
    return set(zip(xs.tolist(), ys.tolist(), strict=True))


def holds(
    xy: np.ndarray, waits: dict[int, Fraction], robot: RobotModel
) -> list[tuple[Cell, Fraction, Fraction | None]]:
    """Each position's ``(cell, from, until)``: from the start of the move onto it (0 for the
    start) to the end of the move off it (``None``: for good), moves and turns in exact seconds.
    """
    move = Fraction(robot.cell_size) / Fraction(robot.speed)
    turn = Fraction(robot.turn_seconds)
    path = [tuple(cell) for cell in xy.tolist()]
    headings = [(b[0] - a[0], b[1] - a[1]) for a, b in pairwise(path)]
    result = []
    clock = Fraction(0)
    entered = Fraction(0)
    for index, cell in enumerate(path):
        if index == len(path) - 1:
            result.append((cell, entered, None))
            break
        if index > 0:
            before, after = headings[index - 1], headings[index]
            if before != after:
                clock += turn * (2 if before == (-after[0], -after[1]) else 1)
        clock += waits.get(index, Fraction(0))
        leaving = clock
        clock += move
        result.append((cell, entered, clock))
        entered = leaving
    return result


def collisions(fleet: FleetPlan) -> list[tuple[Cell, int, int]]:
    """Every cell two robots hold at once, with the two robots' numbers."""
    robot = fleet.robot
    by_cell: dict[Cell, list[tuple[Fraction, Fraction | None, int]]] = {}
    for each in fleet.robots:
        waits = dict(each.waits)
        for cell, begin, end in holds(each.plan.xy, waits, robot):
            by_cell.setdefault(cell, []).append((begin, end, each.number))
    found = []
    for cell, spans in by_cell.items():
        for i, (begin, end, number) in enumerate(spans):
            for other_begin, other_end, other in spans[i + 1 :]:
                if other == number:
                    continue
                if (end is None or other_begin < end) and (other_end is None or begin < other_end):
                    found.append((cell, number, other))
    return found


def check_fleet_plan(grid: Grid, starts: list[Cell], fleet: FleetPlan) -> None:
    """Every property a fleet plan promises (docs/fleets.md), checked from scratch."""
    reach = component(grid, starts[0])
    assert fleet.reachable == len(reach)
    assert len(fleet.robots) == len(starts)
    union: set[Cell] = set()
    visited: set[Cell] = set()
    for number, (each, start) in enumerate(zip(fleet.robots, starts, strict=True), start=1):
        assert each.number == number
        own = territory_cells(fleet.territories, number)
        assert start in own
        assert is_connected(own)
        assert not (own & union)
        union |= own
        xy = each.plan.xy
        assert tuple(xy[0].tolist()) == start
        steps = np.abs(np.diff(xy, axis=0)).sum(axis=1)
        assert (steps == 1).all()
        assert not grid.blocked[xy[:, 1], xy[:, 0]].any()
        cells = set(map(tuple, xy.tolist()))
        assert own <= cells
        visited |= cells
        assert all(seconds > 0 for _, seconds in each.waits)
        assert abs(each.drive_seconds - each.plan.stats.drive_seconds - each.wait_seconds) < 1e-9
    assert union == reach
    assert visited <= reach
    assert fleet.covered == len(reach)
    assert collisions(fleet) == []
