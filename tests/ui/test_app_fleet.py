"""Plan mode with K robots: the settings, the planning thread, the clock's steps, the panel,
Compare and the exports, against what ``ccpp-tui plan --robots K`` makes."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from rich.console import Console
from textual.pilot import Pilot
from textual.widgets import Input, Select

from ccpp_tui.cli import main
from ccpp_tui.fleet import choose_starts, plan_fleet, reachable
from ccpp_tui.fleet.compare import compare_fleets
from ccpp_tui.maps import load_map
from ccpp_tui.maps.grid import Grid
from ccpp_tui.ui.app import MapScreen
from ccpp_tui.ui.drawing.look import Layer
from ccpp_tui.ui.fleet_session import FleetSession
from ccpp_tui.ui.screens.compare import CompareScreen
from ccpp_tui.ui.screens.plan_settings import PlanSettingsDialog
from ccpp_tui.ui.screens.save_as import PathDialog
from ccpp_tui.ui.widgets.side_panel import PlanPanel
from tests.helpers import MAPS_DIR
from tests.ui.helpers import (
    SIZE,
    app_on,
    enter_plan_mode,
    panel_text,
    screen_of,
    status_text,
    until,
    view_of,
)

ROOM = MAPS_DIR / "room.txt"


async def plan_robots(pilot: Pilot, robots: str) -> FleetSession:
    """Type ``robots`` into the plan settings (``d``), press Plan and wait for the fleet."""
    screen = screen_of(pilot)
    await pilot.press("d")
    await until(pilot, lambda: isinstance(pilot.app.screen, PlanSettingsDialog))
    dialog = pilot.app.screen
    field = dialog.query_one("#robots", Input)
    field.value = robots
    await pilot.pause()
    await pilot.click("#ok")
    await until(pilot, lambda: screen.fleet is not None and screen.fleet.key.robots == int(robots))
    assert screen.fleet is not None
    return screen.fleet


def panel_of(pilot: Pilot) -> PlanPanel:
    return screen_of(pilot).query_one("#plan-panel", PlanPanel)


def drawn_robots(screen: MapScreen, fleet: FleetSession) -> bool:
    """The view draws each robot's marker on its cell now, in its colour."""
    for number, cell in enumerate(fleet.cells(), start=1):
        _, style = screen.view.cell_look(cell)
        team = screen.view.get_component_rich_style(f"map-view--team-{number}-robot")
        if style.bgcolor != team.bgcolor:
            return False
    return True


async def test_four_robots_from_the_settings_are_planned_stepped_and_drawn() -> None:
    grid = load_map(ROOM)
    start = grid.effective_start
    assert start is not None
    expected = plan_fleet(grid, choose_starts(grid, start, 4), "drive")
    async with app_on(ROOM).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await pilot.press("d")
        await until(pilot, lambda: isinstance(pilot.app.screen, PlanSettingsDialog))
        dialog = pilot.app.screen
        dialog.query_one("#robots", Input).value = "4"
        await pilot.pause()
        # A fleet plans with drive, as plan --robots does, unless told otherwise.
        assert dialog.query_one("#planner", Select).value == "drive"
        await pilot.click("#ok")
        await until(pilot, lambda: screen.fleet is not None)
        fleet = screen.fleet
        assert fleet is not None and screen.session is None
        assert fleet.fleet.makespan_seconds == expected.makespan_seconds
        assert np.array_equal(fleet.fleet.territories, expected.territories)
        assert "Planned 4 robots with drive" in status_text(pilot)
        view = view_of(pilot)
        # The territories tint the map; nothing but the starts is covered yet.
        assert np.count_nonzero(view.layer_cells(Layer.COVERED)) == 4
        await until(pilot, lambda: drawn_robots(screen, fleet))
        await until(pilot, lambda: "0 of 206" in panel_text(panel_of(pilot)))
        for _ in range(3):
            await pilot.press("right")
        assert fleet.step == 3
        assert np.array_equal(view.layer_cells(Layer.COVERED), fleet.visits > 0)
        await until(pilot, lambda: drawn_robots(screen, fleet))
        await until(pilot, lambda: "3 of 206" in panel_text(panel_of(pilot)))
        assert "Step 3 of 206: 3.75 s" in status_text(pilot)
        await pilot.press("left")
        assert fleet.step == 2 and fleet.positions != [3, 3, 3, 3]
        assert np.array_equal(view.layer_cells(Layer.COVERED), fleet.visits > 0)
        await pilot.press("end")
        assert fleet.at_end
        assert np.array_equal(view.layer_cells(Layer.COVERED), reachable(grid, start))
        await until(pilot, lambda: "206 of 206" in panel_text(panel_of(pilot)))
        text = panel_text(panel_of(pilot))
        assert "Makespan 256.5 s, #3" in text
        for robot in expected.robots:
            moves = len(robot.plan.xy) - 1
            assert re.search(rf"^ *{robot.number} +{moves}/{moves} ", text, re.MULTILINE)
        await pilot.press("home")
        assert fleet.step == 0 and fleet.cells() == fleet.starts
        # Edit mode takes the fleet off the map; Plan mode shows it again, unplanned.
        await pilot.press("escape")
        await until(pilot, lambda: screen.mode == "edit")
        assert not view.layer_cells(Layer.COVERED).any()
        await pilot.press("f3")
        await until(pilot, lambda: drawn_robots(screen, fleet))
        assert screen.fleet is fleet


async def test_playing_a_fleet_steps_every_robot_and_stops_at_the_makespan() -> None:
    async with app_on(MAPS_DIR / "table2-10x10.txt").run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        fleet = await plan_robots(pilot, "3")
        await pilot.press("plus", "plus", "plus")  # 20 -> 100 steps a second
        await pilot.press("space")
        await until(pilot, lambda: fleet.at_end and not screen.playing)
        assert status_text(pilot).startswith(f"Done: {fleet.total} steps")
        assert (
            np.array_equal(screen.view.layer_cells(Layer.COVERED), fleet.visits > 0)
            and fleet.covered_count == fleet.fleet.reachable
        )


async def test_bad_robot_counts_are_refused_in_the_dialog() -> None:
    async with app_on(ROOM).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("d")
        await until(pilot, lambda: isinstance(pilot.app.screen, PlanSettingsDialog))
        dialog = pilot.app.screen
        error = dialog.query_one(".dialog-error")
        for count in ("0", "65", "two", ""):
            dialog.query_one("#robots", Input).value = count
            await pilot.click("#ok")
            await until(
                pilot, lambda: "robots: expected a whole number from 1 to 64" in str(error.render())
            )
            assert pilot.app.screen is dialog


async def test_more_robots_than_cells_is_said_not_planned() -> None:
    grid = Grid(np.zeros((2, 2), dtype=bool))
    async with app_on(grid).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await pilot.press("d")
        await until(pilot, lambda: isinstance(pilot.app.screen, PlanSettingsDialog))
        pilot.app.screen.query_one("#robots", Input).value = "5"
        await pilot.click("#ok")
        await until(pilot, lambda: "Cannot plan: 5 robots, but only 4" in status_text(pilot))
        assert screen.fleet is None and not screen.planning


async def test_escape_while_a_big_fleet_plans_goes_back_to_edit_mode() -> None:
    rng = np.random.default_rng(21)
    grid = Grid(rng.random((300, 300)) < 0.1)
    async with app_on(grid).run_test(size=SIZE) as pilot:
        screen = screen_of(pilot)
        screen.robots = 8
        await pilot.press("f3")
        await until(pilot, lambda: screen.planning)
        await pilot.press("escape")  # the keys answer while the thread plans
        await until(pilot, lambda: screen.mode == "edit" and not screen.planning)
        assert "Planning cancelled" in status_text(pilot)


async def test_the_panel_keeps_many_robots_to_its_rows_at_80x24() -> None:
    async with app_on(ROOM).run_test(size=(80, 24)) as pilot:
        await enter_plan_mode(pilot)
        await plan_robots(pilot, "16")
        panel = panel_of(pilot)
        await until(pilot, lambda: "16 robots" in panel_text(panel))
        console = Console(width=panel.content_size.width, record=True, file=open("/dev/null", "w"))  # noqa: SIM115
        console.print(panel.content)
        lines = console.export_text().splitlines()
        # Nothing wraps: each row is one line, and the robots past the room are one row.
        assert [line.split()[0] for line in lines[:6]] == [
            "Step",
            "Clock",
            "Play",
            "Covered",
            "Makespan",
            "Bound",
        ]
        assert lines[-1].split()[:3] == ["…", "9", "more"]
        assert len(lines) <= 24 - 4


async def test_compare_ranks_the_planners_as_fleets_by_makespan() -> None:
    path = MAPS_DIR / "table2-10x10.txt"
    grid = load_map(path)
    expected = compare_fleets([(path.name, grid)], 3)
    async with app_on(path).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        screen = screen_of(pilot)
        await plan_robots(pilot, "3")
        await pilot.press("c")
        await until(pilot, lambda: isinstance(pilot.app.screen, CompareScreen))
        compare = pilot.app.screen
        assert isinstance(compare, CompareScreen)
        assert "as 3 robots" in compare.title_text
        shown = {row.planner: row.stats.drive_seconds for row in compare.rows}
        assert shown == {row.planner: row.stats.drive_seconds for row in expected}
        await pilot.press("escape")
        await until(pilot, lambda: pilot.app.screen is screen)


async def test_exporting_a_fleet_writes_the_files_plan_robots_writes(tmp_path: Path) -> None:
    cli = tmp_path / "cli"
    cli.mkdir()
    assert (
        main(
            [
                "plan",
                str(ROOM),
                "--robots",
                "4",
                "--csv",
                str(cli / "room.csv"),
                "--geojson",
                str(cli / "room.geojson"),
                "--png",
                str(cli / "room.png"),
            ]
        )
        == 0
    )
    async with app_on(ROOM).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await plan_robots(pilot, "4")
        for name in ("room.csv", "room.geojson", "room.png"):
            await pilot.press("ctrl+e")
            await until(pilot, lambda: isinstance(pilot.app.screen, PathDialog))
            pilot.app.screen.query_one(Input).value = str(tmp_path / name)
            await pilot.press("enter")
            await until(pilot, lambda: status_text(pilot).startswith("Exported 4 robots"))
    for number in range(1, 5):
        written = (tmp_path / f"room-r{number}.csv").read_text()
        assert written == (cli / f"room-r{number}.csv").read_text()
    assert (tmp_path / "room.geojson").read_text() == (cli / "room.geojson").read_text()
    assert (tmp_path / "room.png").read_bytes() == (cli / "room.png").read_bytes()
    assert not (tmp_path / "room.csv").exists()


async def test_exporting_a_fleet_over_its_robots_files_asks_first(tmp_path: Path) -> None:
    old = tmp_path / "room-r2.csv"
    old.write_text("keep me")
    async with app_on(ROOM).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        await plan_robots(pilot, "4")
        await pilot.press("ctrl+e")
        await until(pilot, lambda: isinstance(pilot.app.screen, PathDialog))
        dialog = pilot.app.screen
        dialog.query_one(Input).value = str(tmp_path / "room.csv")
        await pilot.press("enter")
        error = dialog.query_one(".dialog-error")
        await until(pilot, lambda: f"{old} exists: press enter again" in str(error.render()))
        assert old.read_text() == "keep me" and not (tmp_path / "room-r1.csv").exists()
        await pilot.press("enter")
        await until(pilot, lambda: status_text(pilot).startswith("Exported 4 robots"))
    assert "step,x,y,kind" in old.read_text()
