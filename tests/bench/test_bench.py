"""The benchmark: its maps, its suite and the ``bench`` command.

Correctness only; timings are never asserted here (the machine is shared).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ccpp_tui.bench.suite import (
    folder_maps,
    scattered_cells,
    small_obstacles,
    sparse_rectangles,
    standard_suite,
    table2_maps,
)
from ccpp_tui.cli import main
from ccpp_tui.maps.load import load_map
from tests.helpers import MAPS_DIR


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
        assert row.grid == load_map(MAPS_DIR / f"{row.name}.txt")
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
        "cluttered-100x100",
    ]
    for row in report["maps"]:
        assert row["reachable"] == row["width"] * row["height"] - row["obstacles"]
        assert row["moves"] >= row["reachable"] - 1
        timing = row["seconds"]
        assert 0 < timing["min"] <= timing["median"] <= timing["max"]
        assert row["us_per_cell"] > 0 and row["peak_rss_bytes"] > 0
        assert row["cpu_seconds"]["median"] > 0 and row["cpu_us_per_cell"] > 0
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
    assert "no readable map file" in capsys.readouterr().err
    (tmp_path / "a.txt").write_text("..\n")
    assert main(["bench", "--maps", str(tmp_path / "a.txt")]) == 2
    assert "found a file, expected a folder" in capsys.readouterr().err
    assert main(["bench", "--quick", "--save", str(tmp_path / "a.txt")]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {tmp_path / 'a.txt'}: found a file, expected a folder to save the maps in\n"
    )
    # An empty name is not the current folder (Path("") is "."): --save "" wrote the maps there.
    for option in ("--maps", "--save", "--planners"):
        with pytest.raises(SystemExit) as exited:
            main(["bench", "--quick", option, ""])
        assert exited.value.code == 2
        assert "expected a folder name (. for this one), got ''" in capsys.readouterr().err
    assert main(["bench", "--quick", "--save", str(tmp_path / "a.txt" / "maps")]) == 2
    assert capsys.readouterr().err == (
        f"ccpp-tui: {tmp_path / 'a.txt' / 'maps'}: found a file where a folder should be,"
        " expected a folder to save the maps in\n"
    )


def test_full_suite_has_the_cluttered_rows_up_to_2000x2000() -> None:
    suite = {bench_map.name: bench_map.grid for bench_map in standard_suite()}
    for side in (100, 1000, 2000):
        grid = suite[f"cluttered-{side}x{side}"]
        assert grid.size == (side, side) and grid.effective_start == (0, 0)
        assert 0.09 < np.count_nonzero(grid.blocked) / side**2 < 0.11


def test_a_skipped_map_is_one_line_however_narrow_the_terminal(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("COLUMNS", "40")
    (tmp_path / "room.txt").write_text("#####\n#S..#\n#####\n")
    (tmp_path / "junk.txt").write_text("#####\n#S..#\n#..x#\n#####\n")
    assert main(["bench", "--maps", str(tmp_path), "--runs", "1", "--json"]) == 0
    skipped = [line for line in capfd.readouterr().err.splitlines() if "junk.txt" in line]
    assert skipped == [
        f"ccpp-tui: skipping {tmp_path / 'junk.txt'}:3:4: found 'x', expected '.', '#' or 'S'"
    ]
