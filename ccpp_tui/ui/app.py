"""The ccpp-tui app: edit a map, step through the planner, monitor a robot.

Layout of the one main screen, :class:`MapScreen`::

    Header                 file name, unsaved marker (●), map size, mode
    Tabs #mode-tabs        Edit | Plan | Monitor (click or F2 / F3 / F4)
    ContentSwitcher #modes
      #workspace           Edit and Plan share it: the MapView #map and a side
                           column (#edit-panel or #plan-panel, and the Legend)
      #monitor             Monitor mode's MonitorPanel
    StatusBar #status      the cursor's cell, the latest message
    KeyBar #keys           the keys of the current mode, help and quit

Each mode is its own room: Edit mode in ``ui/edit_mode.py``, Plan mode in
``ui/plan_mode.py`` (mixins of :class:`~ccpp_tui.ui.modes.base.ModeScreen`,
which holds the document, the status line and files), Monitor mode in
``ui/monitor.py`` (a panel that binds its own keys).  The keys are tables in
``ui/keys.py``; :meth:`MapScreen.check_action` lets each mode run the actions
of its tables.  This module lays the screen out, switches modes (the
``mode`` reactive; :meth:`MapScreen.watch_mode`) and answers the Monitor
panel's requests::

    CcppApp(document, link=LinkOptions(SerialSpec("/dev/ttyACM0")), mode="monitor")
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

from textual import events, on
from textual.app import App, ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Container, Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import ContentSwitcher, Header, Static, Tab, Tabs

from ccpp_tui.maps.document import MapDocument
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import DEFAULT_ORDER, Plan
from ccpp_tui.planner.kernels import COMPILE_SECONDS_ESTIMATE, compile_all, needs_compiling
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.link import LinkOptions, LinkState
from ccpp_tui.ui.keys import (
    ACTION_MODES,
    EDIT_KEYS,
    GLOBAL_KEYS,
    MAP_KEYS,
    MODES,
    PLAN_KEYS,
    SCREEN_KEYS,
    Mode,
)
from ccpp_tui.ui.messages import ExportRest, KeepObstacles, LinkChanged, MonitorNotice, RunWanted
from ccpp_tui.ui.modes.base import PreferencesChanged
from ccpp_tui.ui.modes.edit import EditMode
from ccpp_tui.ui.modes.monitor import MonitorPanel
from ccpp_tui.ui.modes.plan import PlanMode
from ccpp_tui.ui.monitor_run import PreparedRun, prepare_run
from ccpp_tui.ui.palette import ScreenActionsProvider
from ccpp_tui.ui.preferences import Preferences, load_preferences, save_preferences
from ccpp_tui.ui.screens.help import HelpRow, HelpScreen
from ccpp_tui.ui.screens.open_map import OpenMapDialog
from ccpp_tui.ui.widgets.key_bar import KeyBar
from ccpp_tui.ui.widgets.legend import EDIT_SWATCHES, PLAN_SWATCHES, Legend
from ccpp_tui.ui.widgets.map_view import COST_ZOOM, OVERVIEW_ZOOM, ZOOM_WIDTHS, MapView
from ccpp_tui.ui.widgets.side_panel import EditPanel, PlanPanel
from ccpp_tui.ui.widgets.status import StatusBar

#: seconds between the interpreter's thread switches while the app runs
SWITCH_INTERVAL = 0.001

#: below this terminal size (columns, rows) the screen shows only TOO_SMALL
MIN_SIZE = (60, 16)
TOO_SMALL = f"Terminal too small: make it at least {MIN_SIZE[0]}x{MIN_SIZE[1]} (ctrl+q quits)"

MOUSE_HELP: list[HelpRow] = [
    ("Mouse (Edit)", "click", "toggle a cell (brush), or pick a shape's first corner"),
    ("Mouse (Edit)", "drag", "paint (from a free cell) or erase (from an obstacle)"),
    ("Mouse (Edit)", "right drag", "erase"),
    ("Mouse (Edit)", "drag (shape)", "draw the shape between press and release"),
    ("Mouse", "click", "move the cursor; click a tab to switch modes"),
]

#: what the status line says on entering each mode (Monitor mode's follows its link:
#: :meth:`MonitorPanel.hint`)
MODE_HINTS: dict[Mode, str] = {
    "edit": "Edit mode: space toggles a cell, s sets the start, ? lists every key",
    "plan": "Plan mode: → steps, space plays, ? lists every key",
}


class MapScreen(EditMode, PlanMode):
    """The editor, the planner and the monitor over one map; see the module docstring."""

    BINDINGS: ClassVar[list[BindingType]] = SCREEN_KEYS

    def __init__(
        self,
        document: MapDocument,
        *,
        order: str = DEFAULT_ORDER,
        planner: str = DEFAULT_PLANNER,
        mode: Mode = "edit",
        link: LinkOptions | None = None,
        fleet: FleetRequest | None = None,
        remembered: Preferences | None = None,
    ) -> None:
        super().__init__(document, order=order, planner=planner)
        self._initial_mode = mode
        #: the preferences of the last run, applied when mounted (None: the defaults)
        self.remembered = remembered
        self.monitor_panel = (
            MonitorPanel(fleet=fleet)
            if link is None
            else MonitorPanel(link.spec, decoder=link.decoder, recorder=link.recorder)
        )

    # -- layout ------------------------------------------------------------

    def compose(self) -> ComposeResult:
        yield Header()
        tabs = Tabs(
            Tab("Edit [dim]F2[/]", id="edit"),
            Tab("Plan [dim]F3[/]", id="plan"),
            Tab("Monitor [dim]F4[/]", id="monitor"),
            id="mode-tabs",
        )
        tabs.can_focus = False
        yield tabs
        view = MapView(self.document.grid, id="map", map_costs=True)
        with ContentSwitcher(id="modes", initial="workspace"):
            with Horizontal(id="workspace"):
                yield view
                with Vertical(id="side"):
                    with ContentSwitcher(id="side-panels", initial="edit-panel"):
                        yield EditPanel(id="edit-panel")
                        yield PlanPanel(id="plan-panel")
                    # One legend per mode, shown in turn: each is measured once.
                    yield Legend(view, EDIT_SWATCHES, id="legend-edit")
                    yield Legend(view, PLAN_SWATCHES, id="legend-plan", classes="-hidden")
            with Container(id="monitor"):
                yield self.monitor_panel
        yield StatusBar(id="status")
        yield Static(TOO_SMALL, id="too-small")
        yield KeyBar(id="keys")

    def on_mount(self) -> None:
        self.start_plan_timers()
        view = self.view
        view.focus()
        start = self.document.grid.effective_start
        if start is not None:
            view.cursor = start
        self.update_header()
        self.show_edit_panel()
        self.show_cursor()
        self.status(MODE_HINTS["edit"])
        if self.remembered is not None:
            self.apply_preferences(self.remembered)
        if self._initial_mode != "edit":
            self.action_mode(self._initial_mode)
        if needs_compiling():
            self.status(
                "Compiling the planner kernels once, in the background "
                f"(about {COMPILE_SECONDS_ESTIMATE} s)"
            )
            # A failure is reported by the screen's worker handler; the app lives on.
            self.run_worker(
                self.compile_kernels,
                name="Compiling the planner kernels",
                group="kernels",
                thread=True,
                exit_on_error=False,
            )

    def compile_kernels(self) -> None:
        """A first run's compile of the planners' kernels (later runs load them from the cache)."""
        compile_all()
        self.app.call_from_thread(self.status, "Planner kernels compiled and cached")

    # -- modes -------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        modes = ACTION_MODES.get(action)
        if modes is None:
            return True
        if self.mode not in modes:
            return False
        if action == "mode":
            return parameters[0] != self.mode or None
        if action == "cancel_job":
            return self.job is not None or self.planning
        if self.mode == "edit":
            return self.edit_action_state(action)
        if self.mode == "plan":
            return self.plan_action_state(action)
        return True

    def action_mode(self, mode: Mode) -> None:
        if mode == self.mode:
            return
        if mode == "plan" and self.document.grid.effective_start is None:
            self.refuse("The map has no free cell to start from: nothing to plan")
            return
        self.mode = mode

    def watch_mode(self, old: Mode, new: Mode) -> None:
        """Arrange the screen for mode ``new`` (the key bar follows by itself)."""
        self.pause()
        self.cancel_shape()
        self.query_one("#mode-tabs", Tabs).active = new
        self.query_one("#legend-edit").set_class(new != "edit", "-hidden")
        self.query_one("#legend-plan").set_class(new != "plan", "-hidden")
        self.query_one("#modes", ContentSwitcher).current = (
            "monitor" if new == "monitor" else "workspace"
        )
        self.status(self.monitor_panel.hint() if new == "monitor" else MODE_HINTS[new])
        self.focus_mode()
        if new != "monitor":
            panel = "plan-panel" if new == "plan" else "edit-panel"
            self.query_one("#side-panels", ContentSwitcher).current = panel
        if new == "edit":
            self.view.show_planner(None)
            self.hide_fleet()
            self.show_edit_panel()
        elif new == "plan":
            self.ensure_plan()
        self.update_header()
        self.show_cursor()

    def focus_mode(self) -> None:
        """Focus what the mode's keys belong to: the Monitor panel, or the map."""
        if self.mode == "monitor":
            self.monitor_panel.focus()
        else:
            self.view.focus()

    @on(Tabs.TabActivated, "#mode-tabs")
    def _tab_clicked(self, event: Tabs.TabActivated) -> None:
        mode = event.tab.id
        if event.tabs.active != mode:
            # Stale: the mode changed since this was posted (say, the initial
            # activation of Edit after starting in Monitor mode); obeying it
            # would flip the modes back and forth for ever.
            return
        if mode in MODES and mode != self.mode:
            self.action_mode(mode)
            if self.mode != mode:  # refused: show the mode we are in
                event.tabs.active = self.mode

    # -- cursor, zoom, help ------------------------------------------------

    def action_open(self) -> None:
        """Open another map, after asking about unsaved edits."""

        def ask() -> None:
            path = self.document.path
            folder = "" if path is None else f"{path.parent}/"
            # The settings the map was imported with, for the next one too.
            dialog = OpenMapDialog(folder, self.document.import_settings)

            def opened(document: MapDocument | None) -> None:
                if document is not None:
                    self.replace_document(document)
                    said = "; ".join(f"warning: {warning}" for warning in dialog.warnings)
                    self.status(f"Opened {document.name}" + (f" ({said})" if said else ""))

            self.app.push_screen(dialog, opened)

        self.confirm_unsaved("open another map", ask)

    def replace_document(self, document: MapDocument) -> None:
        # Every mode's state was about the old map: the plan and the monitor's run go.
        self.pause()
        self.session = None
        self.fleet = None
        super().replace_document(document)
        self.update_header()
        self.monitor_panel.forget_run()

    def action_toggle_side(self) -> None:
        """Hide or show the side column (Edit and Plan) and the Monitor panel's."""
        shown = not self.has_class("-no-side")
        self.set_class(shown, "-no-side")
        self.status("Side panel hidden (ctrl+b shows it)" if shown else "Side panel shown")
        self.post_message(PreferencesChanged())

    def on_resize(self, event: events.Resize) -> None:
        width, height = event.size
        # Classes for app.tcss: a compact layout at 80x24, a message below 60x16.
        too_small = width < MIN_SIZE[0] or height < MIN_SIZE[1]
        if self.has_class("-too-small") and not too_small:
            # Hidden widgets lost the focus: give it back to the mode's map.
            self.call_after_refresh(self.focus_mode)
        self.set_class(too_small, "-too-small")
        self.set_class(width < 110, "-narrow")
        self.set_class(height < 32, "-short")

    def action_zoom(self, direction: int) -> None:
        view = self.view
        view.zoom = (view.zoom + direction) % len(ZOOM_WIDTHS)
        names = {0: "compact", 1: "normal", COST_ZOOM: "C-costs", OVERVIEW_ZOOM: "overview"}
        zoom = names.get(view.zoom, str(view.zoom))
        if view.zoom == OVERVIEW_ZOOM:
            across = "1 cell" if view.block == 1 else f"{view.block} cells"
            zoom += f" (a glyph shows {across} across, {view.block_height} down)"
        self.status(f"Zoom: {zoom}")
        self.post_message(PreferencesChanged())

    def preferences(self, theme: str | None) -> Preferences:
        """What the app remembers of this screen (and ``theme``)."""
        return Preferences(
            theme=theme,
            zoom=self.view.zoom,
            speed=self.playback.speed,
            side_panel=not self.has_class("-no-side"),
        )

    def apply_preferences(self, prefs: Preferences) -> None:
        self.view.zoom = prefs.zoom
        self.playback.speed = prefs.speed
        self.set_class(not prefs.side_panel, "-no-side")

    def action_help(self) -> None:
        def rows(section: str, keys: list[BindingType]) -> list[HelpRow]:
            merged: dict[str, tuple[list[str], str]] = {}
            for binding in Binding.make_bindings(keys):
                if not binding.description:
                    continue
                shown = self.app.get_key_display(binding)
                text = binding.description
                if binding.tooltip:
                    text = f"{text}: {binding.tooltip[0].lower()}{binding.tooltip[1:]}"
                entry = merged.setdefault(binding.action, ([], text))
                if shown not in entry[0]:
                    entry[0].append(shown)
            return [(section, " ".join(k), text) for k, text in merged.values()]

        sections: dict[Mode, list[tuple[str, list[BindingType]]]] = {
            "edit": [("Edit mode", EDIT_KEYS), ("Edit and Plan", MAP_KEYS)],
            "plan": [("Plan mode", PLAN_KEYS), ("Edit and Plan", MAP_KEYS)],
            "monitor": [("Monitor mode", list(MonitorPanel.BINDINGS))],
        }
        # The mode's own keys first (a letter means another thing in another mode),
        # then those of every mode, then the other modes'.
        ordered = [(f"{title} (now)", keys) for title, keys in sections[self.mode]]
        ordered.append(("Everywhere", GLOBAL_KEYS))
        for mode in MODES:
            ordered += [s for s in sections[mode] if mode != self.mode and s not in ordered]
        palette = self.app.get_key_display(Binding("ctrl+p", ""))
        self.app.push_screen(
            HelpScreen(
                [
                    *(row for title, keys in ordered for row in rows(title, keys)),
                    ("Everywhere", palette, "command palette: every command by name, and themes"),
                ],
                MOUSE_HELP,
            )
        )

    # -- the Monitor panel's requests ---------------------------------------

    @on(RunWanted)
    def _start_monitor_run(self) -> None:
        panel = self.monitor_panel
        order, planner = self.order, self.planner_name

        def prepare(grid: Grid, plan: Plan, cancelled: Callable[[], bool]) -> PreparedRun | None:
            return prepare_run(grid, plan, order, planner, cancelled)  # in the job's thread

        def prepared(run: PreparedRun | None) -> None:
            if run is None:
                panel.cannot_run("planning was cancelled; n plans again")
            else:
                panel.begin_run(run)

        try:
            self.plan_for_monitor(prepare, prepared)
        except ValueError as error:
            panel.cannot_run(str(error))

    @on(KeepObstacles)
    def _keep_obstacles(self, message: KeepObstacles) -> None:
        xs, ys = zip(*message.cells, strict=True)
        edit = self.document.fill_cells(list(xs), list(ys), True, "keep discovered obstacles")
        self.document_changed(edit)
        self.status(
            f"{len(message.cells)} obstacles added to the map (undo in Edit mode; save with ctrl+s)"
        )

    @on(ExportRest)
    def _export_rest(self, message: ExportRest) -> None:
        self.export_plan(
            message.plan,
            message.grid,
            title="Export the rest of the path",
            name=".rest.csv",
            note="from the robot's cell, around the discovered obstacles",
        )

    @on(LinkChanged)
    def _monitor_link_changed(self, message: LinkChanged) -> None:
        # Connecting (or disconnecting) ends the hint's action: say what the keys do now.
        if self.mode == "monitor" and message.status.state in (
            LinkState.CONNECTED,
            LinkState.DISCONNECTED,
        ):
            self.status(self.monitor_panel.hint())

    @on(MonitorNotice)
    def _monitor_notice(self, message: MonitorNotice) -> None:
        if message.error:
            self.refuse(message.text)
        else:
            self.status(message.text)


class CcppApp(App[int]):
    """``ccpp-tui [MAP]``: one :class:`MapScreen` over a :class:`MapDocument`."""

    CSS_PATH = "app.tcss"
    TITLE = "ccpp-tui"
    COMMANDS: ClassVar = App.COMMANDS | {ScreenActionsProvider}
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("ctrl+q", "quit", "Quit", show=False, priority=True),
    ]

    def __init__(
        self,
        document: MapDocument,
        *,
        order: str = DEFAULT_ORDER,
        planner: str = DEFAULT_PLANNER,
        mode: Mode = "edit",
        link: LinkOptions | None = None,
        fleet: FleetRequest | None = None,
        preferences: Path | None = None,
    ) -> None:
        """``preferences``: the file the app remembers the user's settings in (None: none)."""
        super().__init__()
        self.preferences_path = preferences
        remembered = None if preferences is None else load_preferences(preferences)
        self.map_screen = MapScreen(
            document,
            order=order,
            planner=planner,
            mode=mode,
            link=link,
            fleet=fleet,
            remembered=remembered,
        )

    def on_mount(self) -> None:
        prefs = self.map_screen.remembered
        if prefs is not None:
            if prefs.theme in self.available_themes:
                self.theme = prefs.theme
            self.theme_changed_signal.subscribe(self, lambda theme: self.remember())
        # Background jobs are CPU-bound Python threads: hand the interpreter over
        # to the UI thread every millisecond instead of every 5, so each turn of
        # the event loop waits less for it and keys are answered at once.
        sys.setswitchinterval(SWITCH_INTERVAL)

    @on(PreferencesChanged)
    def remember(self) -> None:
        """Keep the user's settings for the next run (quietly: a failed write changes nothing)."""
        if self.preferences_path is not None and self.map_screen.is_mounted:
            save_preferences(self.map_screen.preferences(self.theme), self.preferences_path)

    def get_default_screen(self) -> Screen[None]:
        return self.map_screen

    async def action_quit(self) -> None:
        """Quit, after asking about unsaved changes."""
        if self.screen is not self.map_screen:
            # A dialog is open: leave it be, quitting is asked from the map.
            self.pop_screen()
        self.map_screen.confirm_unsaved("quit", self.exit)
