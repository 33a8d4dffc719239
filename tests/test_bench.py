"""The benchmark: the fast planner against the plain reference loop, the maps, the command.

Correctness only; timings are never asserted here (the machine is shared).
"""

from __future__ import annotations

import dataclasses
import json
import pickle
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

from ccpp_tui.bench import (
    folder_maps,
    scattered_cells,
    small_obstacles,
    sparse_rectangles,
    standard_suite,
    table2_maps,
)
from ccpp_tui.cli import main
from ccpp_tui.grid import Cell, Grid
from ccpp_tui.maps import load_map
from ccpp_tui.planner import CoveragePlanner, MoveKind, ccpp, plan_coverage
from ccpp_tui.planner.reference import reference_plan
from tests.conftest import MAPS
from tests.strategies import ORDERS, grids_with_start

FIGURE_11_PREFIX = [
    (0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 4), (1, 3), (1, 2),
    (1, 1), (1, 0), (2, 0), (2, 1), (3, 1), (3, 0), (4, 0), (4, 1),
]  # fmt: skip


def assert_same_as_reference(grid: Grid, start: Cell | None = None, order: str = "NSEW") -> None:
    plan = plan_coverage(grid, start, order)
    oracle = reference_plan(grid, start, order)
    assert len(plan.path) == len(oracle.path)
    assert plan.path == oracle.path
    assert plan.kinds == oracle.kinds


def test_reference_reproduces_the_paper_figure_11() -> None:
    # The oracle must itself be right, independently of the fast planner.
    oracle = reference_plan(load_map(MAPS / "paper-fig11.txt"))
    assert oracle.path[:16] == FIGURE_11_PREFIX
    assert len(oracle.path) == 23  # 22 moves over 22 free cells: one revisit
    assert len(set(oracle.path)) == 22
    assert oracle.kinds.count(MoveKind.BACKTRACK) >= 1


@pytest.mark.parametrize("path", sorted(MAPS.glob("*.txt")), ids=lambda p: p.stem)
@pytest.mark.parametrize("order", ["NSEW", "WENS", "SWNE"])
def test_fast_planner_matches_the_reference_on_bundled_maps(path: Path, order: str) -> None:
    assert_same_as_reference(load_map(path), order=order)


@settings(max_examples=300, deadline=None)
@given(grids_with_start(max_side=14))
def test_fast_planner_matches_the_reference_on_random_maps(case: tuple[Grid, Cell, str]) -> None:
    grid, start, order = case
    assert_same_as_reference(grid, start, order)


@pytest.mark.parametrize(
    "grid",
    [
        sparse_rectangles(150, 90, 0.02, seed=1),
        small_obstacles(80, 70, 0.05, seed=2),
        small_obstacles(60, 60, 0.25, seed=3),  # walled-in cells: unreachable ones too
        scattered_cells(40, 120, 300, seed=4),
    ],
    ids=["rectangles", "small-obstacles", "dense-small-obstacles", "scattered"],
)
def test_fast_planner_matches_the_reference_on_generated_maps(grid: Grid) -> None:
    for order in ORDERS[::7]:
        assert_same_as_reference(grid, order=order)


def test_fast_planner_matches_the_reference_on_movingai_maps(movingai: Path) -> None:
    maps = sorted(movingai.glob("*.map"))
    assert maps
    for path in maps:
        assert_same_as_reference(load_map(path))


def test_step_back_after_a_full_run_restores_move_zero() -> None:
    grid = small_obstacles(40, 30, 0.1, seed=5)
    planner = CoveragePlanner(grid)
    costs, covered = planner.cost_grid(), planner.covered_grid()
    planner.run()
    while planner.step_back() is not None:
        pass
    assert planner.steps == 0
    assert np.array_equal(planner.cost_grid(), costs)
    assert np.array_equal(planner.covered_grid(), covered)
    # ... and stepping forward again gives the same path as the reference.
    while planner.step() is not None:
        pass
    assert planner.path_cells() == reference_plan(grid).path


def test_generated_maps_are_reproducible_and_have_their_density() -> None:
    a = sparse_rectangles(1000, 1000, 0.002, seed=2017)
    assert a == sparse_rectangles(1000, 1000, 0.002, seed=2017)
    assert a != sparse_rectangles(1000, 1000, 0.002, seed=2018)
    assert 0.002 <= np.count_nonzero(a.blocked) / a.blocked.size < 0.0025
    many = small_obstacles(500, 500, 0.05, seed=2017)
    assert 0.04 < np.count_nonzero(many.blocked) / many.blocked.size < 0.05
    scattered = scattered_cells(300, 300, 180, seed=2017)
    assert np.count_nonzero(scattered.blocked) == 180
    for grid in (a, many, scattered):
        assert grid.start == (0, 0) and grid.is_free(0, 0)


def test_table2_rows_are_the_bundled_maps_with_the_paper_times() -> None:
    rows = table2_maps()
    assert [row.name for row in rows] == [
        "table2-5x5",
        "table2-10x10",
        "table2-50x50",
        "table2-100x100",
    ]
    assert [row.paper_seconds for row in rows] == [0.009, 0.155, 0.191, 0.732]
    for row, obstacles in zip(rows, (1, 2, 10, 20), strict=True):
        assert row.grid == load_map(MAPS / f"{row.name}.txt")
        assert np.count_nonzero(row.grid.blocked) == obstacles


def run_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    assert main(["bench", *args, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    return json.loads(out)


def test_bench_quick_json_shape(capsys: pytest.CaptureFixture[str]) -> None:
    report = run_json(capsys, "--quick", "--runs", "1")
    assert report["runs"] == 1 and report["quick"] is True and report["seed"] == 2017
    assert report["machine"]["cores"] >= 1 and report["machine"]["numpy"]
    names = [row["name"] for row in report["maps"]]
    assert names == [
        "table2-5x5",
        "table2-10x10",
        "table2-50x50",
        "table2-100x100",
        "scattered-300x300",
    ]
    for row in report["maps"]:
        assert row["reachable"] == row["width"] * row["height"] - row["obstacles"]
        assert row["moves"] >= row["reachable"] - 1
        timing = row["seconds"]
        assert 0 < timing["min"] <= timing["median"] <= timing["max"]
        assert row["us_per_cell"] > 0 and row["peak_rss_bytes"] > 0
        assert row["path_lists_seconds"] > 0
        assert row["searched"] >= row["backtracks"]
    paper = [row for row in report["maps"] if row["paper_seconds"] is not None]
    assert len(paper) == 4
    assert all(row["speedup"] == row["paper_seconds"] / row["seconds"]["median"] for row in paper)
    (reference,) = report["reference"]
    assert reference["name"] == "table2-100x100" and reference["same_path"] is True
    assert reference["ratio"] > 0
    (stepping,) = report["stepping"]
    assert stepping["moves"] == paper[-1]["moves"] and stepping["ratio"] > 0
    assert [row["name"] for row in report["search_scaling"]] == [
        "small-obstacles-50x50",
        "small-obstacles-100x100",
        "small-obstacles-200x200",
    ]
    searched = [row["searched"] for row in report["search_scaling"]]
    assert searched == sorted(searched)


def test_bench_saves_maps_that_bench_maps_reads_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "suite"
    assert main(["bench", "--quick", "--runs", "1", "--save", str(folder)]) == 0
    capsys.readouterr()
    saved = {bench_map.name: bench_map.grid for bench_map in folder_maps(folder)[0]}
    expected = {bench_map.name: bench_map.grid for bench_map in standard_suite(quick=True)}
    assert saved == expected
    (folder / "junk.txt").write_text("..x\n")
    report = run_json(capsys, "--maps", str(folder), "--runs", "1")
    assert sorted(row["name"] for row in report["maps"]) == sorted(expected)
    assert len(report["skipped"]) == 1 and "junk.txt" in report["skipped"][0]
    assert report["reference"] == report["stepping"] == report["search_scaling"] == []


def test_bench_bad_folders_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "--maps", str(tmp_path / "missing")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["bench", "--maps", str(tmp_path)]) == 2
    assert "no readable .txt or .map file" in capsys.readouterr().err
    (tmp_path / "a.txt").write_text("..\n")
    assert main(["bench", "--maps", str(tmp_path / "a.txt")]) == 2
    assert "found a file, expected a folder" in capsys.readouterr().err
    assert main(["bench", "--quick", "--save", str(tmp_path / "a.txt")]) == 2
    assert "expected a writable folder" in capsys.readouterr().err


@pytest.mark.parametrize("wide_level", [1, 2, 5])
def test_numpy_search_levels_give_the_same_path(
    wide_level: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Backtracking searches go on in numpy once a level is wide; forcing that
    # from the first levels on must not change a single move.
    monkeypatch.setattr(ccpp, "_WIDE_LEVEL", wide_level)
    for grid in (
        load_map(MAPS / "room.txt"),
        load_map(MAPS / "arbitrary.txt"),
        small_obstacles(70, 50, 0.08, seed=6),
        sparse_rectangles(90, 90, 0.03, seed=7),
    ):
        for order in ("NSEW", "ESWN"):
            assert_same_as_reference(grid, order=order)


@settings(max_examples=150, deadline=None)
@given(grids_with_start(max_side=12))
def test_numpy_search_levels_match_the_reference_on_random_maps(
    case: tuple[Grid, Cell, str],
) -> None:
    grid, start, order = case
    wide_level = ccpp._WIDE_LEVEL
    ccpp._WIDE_LEVEL = 1
    try:
        assert_same_as_reference(grid, start, order)
    finally:
        ccpp._WIDE_LEVEL = wide_level


def test_plan_lists_built_on_first_read_behave_as_plain_fields() -> None:
    grid = small_obstacles(30, 20, 0.1, seed=8)
    planner = CoveragePlanner(grid)
    plan = planner.run()
    assert plan.path == planner.path_cells() == reference_plan(grid).path
    assert plan.kinds == planner.path_kinds()
    assert all(type(cell) is tuple and type(cell[0]) is int for cell in plan.path)
    assert plan.path is plan.path  # built once, then kept
    assert plan == planner.plan() and plan.to_json() == planner.plan().to_json()
    shorter = dataclasses.replace(plan, path=plan.path[:3], kinds=plan.kinds[:3])
    assert shorter.path == plan.path[:3] and shorter.kinds == plan.kinds[:3]
    assert shorter != plan and pickle.loads(pickle.dumps(plan)) == plan
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.path = []  # type: ignore[misc]
