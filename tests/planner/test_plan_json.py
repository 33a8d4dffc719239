"""``Plan.json_text``, the streamed ``plan --json``: byte for byte ``json.dumps`` of ``to_json``."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ccpp_tui.bench.suite import random_obstacles
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import MoveKind, Plan, path_arrays
from ccpp_tui.planner.ccost import CCostPlanner
from ccpp_tui.planner.metrics import PlanStats
from ccpp_tui.planner.plan import kinds_json, path_json
from tests.strategies import grids_with_start


def dumped(plan: Plan) -> str:
    return json.dumps(plan.to_json(), separators=(",", ":"))


@given(grids_with_start(max_side=12), st.sampled_from([1, 2, 3, 7, 1 << 16]))
def test_streamed_text_is_json_dumps_of_to_json(case: tuple[Grid, Cell, str], rows: int) -> None:
    # Chunks of 1 to 7 rows put chunk edges everywhere in the path and kinds.
    plan = CCostPlanner(*case).run()
    assert "".join(plan.json_text(rows=rows)) == dumped(plan)


def test_streamed_text_on_a_cluttered_map_with_walled_in_cells() -> None:
    plan = CCostPlanner(random_obstacles(90, 70, 0.3, seed=5)).run()
    assert plan.unreachable and plan.stats.backtracks
    for rows in (1000, 4096, 1 << 16):
        assert "".join(plan.json_text(rows=rows)) == dumped(plan)


def test_streamed_text_of_a_plan_built_from_lists() -> None:
    # Other planners build their plans from path lists (path_arrays).
    path: list[Cell] = [(0, 0), (1, 0), (0, 0), (0, 1)]
    kinds = [MoveKind.START, MoveKind.GREEDY, MoveKind.BACKTRACK, MoveKind.BACKTRACK]
    xy, codes = path_arrays(path, kinds)
    stats = PlanStats(3, 3, 4, 1, 0.75, 1, 2, 1, 0.5, 12.25)
    plan = Plan(2, 2, (0, 0), "NSEW", xy, codes, [(1, 1)], stats)
    assert "".join(plan.json_text(rows=3)) == dumped(plan)


def test_streamed_text_ends_with_the_extra_fields_in_order() -> None:
    # plan --json adds an imported map's metric frame after the stats.
    plan = CCostPlanner(random_obstacles(30, 20, 0.1, seed=2)).run()
    extra = {"frame": {"origin": [-1.5, 2.0, 0.25], "cell_size": 0.05}, "free_area_covered": 0.93}
    expected = json.dumps(plan.to_json() | extra, separators=(",", ":"))
    assert "".join(plan.json_text(extra, rows=64)) == expected


@given(
    arrays(np.intp, st.tuples(st.integers(0, 40), st.just(2)), elements=st.integers(-12, 123456)),
    st.integers(1, 9),
)
def test_path_text_is_json_dumps_for_numbers_of_any_width(xy: np.ndarray, rows: int) -> None:
    # Digits of different widths side by side, in pieces of any size.
    expected = json.dumps(xy.tolist(), separators=(",", ":"))
    assert "".join(path_json(xy, rows)) == expected


@given(st.binary(max_size=40).map(lambda data: bytes(byte % 4 for byte in data)), st.integers(1, 9))
def test_kinds_text_is_json_dumps_of_the_kinds(codes: bytes, rows: int) -> None:
    kinds = [MoveKind.START, MoveKind.GREEDY, MoveKind.BACKTRACK, MoveKind.BACKTRACK]
    expected = json.dumps([kinds[code].value for code in codes], separators=(",", ":"))
    assert "".join(kinds_json(codes, rows)) == expected
