"""The small slips of the app's words: plurals, stale messages, rows that do not apply."""

from __future__ import annotations

import os

from rich.console import Console
from textual.widgets import Static

from ccpp_tui.maps.grid import Grid
from ccpp_tui.maps.text import parse_map
from tests.helpers import MAPS_DIR
from tests.ui.helpers import app_on, enter_plan_mode, screen_of, status_text, until, view_of


def plan_panel_lines(pilot) -> list[str]:  # type: ignore[no-untyped-def]
    """The Plan panel's lines at its width on screen (the side column scrolls the rest)."""
    panel = screen_of(pilot).query_one("#plan-panel", Static)
    console = Console(width=panel.size.width, record=True, file=open(os.devnull, "w"))  # noqa: SIM115
    console.print(panel.content)
    return [line.rstrip() for line in console.export_text().splitlines()]


async def test_one_unreachable_cell_is_one_free_cell() -> None:
    grid = parse_map("S..#.\n...##\n.....\n", "one.txt")  # (4, 2) is walled off
    async with app_on(grid).run_test(size=(80, 24)) as pilot:
        await enter_plan_mode(pilot)
        await pilot.press("end")  # the plan's own numbers, unreachable cells among them
        await until(
            pilot, lambda: any("Unreachable" in line for line in plan_panel_lines(pilot)), 30
        )
        row = next(line for line in plan_panel_lines(pilot) if "Unreachable" in line)
        assert row.endswith("1 free cell"), row


async def test_a_drawn_rectangle_says_what_it_drew() -> None:
    async with app_on(Grid.blank(12, 8)).run_test(size=(80, 24)) as pilot:
        view_of(pilot).cursor = (2, 2)
        await pilot.press("r", "space", "right", "right", "up", "space")
        assert status_text(pilot) == "Drew a rectangle of 6 cells (ctrl+z undoes it)"


async def test_a_step_back_after_end_says_where_it_is() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        _, session = await enter_plan_mode(pilot)
        await pilot.press("end")
        await until(pilot, lambda: status_text(pilot).startswith("At the last move"))
        await pilot.press("left", "left")
        await until(pilot, lambda: session.step == session.total - 2)
        assert status_text(pilot) == f"Move {session.total - 2:,} of {session.total:,}"


async def test_planners_that_do_not_plan_by_cost_show_no_c_cost_and_play_fits() -> None:
    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        screen = screen_of(pilot)
        screen.planner_name = "boustrophedon"
        await enter_plan_mode(pilot)
        await until(pilot, lambda: any("Step" in line for line in plan_panel_lines(pilot)))
        lines = plan_panel_lines(pilot)
        assert not any("C-cost" in line for line in lines)
        play = [line for line in lines if "Play" in line]
        assert len(play) == 1 and play[0].endswith("paused, 20/s")
        assert not any("C-cost" in part for part in status_text(pilot).split("·"))


async def test_the_palettes_export_names_every_format() -> None:
    from ccpp_tui.ui.palette import ScreenActionsProvider

    async with app_on(MAPS_DIR / "room.txt").run_test(size=(80, 24)) as pilot:
        screen, _ = await enter_plan_mode(pilot)
        provider = ScreenActionsProvider(screen)
        hits = [hit async for hit in provider.search("export")]
        export = next(hit for hit in hits if str(hit.text) == "Export")
        assert "GeoJSON or PNG" in str(export.help)
