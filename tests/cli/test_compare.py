"""``ccpp-tui compare`` and ``--planner`` as a user runs them: real processes."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

from ccpp_tui.planner.registry import planner_names
from tests.cli.helpers import ccpp
from tests.helpers import MAPS_DIR

ROOM = str(MAPS_DIR / "room.txt")
FIG11 = str(MAPS_DIR / "paper-fig11.txt")


def test_compare_json_has_a_row_per_map_and_planner_with_ratios_to_the_best() -> None:
    result = ccpp("compare", ROOM, FIG11, "--json")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)
    assert [(row["map"], row["planner"]) for row in rows] == [
        (name, planner) for name in (ROOM, FIG11) for planner in planner_names()
    ]
    for name in (ROOM, FIG11):
        group = [row for row in rows if row["map"] == name]
        complete = [row for row in group if row["covered"] == row["reachable"]]
        best_drive = min(row["drive_seconds"] for row in complete)
        for row in group:
            assert row["ratios"]["drive_seconds"] == row["drive_seconds"] / best_drive
            assert ("drive_seconds" in row["best"]) == (
                row in complete and row["drive_seconds"] == best_drive
            )
        # spiral-stc leaves cells uncovered on both maps, so it never sets the mark.
        stc = next(row for row in group if row["planner"] == "spiral-stc")
        assert stc["coverage"] < 1 and stc["best"] == []


def test_compare_planners_subset_table_and_csv(tmp_path: Path) -> None:
    out = tmp_path / "compare.csv"
    result = ccpp("compare", ROOM, "--planners", "ccost,drive", "--csv", str(out))
    assert result.returncode == 0, result.stderr
    assert "drive" in result.stdout and "boustrophedon" not in result.stdout
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    assert [row["planner"] for row in rows] == ["ccost", "drive"]
    assert {"moves", "turns", "revisits", "coverage", "drive_seconds", "seconds"} <= set(rows[0])
    assert float(rows[1]["drive_ratio"]) == 1.0  # drive is the best on the room


def test_compare_fails_cleanly_on_a_bad_planner_or_map(tmp_path: Path) -> None:
    result = ccpp("compare", ROOM, "--planners", "ccost,zigzag")
    assert result.returncode == 2
    assert "unknown planner 'zigzag'" in result.stderr
    assert "Traceback" not in result.stderr
    bad = tmp_path / "bad.txt"
    bad.write_text("..x\n")
    result = ccpp("compare", ROOM, str(bad))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and str(bad) in result.stderr


def test_plan_and_firmware_take_the_planner(tmp_path: Path) -> None:
    drive = json.loads(ccpp("plan", ROOM, "--json", "--planner", "drive").stdout)
    paper = json.loads(ccpp("plan", ROOM, "--json").stdout)
    assert drive["path"] != paper["path"]
    assert drive["stats"]["coverage"] == paper["stats"]["coverage"] == 1.0
    assert drive["stats"]["drive_seconds"] < paper["stats"]["drive_seconds"]
    result = ccpp("firmware", ROOM, str(tmp_path), "--planner", "boustrophedon")
    assert result.returncode == 0, result.stderr
    header = next(tmp_path.glob("*/path.h")).read_text()
    sweep = json.loads(ccpp("plan", ROOM, "--json", "--planner", "boustrophedon").stdout)
    assert f"#define CCPP_STEPS {len(sweep['path'])}UL" in header


def test_bench_planners_checks_the_drive_targets(tmp_path: Path) -> None:
    for name in ("room.txt", "paper-fig11.txt"):
        shutil.copy(MAPS_DIR / name, tmp_path / name)
    result = ccpp("bench", "--planners", str(tmp_path), "--runs", "1", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert [row["map"] for row in report["maps"]] == ["paper-fig11", "room"]
    for row in report["maps"]:
        assert row["complete"] and row["drive_ratio"] < 1
    assert report["targets"]["covers every reachable cell"]
    assert report["targets"]["below every other complete planner on every map"]


def test_the_caption_names_no_geometric_mean_when_there_is_none(tmp_path: Path) -> None:
    # One planner has no other to be compared with; on a one-cell map every drive time is 0.
    one = tmp_path / "one.txt"
    one.write_text("S\n")
    for args in (("--planners", "ccost", ROOM), (str(one),)):
        result = ccpp("compare", *args)
        assert result.returncode == 0, result.stderr
        assert "ccost" in result.stdout
        assert "geometric mean" not in result.stdout
        assert "×best: over the best planner" in result.stdout


def test_planning_time_is_measured_against_the_best_complete_planner() -> None:
    from ccpp_tui.planner.compare import rank
    from ccpp_tui.planner.metrics import PlanStats

    def stats(covered: int, seconds: float) -> PlanStats:
        return PlanStats(10, covered, 100, 0, covered / 100, 0, 0, 0, seconds, 10.0)

    # A planner that gives up after 4 cells plans fastest: it is no baseline.
    rows = {
        row.planner: row
        for row in rank("maze", [("quitter", stats(4, 0.001)), ("full", stats(100, 0.01))])
    }
    assert rows["full"].ratios["seconds"] == 1.0 and "seconds" in rows["full"].best
    assert rows["quitter"].ratios["seconds"] == 0.1 and not rows["quitter"].best
