"""Plan mode: step, play and jump through a planner over the map as it is now.

A :class:`~ccpp_tui.ui.planning.PlanSession` owns the core planner (the
paper's by default; ``d`` picks another, and ``c`` compares them all on the
map); it remembers the document revision, start, order and planner it was
made for, so any edit makes it stale and entering Plan mode again plans anew,
in a thread, so a big map never freezes the screen.  With a robots count
above 1 (``d`` too) it plans and steps a fleet instead (:mod:`.fleet`).
The keys are ``PLAN_KEYS`` in ``ui/keys.py``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from textual import on, work
from textual.timer import Timer
from textual.worker import get_current_worker

from ccpp_tui.fleet import FleetCancelled
from ccpp_tui.maps.document import EditRefused, MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Move, Plan
from ccpp_tui.planner.compare import Comparison, compare_map
from ccpp_tui.planner.registry import create, planner_info, planner_names
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.fleet_session import FleetSession
from ccpp_tui.ui.long_lived import freeze_long_lived
from ccpp_tui.ui.messages import FleetReady, PlanFailed, PlanReady
from ccpp_tui.ui.modes.base import JOB_TICK, PreferencesChanged, Result
from ccpp_tui.ui.modes.fleet import FleetMode
from ccpp_tui.ui.planning import (
    CANCEL_CHECK_MOVES,
    PlanCancelled,
    PlanKey,
    PlanSession,
    Playback,
    faster,
    slower,
)
from ccpp_tui.ui.screens.compare import CompareScreen
from ccpp_tui.ui.screens.plan_settings import PlanSettings, PlanSettingsDialog
from ccpp_tui.ui.widgets.side_panel import PlanPanel, PlanState

#: playback ticks a second; each tick makes as many planner steps as the speed owes
PLAY_FPS = 30
#: the Plan panel's metrics are recomputed at most this often (seconds)
PANEL_INTERVAL = 0.1
#: moves drawn one by one; a farther jump runs as a background job, which
#: builds the trail of the planner's new state for the view
MOVES_DRAWN_SINGLY = 2000
#: the actions that move the planner: they wait while a job moves it
MOVES_THE_PLANNER = frozenset({"step", "play", "home", "end", "next_backtrack"})


class PlanMode(FleetMode):
    """Plan mode's actions, playback and planning thread, mixed into the map screen."""

    #: the clock playback and the panel's pacing follow (tests put in their own)
    clock: Callable[[], float] = staticmethod(time.monotonic)

    def __init__(self, document: MapDocument, **kwargs: str) -> None:
        super().__init__(document, **kwargs)
        self.session: PlanSession | None = None
        #: robots to plan for; above 1, :attr:`fleet` holds their plan, not :attr:`session`
        self.robots = 1
        self._planning: PlanKey | None = None
        #: when Plan mode's planning began (for its line on the status bar)
        self._planning_began = 0.0
        self.playback = Playback()
        self.playing = False
        self._play_timer: Timer | None = None
        self._panel_shown_at = 0.0
        self._panel_due = False

    def start_plan_timers(self) -> None:
        """Start the playback and panel timers (call once, when mounted)."""
        self._play_timer = self.set_interval(1 / PLAY_FPS, self._play_tick, pause=True)
        self.set_interval(PANEL_INTERVAL, self._flush_panel)
        self.set_interval(JOB_TICK, self._show_planning)

    def plan_action_state(self, action: str) -> bool | None:
        """Whether a Plan mode action can run now (None: shown, but disabled)."""
        planned = self.session is not None or self.fleet is not None
        if action in MOVES_THE_PLANNER and (self.job is not None or not planned):
            return None  # a jump is moving the planner in the background, or it is planning
        if action == "next_backtrack" and self.fleet is not None:
            return None  # a fleet steps on its clock, not by one planner's episodes
        if action == "export":
            return planned or None
        return True

    def cursor_details(self, x: int, y: int) -> list[str]:
        if self.mode == "plan" and self.fleet is not None:
            return self.fleet_cursor_details(x, y)
        if self.mode != "plan" or self.session is None:
            return []
        planner = self.session.planner
        details = []
        if planner_info(self.session.key.planner).uses_costs:
            cost = planner.cost(x, y)
            details.append(f"C-cost {'∞' if cost is None else cost}")
        if planner.is_covered(x, y):
            details.append("covered")
        return details

    # -- planning ----------------------------------------------------------

    def plan_key(self) -> PlanKey | None:
        start = self.document.grid.effective_start
        if start is None:
            return None
        return PlanKey(self.document.revision, start, self.order, self.planner_name, self.robots)

    def ensure_plan(self) -> None:
        key = self.plan_key()
        if key is None:
            self.refuse("The map has no free cell to start from")
            return
        if self.session is not None and self.session.key == key:
            self._show_session()
            return
        if self.fleet is not None and self.fleet.key == key:
            self.show_fleet()
            return
        self.pause()
        self.session = None
        self.fleet = None
        self.hide_fleet()
        self.view.show_planner(None)
        self._planning = key
        self._planning_began = time.monotonic()
        panel = self.query_one("#plan-panel", PlanPanel)
        panel.show_planning(f"Planning {self.document.grid.width}x{self.document.grid.height}…")
        self._show_planning()
        self.refresh_bindings()  # escape cancels it
        self._plan_in_thread(key)

    @property
    def planning(self) -> bool:
        """Plan mode's planner is planning the map in its thread."""
        return self._planning is not None

    def _show_planning(self) -> None:
        """The planning's line on the status bar, as a background job's: its time, escape."""
        if self._planning is not None and self.mode == "plan":
            seconds = time.monotonic() - self._planning_began
            grid = self.document.grid
            self.status(f"Planning {grid.width}x{grid.height}… {seconds:.1f} s (escape cancels)")

    def action_cancel_job(self) -> None:
        if self.job is None and self.planning:
            self.cancel_planning()
        else:
            super().action_cancel_job()

    def cancel_planning(self) -> None:
        """Escape while Plan mode plans: stop the planner's thread and go back to Edit mode."""
        self._planning = None
        self.workers.cancel_group(self, "plan")
        self.refresh_bindings()
        self.mode = "edit"
        self.status("Planning cancelled: back in Edit mode (F3 plans again)")

    @work(thread=True, exclusive=True, group="plan", exit_on_error=False)
    def _plan_in_thread(self, key: PlanKey) -> None:
        # A snapshot of the map: the planner must not see later edits.
        grid = self.document.grid.copy()
        worker = get_current_worker()
        if key.robots > 1:
            try:
                fleet = FleetSession(grid, key, cancelled=lambda: worker.is_cancelled)
            except FleetCancelled:
                return
            except (ValueError, MemoryError) as error:
                self.post_message(PlanFailed(key, str(error)))
                return
            self.post_message(FleetReady(fleet))
            return
        try:
            session = PlanSession(
                grid,
                key.start,
                key.order,
                key.revision,
                cancelled=lambda: worker.is_cancelled,
                planner_name=key.planner,
            )
        except PlanCancelled:
            return
        except (ValueError, MemoryError) as error:
            self.post_message(PlanFailed(key, str(error)))
            return
        self.post_message(PlanReady(session))

    @on(PlanReady)
    def _plan_ready(self, message: PlanReady) -> None:
        if message.session.key != self._planning:
            return  # an older request, overtaken by an edit
        self._planning = None
        self.refresh_bindings()
        self.session = message.session
        if self.mode == "plan":
            self._show_session()
            session = self.session
            self.status(
                f"Planned {session.total:,} moves with {session.key.planner}:"
                " → steps, space plays, c compares, ? lists keys"
            )
        self.refresh_bindings()

    @on(FleetReady)
    def _fleet_ready(self, message: FleetReady) -> None:
        if message.session.key != self._planning:
            return  # an older request, overtaken by an edit
        self._planning = None
        self.fleet = fleet = message.session
        if self.mode == "plan":
            self.show_fleet()
            plan = fleet.fleet
            self.status(
                f"Planned {len(plan.robots)} robots with {plan.planner}: makespan"
                f" {plan.makespan_seconds:,.1f} s in {fleet.total:,} steps; → steps them all"
            )
        self.refresh_bindings()

    @on(PlanFailed)
    def _plan_failed(self, message: PlanFailed) -> None:
        if message.key == self._planning:
            self._planning = None
            self.refresh_bindings()
            self.refuse(f"Cannot plan: {message.reason}")

    def _show_session(self) -> None:
        session = self.session
        assert session is not None
        self.view.show_planner(
            session.planner,
            costs=planner_info(session.key.planner).uses_costs,
            trail=session.trail,
        )
        session.trail = self.view.trail  # follows every step from now on
        self.show_plan_panel()
        self.show_cursor()

    def plan_for_monitor(
        self,
        prepare: Callable[[Grid, Plan, Callable[[], bool]], Result | None],
        done: Callable[[Result | None], None],
    ) -> None:
        """Plan the map as it is now for the monitor, in a background job.

        In the job's thread ``prepare(grid, plan, cancelled)`` gets a snapshot
        of the map and its complete plan (Plan mode's, when it has it) and
        makes what the monitor needs of them (``None`` when ``cancelled()``
        says so); then ``done(prepared)`` runs on the UI thread (``None`` if
        it was cancelled).  ``ValueError`` if the map has no free cell.

        The job shares nothing with the app, so escape ends it at once: the
        pieces it cannot stop in the middle (making a planner, its plan, the
        run's state: seconds each on a 4096x4096 map) are left to finish in
        their thread, which then stops, and their result is dropped.
        """
        key = self.plan_key()
        if key is None:
            raise ValueError("the map has no free cell")
        known = self.session.plan if self.session is not None and self.session.key == key else None
        # The snapshot is taken here, on the UI thread, before the worker starts (and
        # copied: the monitor's run adds the obstacles it keeps to its map).
        grid = self.document.grid.copy()

        def plan(cancelled: Callable[[], bool]) -> Result | None:
            result = known
            if result is None:
                planner = create(key.planner, grid, key.start, key.order)
                freeze_long_lived(grid.width * grid.height)  # its lists of millions of items
                while planner.advance(CANCEL_CHECK_MOVES):
                    if cancelled():
                        return None
                result = planner.plan()
            if cancelled():
                return None
            return prepare(grid, result, cancelled)

        self.run_job(
            f"Planning {grid.width}x{grid.height} for the monitor",
            plan,
            lambda prepared, cancelled: done(None if cancelled else prepared),
            detached=True,
        )

    # -- stepping and playing ------------------------------------------------

    def _sync_view(self, trail: Trail | None = None) -> None:
        """Redraw the planner's whole state; the session keeps the view's new trail.

        (A session holding an older trail would show it on coming back to
        Plan mode, and keep a long path's arrays alive for nothing.)
        """
        self.view.sync_planner(trail)
        if self.session is not None:
            self.session.trail = self.view.trail

    def _draw_moves(self, moves: Sequence[Move], forward: bool) -> None:
        view = self.view
        if len(moves) > MOVES_DRAWN_SINGLY:
            self._sync_view()
        elif forward:
            for move in moves:
                view.follow_move(move)
        else:
            for move in moves:
                view.undo_move(move)
        if moves and self.session is not None:
            view.scroll_to_cell(self.session.planner.position, jump=True)
        self._request_panel()

    def action_step(self, direction: int) -> None:
        """One move forward (``direction`` 1) or back (-1), exactly (a fleet: one step)."""
        if self.fleet is not None:
            self.step_fleet(direction)
            return
        session = self.session
        if session is None:
            return
        self.pause()
        forward = direction > 0
        moves = session.forward(1) if forward else session.back(1)
        if not moves:
            self.status("At the last move: coverage is complete" if forward else "At move 0")
        else:
            # A step replaces what an earlier jump said ("At the last move, 631").
            self.status(f"Move {session.step:,} of {session.total:,}")
        self._draw_moves(moves, forward=forward)

    def action_home(self) -> None:
        if self.fleet is not None:
            self.fleet_to(0, "Back at step 0")
            return
        if self.session is None:
            return
        self.pause()
        self.session.home()
        self._sync_view()
        self._request_panel()
        self.status("Back at move 0")

    def action_end(self) -> None:
        if self.fleet is not None:
            total = self.fleet.total
            self.fleet_to(total, f"At the last step, {total:,}: every robot is done")
            return
        session = self.session
        if session is not None:
            self.pause()
            self._jump(session, session.total, f"At the last move, {session.total:,}")

    def action_next_backtrack(self) -> None:
        session = self.session
        if session is None:
            return
        self.pause()
        target = session.next_backtrack()
        if target is None:
            self.status("No backtrack after this move")
            return
        arrived = f"Backtrack begins at move {target:,}"
        if target - session.step > MOVES_DRAWN_SINGLY:
            self._jump(session, target, arrived)
            return
        moves = session.forward(target - session.step)
        self._draw_moves(moves, forward=True)
        self.status(arrived)

    def _jump(self, session: PlanSession, target: int, arrived: str) -> None:
        """Move the planner to move ``target`` in a job that follows it with the view's trail."""
        shown = session.trail  # the view's, at the planner's move
        xy, codes = session.plan.xy, session.plan.codes

        def jump(cancelled: Callable[[], bool]) -> Trail:
            planner = session.planner
            at = planner.steps
            if shown is not None and len(shown) == at + 1:
                trail = shown.copy()  # the view keeps drawing its own meanwhile
            else:
                trail = Trail.of_planner(planner)
            trail.reserve(target + 1)
            # A slice at a time, looking for escape after each.  The trail follows each
            # slice (from the plan's path, which the planner makes again move for move),
            # so that a stop finds it ready: built whole after the stop, it would hold
            # escape up for seconds on a 4096x4096 map.
            while at < target:
                if not planner.advance(min(CANCEL_CHECK_MOVES, target - at)):
                    break
                trail.extend(xy[at + 1 : planner.steps + 1], codes[at + 1 : planner.steps + 1])
                at = planner.steps
                if cancelled():
                    break
            return trail

        def landed(trail: Trail, cancelled: bool) -> None:
            session.trail = trail
            if session is not self.session or self.mode != "plan":
                return  # shown with this trail when Plan mode shows the session again
            self.view.sync_planner(trail)
            self.view.scroll_to_cell(session.planner.position, jump=True)
            self.show_plan_panel()
            self.status(f"Stopped at move {session.step:,}" if cancelled else arrived)

        self.run_job(f"Jumping to move {target:,}", jump, landed)

    def action_play(self) -> None:
        session = self.session or self.fleet
        if session is None:
            return
        if self.playing:
            self.pause()
            self.status("Paused")
            return
        if self.fleet is not None and self.fleet.at_end:
            self.fleet_to(0)
        elif self.session is not None and self.session.at_end:
            self.session.home()
            self._sync_view()
        self.playing = True
        self.playback.start(self.clock())
        assert self._play_timer is not None
        self._play_timer.resume()
        self.status(f"Playing at {self.playback.speed} steps/s; space pauses")
        self._request_panel()

    def pause(self) -> None:
        """Stop playing (nothing happens if not playing)."""
        if self.playing:
            self.playing = False
            if self._play_timer is not None:
                self._play_timer.pause()
            self._request_panel()

    def _play_tick(self) -> None:
        if self.playing and self.fleet is not None:
            self.play_fleet(self.playback.due(self.clock()))
            return
        session = self.session
        if not self.playing or session is None:
            return
        due = self.playback.due(self.clock())
        if due:
            self._draw_moves(session.forward(due), forward=True)
        if session.at_end:
            self.pause()
            self.status(f"Done: {session.total:,} moves")

    def action_speed(self, direction: int) -> None:
        speed = self.playback.speed
        self.playback.speed = faster(speed) if direction > 0 else slower(speed)
        self.playback.start(self.clock())
        self.status(f"Speed: {self.playback.speed} steps/s")
        self._request_panel()
        self.post_message(PreferencesChanged())

    # -- settings and export -------------------------------------------------

    def action_plan_settings(self) -> None:
        key = self.plan_key()
        if key is None:
            return

        def chosen(answer: PlanSettings | None) -> None:
            if answer is None:
                return
            self.order = answer.order
            self.planner_name = answer.planner
            self.robots = answer.robots
            if answer.start != key.start:
                try:
                    edit = self.document.set_start(answer.start)
                except EditRefused as refused:
                    self.refuse(str(refused))
                    return
                self.document_changed(edit)  # plans anew, in Plan mode
            else:
                self.ensure_plan()

        self.app.push_screen(
            PlanSettingsDialog(
                self.document.grid,
                PlanSettings(self.order, key.start, self.planner_name, self.robots),
            ),
            chosen,
        )

    def action_compare(self) -> None:
        """Plan the map with every planner in a background job, then show the Compare view.

        Escape ends the job at once (it plans a snapshot); the planner it is
        in the middle of finishes in its thread, and the rest are not planned.
        """
        key = self.plan_key()
        if key is None:
            self.refuse("The map has no free cell to start from")
            return
        self.pause()

        def picked(planner: str | None) -> None:
            if planner is not None and planner != self.planner_name:
                self.planner_name = planner
                self.ensure_plan()

        if key.robots > 1:
            self.compare_fleet(key, picked)
            return
        grid = self.document.grid.copy()
        name = self.document.name
        planners = planner_names()

        def compare(cancelled: Callable[[], bool]) -> list[Comparison]:
            return compare_map(name, grid, planners, key.start, key.order, cancelled=cancelled)

        def compared(rows: list[Comparison] | None, cancelled: bool) -> None:
            if cancelled or not rows or key != self.plan_key() or self.mode != "plan":
                return  # cancelled, or the map, start or order changed: the table would be stale
            self.status("Compared: pick a planner and press enter")
            title = f"Planners on {rows[0].map} from {key.start}"
            self.app.push_screen(CompareScreen(title, rows, self.planner_name), picked)

        self.run_job("Comparing the planners", compare, compared, detached=True)

    def action_export(self) -> None:
        if self.fleet is not None:
            self.export_fleet()
            return
        session = self.session
        if session is not None:
            self.export_plan(
                session.plan,
                session.grid,
                title="Export the plan",
                name=".csv",
                note="the paper's CSV for the robot, or another format",
            )

    # -- the Plan panel ------------------------------------------------------

    def _request_panel(self) -> None:
        """Show the Plan panel now, or on the next panel tick if it was shown very recently."""
        if self.clock() - self._panel_shown_at >= PANEL_INTERVAL:
            self.show_plan_panel()
        else:
            self._panel_due = True

    def _flush_panel(self) -> None:
        if self._panel_due:
            self.show_plan_panel()

    def show_plan_panel(self) -> None:
        self._panel_due = False
        if self.fleet is not None:
            self.show_fleet_panel()
            return
        session = self.session
        if session is None or self.mode != "plan" or self.job is not None:
            return  # (a job may be moving the planner: its numbers come when it ends)
        self._panel_shown_at = self.clock()
        planner = session.planner
        move = planner.last_move
        self.query_one("#plan-panel", PlanPanel).show(
            PlanState(
                step=session.step,
                total=session.total,
                stats=session.stats(),
                move=move,
                cost=planner.cost(*move.cell),
                order=session.key.order,
                start=session.key.start,
                speed=self.playback.speed,
                playing=self.playing,
                uses_costs=planner_info(session.key.planner).uses_costs,
                floor_covered=session.floor_covered,
            )
        )
        self.show_cursor()
