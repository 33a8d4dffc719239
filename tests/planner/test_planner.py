"""The planner against the paper's own figures, and its state machine."""

from __future__ import annotations

import numpy as np
import pytest

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import MoveKind, PlannerState
from ccpp_tui.planner.ccost import CCostPlanner, plan_coverage
from tests.helpers import MAPS_DIR

FIGURE_11_PREFIX = [
    (0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4), (1, 3), (1, 2),
    (1, 1), (1, 0), (2, 0), (2, 1), (3, 1), (3, 0), (4, 0), (4, 1),
]  # fmt: skip


@pytest.fixture
def figure11() -> Grid:
    return load_map(MAPS_DIR / "paper-fig11.txt")


def test_figure1_corner_start_costs_five() -> None:
    # Figure 1: a corner cell has 3 open neighbours, so 5 of its 8 are wall.
    planner = CCostPlanner(Grid.blank(5, 5), start=(0, 0))
    assert planner.cost(0, 0) == 5
    # The other corners, edges and the middle are untouched by covering (0, 0).
    assert planner.cost(4, 4) == 5
    assert planner.cost(2, 4) == 3
    assert planner.cost(2, 2) == 0


def test_initial_costs_count_obstacles_and_walls(figure11: Grid) -> None:
    # Far from the start: (4, 3) touches the wall on the east (3 cells) and
    # the obstacle (3, 3) on the west.
    planner = CCostPlanner(figure11)
    assert planner.cost(4, 3) == 4
    assert planner.cost(2, 3) is None  # an obstacle's cost is infinite
    assert planner.cost_grid()[3, 2] == -1


def test_covering_adds_one_to_each_of_eight_neighbours() -> None:
    grid = Grid.blank(5, 5)
    planner = CCostPlanner(grid, start=(2, 0))
    before = planner.cost_grid()
    move = planner.step()
    assert move is not None
    after = planner.cost_grid()
    x, y = move.cell
    changed = np.argwhere(after != before)
    expected = {(cy, cx) for cx in (x - 1, x, x + 1) for cy in (y - 1, y, y + 1)}
    expected = {(cy, cx) for cy, cx in expected if (cx, cy) != (x, y) and grid.in_bounds(cx, cy)}
    assert {tuple(p) for p in changed.tolist()} == expected
    assert np.all((after - before)[after != before] == 1)


def test_figure11_path_prefix_and_totals(figure11: Grid) -> None:
    plan = plan_coverage(figure11)
    assert plan.start == (0, 0)
    assert plan.path[:16] == FIGURE_11_PREFIX
    stats = plan.stats
    # The paper's path has 23 positions: all 22 free cells with one revisit.
    assert (stats.moves, stats.covered, stats.reachable, stats.revisits) == (22, 22, 22, 1)
    assert stats.coverage == 1.0
    assert stats.backtracks == 1
    assert plan.unreachable == []
    assert plan.kinds[0] is MoveKind.START
    assert plan.kinds.count(MoveKind.BACKTRACK) == 2


def test_greedy_prefers_highest_cost_then_direction_order() -> None:
    # From the middle of an open 3x3 all four neighbours are edge cells of
    # cost 3 + 1, so the direction order alone decides.
    grid = Grid.blank(3, 3)
    for order, expected in [("NSEW", (1, 2)), ("SNEW", (1, 0)), ("EWNS", (2, 1)), ("WENS", (0, 1))]:
        planner = CCostPlanner(grid, start=(1, 1), order=order)
        move = planner.step()
        assert move is not None and move.cell == expected, order
    # A higher cost beats the order: from (1, 0), north (1, 1) costs 0 + 1
    # while the corners east and west cost 5 + 1; east comes first in NSEW.
    planner = CCostPlanner(Grid.blank(3, 3), start=(1, 0), order="NSEW")
    move = planner.step()
    assert move is not None and move.cell == (2, 0)  # E before W at equal cost; N is lower


def test_pocket_is_reached_by_the_shortest_backtrack() -> None:
    # (1, 2) is a dead-end pocket and (1, 0) a dead end beside the start: the
    # robot enters each, then backtracks one covered cell to go on.
    grid = Grid.from_rows(
        [
            "#.###",
            ".....",
            "S.#..",
        ]
    )
    plan = plan_coverage(grid)
    assert plan.path == [
        (0, 0), (0, 1), (1, 1), (1, 2),  # greedy into the pocket
        (1, 1), (1, 0),  # backtrack: revisit (1, 1), arrive on (1, 0)
        (1, 1), (2, 1),  # backtrack again past the pocket's mouth
        (3, 1), (3, 0), (4, 0), (4, 1),
    ]  # fmt: skip
    assert plan.kinds[4:8] == [MoveKind.BACKTRACK] * 4
    assert plan.stats.backtracks == 2
    assert plan.stats.revisits == 2
    assert plan.stats.coverage == 1.0
    # The two episodes are back to back; each still has its own start.
    planner = CCostPlanner(grid)
    planner.run()
    assert planner.backtrack_starts() == [4, 6]


def test_backtrack_episode_is_shortest_and_ends_on_uncovered() -> None:
    # Start in the middle of a corridor: the robot sweeps one way, then must
    # come back through covered cells to the other end.
    grid = Grid.from_rows(["..S..."])
    planner = CCostPlanner(grid, order="EWNS")
    plan = planner.run()
    # East first: (3..5, 0), then back west over (4,0)...(2,0) to (1, 0).
    assert plan.path == [(2, 0), (3, 0), (4, 0), (5, 0), (4, 0), (3, 0), (2, 0), (1, 0), (0, 0)]
    assert plan.kinds[4:8] == [MoveKind.BACKTRACK] * 4
    assert plan.kinds[8] is MoveKind.GREEDY
    assert plan.stats.revisits == 3
    assert plan.stats.backtracks == 1
    # 180 degree turn at the east end counts 2.
    assert plan.stats.turns == 2


def test_unreachable_region_is_reported_not_claimed() -> None:
    grid = Grid.from_rows(
        [
            "..#..",
            "S.#..",
        ]
    )
    plan = plan_coverage(grid)
    assert plan.stats.covered == 4
    assert plan.stats.reachable == 4
    assert plan.stats.unreachable == 4
    assert plan.stats.coverage == 1.0
    assert sorted(plan.unreachable) == [(3, 0), (3, 1), (4, 0), (4, 1)]
    assert not set(plan.path) & set(plan.unreachable)


def test_cost_eight_pocket_is_still_covered() -> None:
    # (1, 1) is the only free cell not on the ring; once the ring is covered
    # its cost is 8, which the paper's "less than 8" would exclude.
    grid = Grid.blank(3, 3)
    plan = plan_coverage(grid, start=(0, 0))
    assert (1, 1) in plan.path
    assert plan.stats.coverage == 1.0


def test_step_back_is_exact_at_every_step(figure11: Grid) -> None:
    planner = CCostPlanner(figure11)
    snapshots = [(planner.cost_grid(), planner.covered_grid(), planner.position)]
    while planner.step() is not None:
        snapshots.append((planner.cost_grid(), planner.covered_grid(), planner.position))
    assert planner.state is PlannerState.DONE
    for cost, covered, position in reversed(snapshots[:-1]):
        assert planner.step_back() is not None
        assert np.array_equal(planner.cost_grid(), cost)
        assert np.array_equal(planner.covered_grid(), covered)
        assert planner.position == position
    assert planner.step_back() is None
    # Forward again from the start, through a step back inside the backtrack.
    again = planner.run()
    assert again.path == plan_coverage(figure11).path


def test_step_back_mid_backtrack_resumes_the_same_path() -> None:
    grid = Grid.from_rows(["..S..."])
    full = plan_coverage(grid, order="EWNS").path
    planner = CCostPlanner(grid, order="EWNS")
    for _ in range(6):
        planner.step()
    assert planner.state is PlannerState.BACKTRACKING
    planner.step_back()
    planner.step_back()
    planner.step_back()  # before the episode began
    assert planner.run().path == full


def test_advance_in_slices_equals_run(figure11: Grid) -> None:
    sliced = CCostPlanner(figure11)
    made = []
    while count := sliced.advance(5):
        made.append(count)
    assert made == [5, 5, 5, 5, 2]
    assert sliced.done and sliced.advance(5) == 0
    assert sliced.plan().path == plan_coverage(figure11).path


def test_step_and_run_agree(figure11: Grid) -> None:
    stepped = CCostPlanner(figure11, order="WNES")
    moves = []
    while (move := stepped.step()) is not None:
        moves.append(move)
    batch = plan_coverage(figure11, order="WNES")
    assert [m.cell for m in moves] == batch.path[1:]
    assert [m.kind for m in moves] == batch.kinds[1:]
    assert [m.step for m in moves] == list(range(1, len(batch.path)))


def test_precovered_cells_replan_from_the_robot(figure11: Grid) -> None:
    full = plan_coverage(figure11)
    covered = np.zeros((5, 5), dtype=bool)
    for x, y in full.path[:10]:
        covered[y, x] = True
    fresh = CCostPlanner(figure11)
    for _ in range(9):
        fresh.step()
    replan = CCostPlanner(figure11, start=full.path[9], covered=covered)
    assert np.array_equal(replan.cost_grid(), fresh.cost_grid())
    rest = replan.run()
    assert rest.path == full.path[9:]
    assert rest.stats.covered == 22
    assert rest.stats.revisits == 1


def test_bad_start_and_order_are_refused(figure11: Grid) -> None:
    with pytest.raises(ValueError, match="not a free cell"):
        CCostPlanner(figure11, start=(2, 2))
    with pytest.raises(ValueError, match="permutation"):
        CCostPlanner(figure11, order="NNEW")


@pytest.mark.parametrize("name", sorted(p.name for p in MAPS_DIR.iterdir() if p.suffix == ".txt"))
def test_bundled_maps_plan_completely(name: str) -> None:
    grid = load_map(MAPS_DIR / name)
    plan = plan_coverage(grid)
    assert plan.stats.covered == plan.stats.reachable
    assert plan.stats.covered + plan.stats.unreachable == grid.free_count
