"""Plan mode with K robots: a fleet planned, drawn, stepped on its clock, compared and exported.

With a robots count above 1 in the plan settings (``d``), Plan mode plans
the map as ``ccpp-tui plan --robots K`` does, in its planning thread, and
holds a :class:`~ccpp_tui.ui.fleet_session.FleetSession` instead of a
single robot's session.  The map shows each robot's territory tinted in its
colour, what the robots have covered so far strong, and each robot's
marker; the step keys move every robot by one step of the fleet's clock
(one move's time), Home and End go to the first and the last step.  Compare
(``c``) ranks the planners as fleets by makespan, and export writes a file
a robot, as the command line does.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ccpp_tui.fleet.compare import compare_fleets
from ccpp_tui.planner.compare import Comparison
from ccpp_tui.planner.registry import planner_names
from ccpp_tui.ui.drawing.look import Layer, robot_marker_class
from ccpp_tui.ui.fleet_session import FleetSession
from ccpp_tui.ui.modes.base import ModeScreen
from ccpp_tui.ui.planning import PlanKey, Playback
from ccpp_tui.ui.screens.compare import CompareScreen
from ccpp_tui.ui.widgets.legend import Legend
from ccpp_tui.ui.widgets.side_panel import FleetState, PlanPanel

#: the Plan panel's lines besides the robots' rows (at 24 lines, 8 robots' rows fit)
PANEL_LINES = 16


class FleetMode(ModeScreen):
    """A fleet's drawing, stepping, panel, comparison and export, mixed into Plan mode."""

    #: the fleet Plan mode steps through, when the robots count is above 1
    fleet: FleetSession | None = None
    # Plan mode's playback, shared with one robot's plan
    playback: Playback
    playing: bool
    _panel_shown_at: float

    # -- hooks Plan mode provides ---------------------------------------------

    def pause(self) -> None:
        raise NotImplementedError

    def _request_panel(self) -> None:
        raise NotImplementedError

    def clock(self) -> float:
        raise NotImplementedError

    def plan_key(self) -> PlanKey | None:
        raise NotImplementedError

    # -- drawing and stepping --------------------------------------------------

    def show_fleet(self) -> None:
        """Draw the fleet as it is now: territories, what is covered, the robots."""
        fleet = self.fleet
        assert fleet is not None
        view = self.view
        view.show_planner(None)
        view.set_owners(fleet.fleet.territories)
        view.set_layer(Layer.COVERED, fleet.covered)
        view.set_robots(list(zip(fleet.cells(), fleet.headings(), strict=True)))
        self.query_one("#legend-plan", Legend).robots = len(fleet.robots)
        self.show_fleet_panel()
        self.show_cursor()

    def hide_fleet(self) -> None:
        """Take the fleet off the map (another mode, or one robot's plan, is drawn)."""
        view = self.view
        view.set_owners(None)
        view.set_robots(())
        view.set_layer(Layer.COVERED, ())
        self.query_one("#legend-plan", Legend).robots = 1

    def fleet_moved(self, said: str | None = None) -> None:
        """Redraw the fleet after its robots moved (each step touches a few rows only)."""
        fleet = self.fleet
        assert fleet is not None
        view = self.view
        view.set_layer(Layer.COVERED, fleet.covered)
        cells = fleet.cells()
        view.set_robots(list(zip(cells, fleet.headings(), strict=True)))
        view.scroll_to_cell(cells[0], jump=True)
        self.status(said or f"Step {fleet.step:,} of {fleet.total:,}: {fleet.seconds_now:,.2f} s")

    def step_fleet(self, direction: int) -> None:
        """Every robot one step of the fleet's clock forward (``direction`` 1) or back (-1)."""
        fleet = self.fleet
        assert fleet is not None
        at = fleet.step
        said = None
        if not 0 <= at + direction <= fleet.total:
            said = "At the last step: coverage is complete" if direction > 0 else "At step 0"
        self.fleet_to(at + direction, said)

    def fleet_to(self, step: int, said: str | None = None) -> None:
        """Every robot where it is at ``step`` (paused); ``said`` on the status line."""
        assert self.fleet is not None
        self.pause()
        self.fleet.go_to(step)
        self.fleet_moved(said)
        self._request_panel()

    def play_fleet(self, due: int) -> None:
        """A playback tick: ``due`` steps on; at the last step playback stops."""
        fleet = self.fleet
        assert fleet is not None
        if due:
            fleet.forward(due)
            self.fleet_moved()
            self._request_panel()
        if fleet.at_end:
            self.pause()
            self.status(f"Done: {fleet.total:,} steps, makespan {fleet.seconds_now:,.2f} s")

    def fleet_state(self) -> FleetState:
        fleet = self.fleet
        assert fleet is not None
        plan = fleet.fleet
        styles = [
            self.view.get_component_rich_style(robot_marker_class(robot.number))
            for robot in plan.robots
        ]
        return FleetState(
            step=fleet.step,
            total=fleet.total,
            seconds=fleet.seconds_now,
            makespan=plan.makespan_seconds,
            lower_bound=plan.lower_bound_seconds,
            covered=fleet.covered_count,
            reachable=plan.reachable,
            robots=fleet.now(),
            styles=styles,
            planner=plan.planner,
            speed=self.playback.speed,
            playing=self.playing,
            rows=max(3, self.size.height - PANEL_LINES),
        )

    def show_fleet_panel(self) -> None:
        if self.fleet is None or self.mode != "plan" or self.job is not None:
            return
        self._panel_shown_at = self.clock()
        self.query_one("#plan-panel", PlanPanel).show_fleet(self.fleet_state())
        self.show_cursor()

    def fleet_cursor_details(self, x: int, y: int) -> list[str]:
        fleet = self.fleet
        assert fleet is not None
        owner = int(fleet.fleet.territories[y, x])
        details = [f"robot {owner}'s"] if owner else []
        if fleet.visits[y, x]:
            details.append("covered")
        return details

    def compare_fleet(self, key: PlanKey, picked: Callable[[str | None], None]) -> None:
        """Plan the map as a fleet of ``key.robots`` with every planner, then show them by makespan.

        In a background job, planning a snapshot; escape ends it at once (the
        planning in its thread finishes there and is dropped).
        """
        grid = self.document.grid.copy()
        name = self.document.name

        def compare(cancelled: Callable[[], bool]) -> list[Comparison]:
            return compare_fleets([(name, grid)], key.robots, planner_names(), cancelled=cancelled)

        def compared(rows: list[Comparison] | None, cancelled: bool) -> None:
            if cancelled or not rows or key != self.plan_key() or self.mode != "plan":
                return  # cancelled, or the map, start, order or robots changed: stale
            self.status("Compared by makespan: pick a planner and press enter")
            title = f"Planners on {rows[0].map} as {key.robots} robots (drive s: the makespan)"
            self.app.push_screen(CompareScreen(title, rows, key.planner), picked)

        self.run_job(
            f"Comparing the planners as {key.robots} robots", compare, compared, detached=True
        )

    def export_fleet(self) -> None:
        """Ask for a file and write the fleet's export there: one file a robot where the
        command line writes one (``room-r1.csv``, ...), one GeoJSON collection, one picture."""
        from ccpp_tui.export.targets import fleet_files, format_for_name, write_fleet_export

        fleet = self.fleet
        assert fleet is not None
        count = len(fleet.robots)
        source = self.document.name

        def files(path: Path) -> list[Path]:
            return [Path(name) for name in fleet_files(format_for_name(path), str(path), count)]

        def write(path: Path) -> str:
            fmt = format_for_name(path)
            names = write_fleet_export(fmt, fleet.fleet, fleet.grid, str(path), source=source)
            shown = names[0] if len(names) == 1 else f"{names[0]} … {names[-1]}"
            return f"Exported {count} robots' plans to {shown} ({fmt.kind})"

        self.export_to(
            f"Export the plans of {count} robots",
            ".csv",
            "one file a robot (-r1, -r2, ...), but one .geojson and one .png",
            write,
            files,
        )
