"""``compare`` and ``bench`` at 80 columns: columns left out, never a number cut (``2,…``)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st
from rich.console import Console

from ccpp_tui.commands.tables import Column, fitted_table
from tests.helpers import MAPS_DIR, REPO

ROOM = str(MAPS_DIR / "room.txt")


def at_width(width: int, *args: str) -> subprocess.CompletedProcess[str]:
    """The command as ``command > file`` runs it in a terminal ``width`` columns wide."""
    return subprocess.run(
        [sys.executable, "-m", "ccpp_tui", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        env={**os.environ, "COLUMNS": str(width)},
    )


def assert_fits(text: str, width: int) -> None:
    assert "…" not in text
    assert max(len(line) for line in text.splitlines()) <= width


def test_compare_at_80_columns_leaves_columns_out_and_cuts_no_number() -> None:
    maps = [str(path) for path in sorted(MAPS_DIR.glob("*.txt"))]
    result = at_width(80, "compare", *maps)
    assert result.returncode == 0, result.stderr
    assert_fits(result.stdout, 80)
    said = " ".join(result.stdout.split())  # the caption wraps
    assert "Left out at 80 columns" in said and "--json and --csv give every column" in said
    rows = json.loads(at_width(80, "compare", *maps, "--json").stdout)
    lines = result.stdout.splitlines()
    for row in rows:
        # Each row's whole drive time and moves stand in the line of its planner.
        line = next(
            line
            for line in lines
            if f" {row['planner']} " in f" {line} "
            and f"{row['moves']:,}" in line
            and f"{row['drive_seconds']:,.0f}" in line
        )
        assert line


def test_compare_at_120_columns_shows_every_column() -> None:
    result = at_width(120, "compare", ROOM)
    assert result.returncode == 0, result.stderr
    assert_fits(result.stdout, 120)
    assert "revisits" in result.stdout and "Left out" not in result.stdout


def test_bench_at_80_columns_prints_each_row_as_measured_and_cuts_no_number() -> None:
    result = at_width(80, "bench", "--quick", "--runs", "1")
    assert result.returncode == 0, result.stderr
    assert_fits(result.stdout, 80)
    # One line per map as it was measured (a long one wraps), all of them before the tables.
    measured, tables = result.stdout.split("\n\n", 1)
    assert measured.startswith("measured table2-5x5 (5x5): 24 moves")
    assert measured.count("measured ") >= 6 and "measured " not in tables
    assert "measured table2-100x100 (100x100): 10,040 moves" in result.stdout
    assert "Left out at 80 columns" in " ".join(result.stdout.split())


def test_bench_json_stays_one_object(tmp_path: Path) -> None:
    shutil.copy(MAPS_DIR / "room.txt", tmp_path / "room.txt")
    result = at_width(80, "bench", "--maps", str(tmp_path), "--runs", "1", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["maps"][0]["name"] == "room"


def test_bench_planners_at_80_columns_cuts_no_number(tmp_path: Path) -> None:
    for name in ("room.txt", "paper-fig11.txt"):
        shutil.copy(MAPS_DIR / name, tmp_path / name)
    result = at_width(80, "bench", "--planners", str(tmp_path), "--runs", "1")
    assert result.returncode == 0, result.stderr
    assert_fits(result.stdout, 80)
    assert result.stdout.startswith("measured paper-fig11: drive drive time")


@given(
    width=st.integers(40, 200),
    values=st.lists(st.lists(st.integers(0, 10**9), min_size=4, max_size=4), min_size=1),
)
def test_a_fitted_table_never_cuts_a_cell(width: int, values: list[list[int]]) -> None:
    columns = [Column("name", justify="left")] + [
        Column(f"column number {index}", keep=index) for index in range(1, 5)
    ]
    rows = [[f"row{number}", *(f"{value:,}" for value in row)] for number, row in enumerate(values)]
    console = Console(width=width, record=True, file=open(os.devnull, "w"))  # noqa: SIM115
    console.print(fitted_table("numbers", columns, rows, width))
    text = console.export_text()
    assert max(len(line) for line in text.splitlines()) <= width
    body = {line.split()[0]: line.split()[1:] for line in text.splitlines() if " row" in line}
    assert len(body) == len(rows)
    for name, *cells in rows:
        shown = body[name]
        # The columns left out are the same for every row, and every cell shown is whole.
        assert all(cell in cells for cell in shown)
        assert len(shown) == len(body[rows[0][0]])
