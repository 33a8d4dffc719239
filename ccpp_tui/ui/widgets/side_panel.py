"""The side panels: what the editor is doing (Edit mode) and the plan's numbers (Plan mode:
one robot's, or a fleet's)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rich.style import Style
from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from ccpp_tui.maps.grid import Cell
from ccpp_tui.maps.shapes import Tool
from ccpp_tui.planner import Move, MoveKind, PlanStats
from ccpp_tui.ui.fleet_session import RobotNow


def _table() -> Table:
    # Values wrap at a narrow panel rather than being cut ("Covera… 100.0% (130,…").
    table = Table.grid(padding=(0, 1))
    table.add_column(style="bold", no_wrap=True)
    table.add_column(overflow="fold")
    return table


@dataclass(frozen=True)
class EditState:
    """What the Edit panel shows."""

    tool: Tool
    erase: bool
    corner: Cell | None
    width: int
    height: int
    obstacles: int
    start: Cell | None
    undo: str | None
    redo: str | None


class EditPanel(Static):
    """The tool in hand, the map's counts, and what undo and redo would do."""

    def show(self, state: EditState) -> None:
        table = _table()
        table.add_row("Tool", state.tool.value)
        table.add_row("Paints", "free (eraser)" if state.erase else "obstacle")
        if state.tool.is_shape:
            corner = (
                "space or drag"
                if state.corner is None
                else f"({state.corner[0]}, {state.corner[1]}); space ends"
            )
            table.add_row("Corner", corner)
        table.add_row("", "")
        table.add_row("Size", f"{state.width} x {state.height}")
        cells = state.width * state.height
        table.add_row("Obstacles", f"{state.obstacles:,} ({state.obstacles / cells:.0%})")
        table.add_row("Free", f"{cells - state.obstacles:,}")
        start = (
            "lowest free cell" if state.start is None else f"({state.start[0]}, {state.start[1]})"
        )
        table.add_row("Start", start)
        table.add_row("", "")
        table.add_row("Undo", state.undo or Text("nothing", style="dim"))
        table.add_row("Redo", state.redo or Text("nothing", style="dim"))
        self.update(table)


@dataclass(frozen=True)
class PlanState:
    """What the Plan panel shows."""

    step: int
    total: int
    stats: PlanStats
    move: Move
    cost: int | None
    order: str
    start: Cell
    speed: int
    playing: bool
    #: the planner plans by C-cost (the paper's does; boustrophedon, drive... do not)
    uses_costs: bool = True
    floor_covered: float | None = None


def _duration(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    if hours:
        return f"{hours} h {minutes:02d} min"
    return f"{minutes} min {secs:02d} s" if minutes else f"{secs} s"


class PlanPanel(Static):
    """Step k of n and the metrics of the path so far, as ``ccpp-tui plan`` reports them."""

    def show(self, state: PlanState) -> None:
        stats = state.stats
        table = _table()
        table.add_row("Step", f"{state.step:,} of {state.total:,}")
        # Short, so that the 30-column panel at 80 columns keeps it on one line.
        play = Text("playing", style="bold") if state.playing else Text("paused")
        table.add_row("Play", play + Text(f", {state.speed}/s"))
        table.add_row("", "")
        table.add_row("Coverage", f"{stats.coverage:.1%}")
        table.add_row("Covered", f"{stats.covered:,} of {stats.reachable:,}")
        table.add_row("Moves", f"{stats.moves:,}")
        table.add_row("Revisits", f"{stats.revisits:,}")
        table.add_row("Turns", f"{stats.turns:,}")
        table.add_row("Backtracks", f"{stats.backtracks:,}")
        table.add_row("Drive time", _duration(stats.drive_seconds))
        table.add_row("", "")
        move = state.move
        kind = move.kind.value
        if move.kind is MoveKind.BACKTRACK:
            kind += " (revisit)" if move.revisit else " (arrives)"
        table.add_row("Move", kind)
        table.add_row("Robot at", f"({move.cell[0]}, {move.cell[1]})")
        if state.uses_costs:
            table.add_row("C-cost", "∞" if state.cost is None else str(state.cost))
        table.add_row("", "")
        table.add_row("Order", state.order)
        table.add_row("Start", f"({state.start[0]}, {state.start[1]})")
        if stats.unreachable:
            cells = "free cell" if stats.unreachable == 1 else "free cells"
            table.add_row("Unreachable", f"{stats.unreachable:,} {cells}")
        if state.floor_covered is not None:
            # The whole metric path's, edge passes included: not a figure of the step.
            table.add_row("Floor swept", f"{state.floor_covered:.1%} (whole path)")
        self.update(table)

    def show_fleet(self, state: FleetState) -> None:
        """A fleet's step, clock and makespan, then a row a robot: moves so far, drive time."""
        table = _table()
        table.add_row("Step", f"{state.step:,} of {state.total:,}")
        # Seconds to the tenth, as the fleet's clock steps in moves' times (1.25 s),
        # and as the robots' times differ by turns and waits (1 s, 0.5 s).
        table.add_row("Clock", f"{state.seconds:,.1f} of {state.makespan:,.1f} s")
        play = Text("playing", style="bold") if state.playing else Text("paused")
        table.add_row("Play", play + Text(f", {state.speed}/s"))
        table.add_row("Covered", f"{state.covered / state.reachable:.1%} of {state.reachable:,}")
        slowest = max(state.robots, key=lambda robot: robot.drive_seconds)
        table.add_row("Makespan", f"{state.makespan:,.1f} s, #{slowest.number}")
        table.add_row("Bound", f"{state.lower_bound:,.1f} s")
        robots = Table.grid(padding=(0, 1))
        robots.add_column(justify="right", style="bold", no_wrap=True)
        robots.add_column(justify="right", no_wrap=True)
        robots.add_column(justify="right", no_wrap=True)
        robots.add_row("#", "moves", "drive", style="dim")
        shown = state.robots
        if len(shown) > state.rows:
            shown = shown[: max(1, state.rows - 1)]
        for robot, colour in zip(shown, state.styles, strict=False):
            moves = f"{robot.moves:,}/{robot.total_moves:,}"
            style = "dim" if robot.done else ""
            number = Text(str(robot.number), style=colour)
            robots.add_row(number, Text(moves, style=style), f"{robot.drive_seconds:,.1f} s")
        if len(shown) < len(state.robots):
            robots.add_row("…", f"{len(state.robots) - len(shown)} more", "")
        outer = Table.grid()
        outer.add_column()
        outer.add_row(table)
        outer.add_row("")
        outer.add_row(f"{len(state.robots)} robots, {state.planner}")
        outer.add_row(robots)
        self.update(outer)

    def show_planning(self, text: str) -> None:
        self.update(Text(text, style="italic"))


@dataclass(frozen=True)
class FleetState:
    """What the Plan panel shows for a fleet."""

    step: int
    total: int
    #: the fleet's clock now, and when the last robot is done
    seconds: float
    makespan: float
    lower_bound: float
    covered: int
    reachable: int
    robots: Sequence[RobotNow]
    #: each robot's colour, as the map draws its marker
    styles: Sequence[Style]
    planner: str
    speed: int
    playing: bool
    #: the most rows of robots shown (the rest are one "… N more" row)
    rows: int
