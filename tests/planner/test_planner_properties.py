"""Property tests: the planner on random maps, checked against slow oracles."""

from __future__ import annotations

from collections import deque

from hypothesis import given

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import MoveKind
from ccpp_tui.planner.ccost import CCostPlanner
from tests.planner.helpers import ORTHOGONAL, reachable_from
from tests.strategies import grids_with_start

RING = [(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy]


def oracle_cost(grid: Grid, covered: set[Cell], cell: Cell) -> int:
    """Equation 1 from scratch: 8 minus the free, uncovered 8-neighbours."""
    x, y = cell
    open_neighbours = sum(
        1 for dx, dy in RING if grid.is_free(x + dx, y + dy) and (x + dx, y + dy) not in covered
    )
    return 8 - open_neighbours


def distance_to_uncovered(grid: Grid, covered: set[Cell], origin: Cell) -> int | None:
    """BFS through covered cells to the nearest uncovered free cell."""
    queue = deque([(origin, 0)])
    seen = {origin}
    while queue:
        (x, y), distance = queue.popleft()
        for dx, dy in ORTHOGONAL.values():
            cell = (x + dx, y + dy)
            if cell in seen or not grid.is_free(*cell):
                continue
            if cell not in covered:
                return distance + 1
            seen.add(cell)
            queue.append((cell, distance + 1))
    return None


@given(grids_with_start())
def test_plan_is_a_complete_connected_walk(case: tuple[Grid, Cell, str]) -> None:
    grid, start, order = case
    plan = CCostPlanner(grid, start, order).run()
    assert plan.path[0] == start
    for (x0, y0), (x1, y1) in zip(plan.path, plan.path[1:], strict=False):
        assert abs(x0 - x1) + abs(y0 - y1) == 1
    assert all(grid.is_free(*cell) for cell in plan.path)
    reachable = reachable_from(grid, start)
    assert set(plan.path) == reachable
    assert set(plan.unreachable) == set(grid.free_cells()) - reachable
    assert plan.stats.covered == plan.stats.reachable == len(reachable)
    assert plan.stats.coverage == 1.0
    # Terminates with a bounded walk: each backtrack is at most a crossing
    # of the reachable area.
    assert plan.stats.moves <= len(reachable) ** 2


@given(grids_with_start(max_side=7))
def test_every_step_follows_the_paper(case: tuple[Grid, Cell, str]) -> None:
    grid, start, order = case
    planner = CCostPlanner(grid, start, order)
    covered = {start}
    free = list(grid.free_cells())
    while True:
        # Equation 1 holds for every free cell at every step.
        for cell in free:
            assert planner.cost(*cell) == oracle_cost(grid, covered, cell)
        position = planner.position
        candidates = [
            (position[0] + ORTHOGONAL[d][0], position[1] + ORTHOGONAL[d][1]) for d in order
        ]
        candidates = [c for c in candidates if grid.is_free(*c) and c not in covered]
        distance = distance_to_uncovered(grid, covered, position)
        move = planner.step()
        if move is None:
            assert distance is None and not candidates
            break
        if candidates:
            # Section IV: highest C-cost, first in direction order on a tie.
            best = max(oracle_cost(grid, covered, c) for c in candidates)
            first_best = next(c for c in candidates if oracle_cost(grid, covered, c) == best)
            assert move.kind is MoveKind.GREEDY
            assert move.cell == first_best
        else:
            # Section V: a shortest path to the nearest uncovered cell.
            assert move.kind is MoveKind.BACKTRACK
            episode = [move]
            while episode[-1].revisit:
                nxt = planner.step()
                assert nxt is not None and nxt.kind is MoveKind.BACKTRACK
                episode.append(nxt)
            assert len(episode) == distance
            assert all(m.cell in covered for m in episode[:-1])
            move = episode[-1]
        assert move.cell not in covered
        covered.add(move.cell)


@given(grids_with_start(max_side=8))
def test_step_back_restores_every_earlier_state(case: tuple[Grid, Cell, str]) -> None:
    grid, start, order = case
    planner = CCostPlanner(grid, start, order)
    history = [(planner.cost_grid(), planner.covered_grid(), planner.position)]
    while planner.step() is not None:
        history.append((planner.cost_grid(), planner.covered_grid(), planner.position))
    final_path = planner.path_cells()
    for cost, covered, position in reversed(history[:-1]):
        planner.step_back()
        assert (planner.cost_grid() == cost).all()
        assert (planner.covered_grid() == covered).all()
        assert planner.position == position
    # Half-way back and forward again gives the same plan.
    for _ in range(len(final_path) // 2):
        planner.step()
    for _ in range(len(final_path) // 4):
        planner.step_back()
    assert planner.run().path == final_path
