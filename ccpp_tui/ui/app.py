"""The ccpp-tui app: edit a map, step through the planner, monitor a robot.

Layout of the one main screen, :class:`MapScreen`::

    Header                 file name, unsaved marker (●), map size, mode
    Tabs #mode-tabs        Edit | Plan | Monitor (click or F2 / F3 / F4)
    ContentSwitcher #modes
      #workspace           Edit and Plan share it: the MapView #map and a side
                           column (#edit-panel or #plan-panel, and the Legend)
      #monitor             Monitor mode's container
    StatusBar #status      the cursor's cell, the latest message
    Footer                 the keys of the current mode

Modes.  Edit changes the :class:`~ccpp_tui.editing.MapDocument` (every edit is
one undo step).  Plan steps a :class:`~ccpp_tui.ui.planning.PlanSession`, which
owns the core ``CoveragePlanner``; the session remembers the document revision,
start and order it was made for, so any edit makes it stale and entering Plan
mode again plans anew (in a thread, so a big map never freezes the screen).

Monitor mode.  ``#monitor`` holds the screen's
:class:`~ccpp_tui.ui.monitor.MonitorPanel` (``map_screen.monitor_panel``),
reading from the robot link the app was started with, if any::

    CcppApp(document, link=LinkOptions(SerialSpec("/dev/ttyACM0")), mode="monitor")

The panel gets the map from ``app.map_screen.document.grid``
and the current plan from ``app.map_screen.current_plan()``, and it binds its
own keys (they show in the Footer while it has focus).  A panel that edits the
document (keeping discovered obstacles) calls
``app.map_screen.document_changed(edit)``, so the map, the header's unsaved
marker and the Edit panel follow.

Every key is a :class:`~textual.binding.Binding` with a description, listed
per mode in ``GLOBAL_KEYS``, ``EDIT_KEYS`` and ``PLAN_KEYS``: the Footer, the
help screen (``?``) and the command palette (``ctrl+p``) are all built from
them, and :meth:`MapScreen.check_action` decides what each mode allows.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np
from textual import on, work
from textual.app import App, ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Container, Horizontal, Vertical
from textual.screen import Screen
from textual.timer import Timer
from textual.widgets import ContentSwitcher, Footer, Header, Tab, Tabs
from textual.worker import get_current_worker

from ccpp_tui.editing import (
    CellsEdit,
    EditRefused,
    GridEdit,
    MapDocument,
    Tool,
    clip_cells,
    shape_cells,
)
from ccpp_tui.grid import Cell
from ccpp_tui.planner import DEFAULT_ORDER, Move, Plan, plan_coverage
from ccpp_tui.robot.link import LinkOptions
from ccpp_tui.ui.commands import ScreenActionsProvider
from ccpp_tui.ui.messages import PlanFailed, PlanReady
from ccpp_tui.ui.monitor import MonitorPanel
from ccpp_tui.ui.planning import (
    PlanCancelled,
    PlanKey,
    PlanSession,
    Playback,
    faster,
    slower,
)
from ccpp_tui.ui.screens.confirm import UnsavedChangesDialog
from ccpp_tui.ui.screens.help import HelpRow, HelpScreen
from ccpp_tui.ui.screens.plan_settings import PlanSettingsDialog
from ccpp_tui.ui.screens.resize import SizeDialog
from ccpp_tui.ui.screens.save_as import PathDialog
from ccpp_tui.ui.widgets.legend import EDIT_KEYS as EDIT_LEGEND
from ccpp_tui.ui.widgets.legend import PLAN_KEYS as PLAN_LEGEND
from ccpp_tui.ui.widgets.legend import Legend
from ccpp_tui.ui.widgets.map_view import COST_ZOOM, MapView
from ccpp_tui.ui.widgets.side_panel import EditPanel, EditState, PlanPanel, PlanState
from ccpp_tui.ui.widgets.status import StatusBar

Mode = Literal["edit", "plan", "monitor"]
MODES: tuple[Mode, ...] = ("edit", "plan", "monitor")

#: playback ticks a second; each tick makes as many planner steps as the speed owes
PLAY_FPS = 30
#: the Plan panel's metrics are recomputed at most this often (seconds)
PANEL_INTERVAL = 0.1
#: moves drawn one by one; a bigger batch redraws the trail from the planner at once
MOVES_DRAWN_SINGLY = 2000
#: cells the cursor jumps with shift and an arrow key
CURSOR_JUMP = 10

GLOBAL_KEYS: list[BindingType] = [
    # The mode tabs show these keys, so the Footer leaves room for the mode's own keys.
    Binding("f2", "mode('edit')", "Edit", show=False, tooltip="Draw obstacles, set the start"),
    Binding("f3", "mode('plan')", "Plan", show=False, tooltip="Step through the planner"),
    Binding("f4", "mode('monitor')", "Monitor", show=False, tooltip="Watch a robot cover the map"),
    Binding("ctrl+s", "save", "Save", tooltip="Write the map to its file"),
    Binding("f12", "save_as", "Save as", show=False, tooltip="Write the map to a new file"),
    Binding("z", "zoom(1)", "Zoom", tooltip="Next zoom level (the widest shows C-costs)"),
    Binding("Z", "zoom(-1)", "Zoom out", show=False),
    Binding("question_mark,f1", "help", "Help", tooltip="List every key"),
    Binding("ctrl+q", "app.quit", "Quit", tooltip="Leave (asks first if the map is unsaved)"),
]

CURSOR_KEYS: list[BindingType] = [
    Binding("up,k", "cursor(0, 1)", "Cursor up", show=False),
    Binding("down,j", "cursor(0, -1)", "Cursor down", show=False),
    Binding("h", "cursor(-1, 0)", "Cursor left", show=False),
    Binding("l", "cursor(1, 0)", "Cursor right", show=False),
    Binding("shift+up,K", f"cursor(0, {CURSOR_JUMP})", f"Cursor up {CURSOR_JUMP}", show=False),
    Binding("shift+down,J", f"cursor(0, -{CURSOR_JUMP})", "Cursor down 10", show=False),
    Binding("shift+left,H", f"cursor(-{CURSOR_JUMP}, 0)", "Cursor left 10", show=False),
    Binding("shift+right,L", f"cursor({CURSOR_JUMP}, 0)", "Cursor right 10", show=False),
]

EDIT_KEYS: list[BindingType] = [
    # Left and right move the cursor only in Edit mode; in Plan mode they step.
    Binding("left", "edit_cursor(-1, 0)", "Cursor left", show=False),
    Binding("right", "edit_cursor(1, 0)", "Cursor right", show=False),
    Binding("s", "set_start", "Start", tooltip="Make the cursor's cell the start"),
    Binding("space", "apply_tool", "Draw", tooltip="Toggle the cell, or pick a shape's corner"),
    Binding("b", "tool('brush')", "Brush", tooltip="Freehand brush (click toggles, drag paints)"),
    Binding("r", "tool('rectangle')", "Rect", tooltip="Filled rectangle between two corners"),
    Binding("o", "tool('ellipse')", "Ellipse", tooltip="Filled ellipse inside two corners"),
    Binding("c", "tool('circle')", "Circle", tooltip="Filled circle from a corner"),
    Binding("x", "toggle_eraser", "Eraser", tooltip="Shapes and drags paint free cells"),
    Binding("escape", "cancel_shape", "Cancel shape", show=False),
    Binding("ctrl+z", "undo", "Undo", tooltip="Undo the last edit"),
    Binding("ctrl+y", "redo", "Redo", tooltip="Redo the last undone edit"),
    Binding("ctrl+r", "resize", "Resize", show=False, tooltip="Change the map's width and height"),
    Binding("ctrl+l", "clear", "Clear", show=False, tooltip="Make every cell free"),
    Binding("ctrl+n", "new_map", "New", show=False, tooltip="Start a new blank map"),
    Binding("p", "mode('plan')", "Plan", show=False),
]

PLAN_KEYS: list[BindingType] = [
    Binding("right,n", "step(1)", "Step", tooltip="One move forward"),
    Binding("left,b", "step(-1)", "Back", tooltip="Take back one move, exactly"),
    Binding("space", "play", "Play", tooltip="Play or pause the planner"),
    Binding("plus,equals_sign", "speed(1)", "Faster", tooltip="Play more steps a second"),
    Binding("minus", "speed(-1)", "Slower", show=False, tooltip="Play fewer steps a second"),
    Binding("home", "home", "Reset", tooltip="Back to move 0"),
    Binding("end", "end", "End", tooltip="Jump to the last move"),
    Binding("t", "next_backtrack", "Backtrack", tooltip="Jump to the next backtrack"),
    Binding("d", "plan_settings", "Order", tooltip="Direction order and start cell"),
    Binding("s", "plan_start", "Start here", show=False, tooltip="Plan from the cursor's cell"),
    Binding("ctrl+e", "export", "Export", tooltip="Write the plan as the robot's CSV"),
    Binding("escape", "mode('edit')", "Edit", show=False),
]

#: actions each mode allows; the rest of the screen's actions work in every mode
EDIT_ACTIONS = frozenset(
    {
        "edit_cursor",
        "set_start",
        "apply_tool",
        "tool",
        "toggle_eraser",
        "cancel_shape",
        "undo",
        "redo",
        "resize",
        "clear",
        "new_map",
    }
)
PLAN_ACTIONS = frozenset(
    {"step", "play", "speed", "home", "end", "next_backtrack", "plan_settings", "plan_start"}
)
MAP_ACTIONS = frozenset({"cursor", "zoom"})

MOUSE_HELP: list[HelpRow] = [
    ("Mouse (Edit)", "click", "toggle a cell (brush), or pick a shape's first corner"),
    ("Mouse (Edit)", "drag", "paint (from a free cell) or erase (from an obstacle)"),
    ("Mouse (Edit)", "right drag", "erase"),
    ("Mouse (Edit)", "drag (shape)", "draw the shape between press and release"),
    ("Mouse", "click", "move the cursor; click a tab to switch modes"),
]


class MapScreen(Screen[None]):
    """The editor, the planner and the monitor over one map; see the module docstring."""

    BINDINGS: ClassVar[list[BindingType]] = [*GLOBAL_KEYS, *CURSOR_KEYS, *EDIT_KEYS, *PLAN_KEYS]

    def __init__(
        self,
        document: MapDocument,
        *,
        order: str = DEFAULT_ORDER,
        mode: Mode = "edit",
        link: LinkOptions | None = None,
    ) -> None:
        super().__init__()
        self.document = document
        self.order = order
        self.mode: Mode = mode
        self.tool = Tool.BRUSH
        self.erase = False
        #: the first corner of the shape being drawn (keyboard or mouse)
        self.corner: Cell | None = None
        self._mouse_shape = False
        self.session: PlanSession | None = None
        self._planning: PlanKey | None = None
        self.playback = Playback()
        self.playing = False
        self._play_timer: Timer | None = None
        self._panel_shown_at = 0.0
        self._panel_due = False
        self.monitor_panel = (
            MonitorPanel()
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
                    yield Legend(view, EDIT_LEGEND, id="legend-edit")
                    yield Legend(view, PLAN_LEGEND, id="legend-plan", classes="-hidden")
            with Container(id="monitor"):
                yield self.monitor_panel
        yield StatusBar(id="status")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self._play_timer = self.set_interval(1 / PLAY_FPS, self._play_tick, pause=True)
        self.set_interval(PANEL_INTERVAL, self._flush_panel)
        view = self.view
        view.focus()
        start = self.document.grid.effective_start
        if start is not None:
            view.cursor = start
        mode, self.mode = self.mode, "edit"
        self._update_header()
        self._show_edit_panel()
        self._show_cursor()
        self.status("Edit mode: space toggles a cell, s sets the start, ? lists every key")
        if mode != "edit":
            self.action_mode(mode)

    @property
    def view(self) -> MapView:
        return self.query_one("#map", MapView)

    @property
    def status_bar(self) -> StatusBar:
        return self.query_one("#status", StatusBar)

    def status(self, text: str, error: bool = False) -> None:
        self.status_bar.show_message(text, error)

    def refuse(self, text: str) -> None:
        self.status(text, error=True)
        self.app.bell()

    # -- actions allowed per mode ---------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in EDIT_ACTIONS:
            if self.mode != "edit":
                return False
            if action == "undo":
                return self.document.can_undo or None
            if action == "redo":
                return self.document.can_redo or None
            if action == "cancel_shape":
                return self.corner is not None
            return True
        if action in PLAN_ACTIONS:
            return self.mode == "plan"
        if action == "export":
            return self.mode == "plan" and (self.session is not None or None)
        if action in MAP_ACTIONS:
            return self.mode != "monitor"
        if action == "mode":
            return parameters[0] != self.mode or None
        return True

    def _refresh_keys(self) -> None:
        self.refresh_bindings()

    # -- modes -------------------------------------------------------------

    def action_mode(self, mode: Mode) -> None:
        if mode == self.mode:
            return
        if mode == "plan" and self.document.grid.effective_start is None:
            self.refuse("The map has no free cell to start from: nothing to plan")
            return
        self._pause()
        self._cancel_shape()
        self.mode = mode
        self.query_one("#mode-tabs", Tabs).active = mode
        switcher = self.query_one("#modes", ContentSwitcher)
        self.query_one("#legend-edit").set_class(mode != "edit", "-hidden")
        self.query_one("#legend-plan").set_class(mode != "plan", "-hidden")
        if mode == "monitor":
            switcher.current = "monitor"
            self.monitor_panel.focus()
            self.status("Monitor mode")
        else:
            switcher.current = "workspace"
            self.view.focus()
        if mode == "edit":
            self.view.show_planner(None)
            self._show_edit_panel()
            self.status("Edit mode")
        elif mode == "plan":
            self.query_one("#side-panels", ContentSwitcher).current = "plan-panel"
            self._ensure_plan()
        self._update_header()
        self._show_cursor()
        self._refresh_keys()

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

    def _update_header(self) -> None:
        doc = self.document
        grid = doc.grid
        marker = " ●" if doc.dirty else ""
        new = " (new file)" if doc.path is not None and not doc.path.exists() else ""
        self.app.title = f"{doc.name}{marker}{new}"
        self.app.sub_title = f"{grid.width}×{grid.height} · {self.mode.capitalize()} mode"

    # -- cursor, zoom, help ------------------------------------------------

    def action_cursor(self, dx: int, dy: int) -> None:
        self.view.move_cursor(dx, dy)

    def action_edit_cursor(self, dx: int, dy: int) -> None:
        self.view.move_cursor(dx, dy)

    def action_zoom(self, direction: int) -> None:
        view = self.view
        levels = COST_ZOOM + 1
        view.zoom = (view.zoom + direction) % levels
        names = {0: "compact", 1: "normal", COST_ZOOM: "C-costs"}
        self.status(f"Zoom: {names.get(view.zoom, view.zoom)}")

    @on(MapView.CursorMoved)
    def _cursor_moved(self, event: MapView.CursorMoved) -> None:
        self._show_cursor()
        if self.corner is not None and not self._mouse_shape:
            self._show_preview(self.corner, event.cell)

    def _show_cursor(self) -> None:
        if self.mode == "monitor":
            # The Monitor panel shows its own map and cursor.
            self.status_bar.show_cursor("")
            return
        x, y = self.view.cursor
        grid = self.document.grid
        if not grid.in_bounds(x, y):
            return
        parts = [f"x {x}, y {y}", "obstacle" if grid.blocked[y, x] else "free"]
        if grid.start == (x, y):
            parts.append("start")
        if self.mode == "plan" and self.session is not None:
            planner = self.session.planner
            cost = planner.cost(x, y)
            parts.append(f"C-cost {'∞' if cost is None else cost}")
            if planner.is_covered(x, y):
                parts.append("covered")
        self.status_bar.show_cursor("  ·  ".join(parts))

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

        self.app.push_screen(
            HelpScreen(
                [
                    *rows("Everywhere", GLOBAL_KEYS),
                    *rows("Edit and Plan", CURSOR_KEYS),
                    *rows("Edit mode", EDIT_KEYS),
                    *rows("Plan mode", PLAN_KEYS),
                    # A mounted Monitor panel brings its own keys.
                    *rows("Monitor mode", list(MonitorPanel.BINDINGS)),
                    ("Everywhere", self.app.get_key_display(Binding("ctrl+p", "")), "commands"),
                ],
                MOUSE_HELP,
            )
        )

    # -- Edit mode ---------------------------------------------------------

    def action_tool(self, name: str) -> None:
        self._cancel_shape()
        self.tool = Tool(name)
        hint = (
            "space toggles the cell, drag paints"
            if self.tool is Tool.BRUSH
            else "space at one corner, then at the other (or drag)"
        )
        self.status(f"Tool: {self.tool.value}; {hint}")
        self._show_edit_panel()

    def action_toggle_eraser(self) -> None:
        self.erase = not self.erase
        self.status("Shapes now paint free cells" if self.erase else "Shapes now paint obstacles")
        if self.corner is not None:
            self._show_preview(self.corner, self.view.cursor)
        self._show_edit_panel()

    def action_apply_tool(self) -> None:
        cursor = self.view.cursor
        if self.tool is Tool.BRUSH:
            self._after_edit(self.document.toggle(cursor))
            return
        if self.corner is None:
            self.corner = cursor
            self._mouse_shape = False
            self._show_preview(cursor, cursor)
            self.status(f"{self.tool.value}: corner at {cursor}; move and press space again")
            self._show_edit_panel()
            self._refresh_keys()
        else:
            self._finish_shape(cursor)

    def action_cancel_shape(self) -> None:
        self._cancel_shape()
        self.status("Shape cancelled")

    def _cancel_shape(self) -> None:
        if self.corner is not None:
            self.corner = None
            self._mouse_shape = False
            self.view.set_preview(())
            self._show_edit_panel()
            self._refresh_keys()

    def _finish_shape(self, cell: Cell) -> None:
        corner = self.corner
        assert corner is not None
        self.corner = None
        self._mouse_shape = False
        self.view.set_preview(())
        edit = self.document.fill_shape(self.tool, corner, cell, value=not self.erase)
        self._after_edit(edit)
        if edit is None:
            self.status(f"{self.tool.value}: nothing to change")

    def _show_preview(self, a: Cell, b: Cell) -> None:
        grid = self.document.grid
        xs, ys = clip_cells(*shape_cells(self.tool, a, b), grid.width, grid.height)
        mask = np.zeros(grid.blocked.shape, dtype=bool)
        mask[ys, xs] = True
        # Only the cells the shape would change: obstacles under it stay visible.
        mask &= grid.blocked if self.erase else ~grid.blocked
        self.view.set_preview(mask)

    def action_set_start(self) -> None:
        cursor = self.view.cursor
        try:
            edit = self.document.set_start(cursor)
        except EditRefused as refused:
            self.refuse(f"Start refused: {refused}")
            return
        self._after_edit(edit)
        self.status(f"Start set to ({cursor[0]}, {cursor[1]})")
        if self.mode == "plan":
            self._ensure_plan()

    def action_plan_start(self) -> None:
        self.action_set_start()

    def action_undo(self) -> None:
        edit = self.document.undo()
        if edit is not None:
            self._after_edit(edit)
            self.status(f"Undone: {edit.label}")

    def action_redo(self) -> None:
        edit = self.document.redo()
        if edit is not None:
            self._after_edit(edit)
            self.status(f"Redone: {edit.label}")

    def action_clear(self) -> None:
        edit = self.document.clear()
        self._after_edit(edit)
        self.status("Map cleared (ctrl+z brings it back)" if edit else "The map is already clear")

    def action_resize(self) -> None:
        def resized(size: tuple[int, int] | None) -> None:
            if size is None:
                return
            edit = self.document.resize(*size)
            self._after_edit(edit)
            if edit is not None:
                self.status(f"Resized to {size[0]}x{size[1]} (ctrl+z undoes it)")

        grid = self.document.grid
        self.app.push_screen(
            SizeDialog("Resize map", grid.size, "Cells keep their x, y; new cells are free."),
            resized,
        )

    def action_new_map(self) -> None:
        def create(size: tuple[int, int] | None) -> None:
            if size is None:
                return
            self._replace_document(MapDocument.blank(*size))
            self.status(f"New {size[0]}x{size[1]} map; ctrl+s asks where to save it")

        def ask_size() -> None:
            self.app.push_screen(SizeDialog("New map", self.document.grid.size), create)

        self.confirm_unsaved("start a new map", ask_size)

    def _replace_document(self, document: MapDocument) -> None:
        self.document = document
        self.session = None
        self._cancel_shape()
        self.view.show_grid(document.grid)
        self._after_edit(None)

    @on(MapView.CellClicked)
    def _mouse_down(self, event: MapView.CellClicked) -> None:
        if self.mode != "edit":
            return
        if self.tool is Tool.BRUSH:
            erase = event.button == 3 or None
            changed = self.document.begin_stroke(event.cell, False if erase else None)
            self.view.refresh_cells(changed)
            self._show_edit_panel()
        else:
            self.corner = event.cell
            self._mouse_shape = True
            self._show_preview(event.cell, event.cell)

    @on(MapView.CellDragged)
    def _mouse_drag(self, event: MapView.CellDragged) -> None:
        if self.mode != "edit":
            return
        if self.document.stroking:
            self.view.refresh_cells(self.document.stroke_to(event.cell))
        elif self.corner is not None and self._mouse_shape:
            self._show_preview(self.corner, event.cell)

    @on(MapView.DragEnded)
    def _mouse_up(self, event: MapView.DragEnded) -> None:
        if self.document.stroking:
            edit = self.document.end_stroke()
            self._after_edit(edit)
        elif self.corner is not None and self._mouse_shape:
            self._finish_shape(event.cell)

    def document_changed(self, edit: CellsEdit | GridEdit | None) -> None:
        """Call after changing :attr:`document` from outside (the Monitor panel does)."""
        self._after_edit(edit)

    def _after_edit(self, edit: CellsEdit | GridEdit | None) -> None:
        """Redraw what an edit changed and everything that shows the map's state."""
        if isinstance(edit, GridEdit):
            self.view.show_grid(self.document.grid)
        elif isinstance(edit, CellsEdit):
            # The view redraws whole rows, so one cell per changed row is enough.
            self.view.refresh_cells((0, y) for y in edit.rows(self.document.grid.width))
        if isinstance(edit, CellsEdit) and edit.start_before and edit.start_after is None:
            self.status("The start was under the new obstacles and was removed", error=True)
        self._update_header()
        self._show_edit_panel()
        self._show_cursor()
        self._refresh_keys()

    def _show_edit_panel(self) -> None:
        doc = self.document
        grid = doc.grid
        self.query_one("#side-panels", ContentSwitcher).current = "edit-panel"
        self.query_one("#edit-panel", EditPanel).show(
            EditState(
                tool=self.tool,
                erase=self.erase,
                corner=self.corner,
                width=grid.width,
                height=grid.height,
                obstacles=int(np.count_nonzero(grid.blocked)),
                start=grid.start,
                undo=doc.undo_label if doc.can_undo else None,
                redo=doc.redo_label if doc.can_redo else None,
            )
        )

    # -- files -------------------------------------------------------------

    def action_save(self) -> None:
        if self.document.path is None:
            self.action_save_as()
        else:
            self._save_to(self.document.path)

    def action_save_as(self, then: object = None) -> None:
        doc = self.document

        def chosen(path: Path | None) -> None:
            if path is not None and self._save_to(path) and callable(then):
                then()

        self.app.push_screen(PathDialog("Save map as", doc.path, current=doc.path), chosen)

    def _save_to(self, path: Path) -> bool:
        try:
            saved = self.document.save(path)
        except EditRefused as refused:
            self.refuse(f"Not saved: {refused}")
            return False
        except OSError as error:
            reason = error.strerror or str(error)
            self.refuse(f"Not saved: {reason} ({path}); the old file is unchanged")
            self.app.notify(f"{path}: {reason}", title="Not saved", severity="error")
            return False
        self._update_header()
        self.status(f"Saved {saved}")
        return True

    def confirm_unsaved(self, doing: str, proceed: object) -> None:
        """Run ``proceed()`` now if nothing would be lost, else after asking save/discard/cancel."""
        assert callable(proceed)
        if not self.document.dirty:
            proceed()
            return

        def answered(choice: str | None) -> None:
            if choice == "discard":
                proceed()
            elif choice == "save":
                if self.document.path is None:
                    self.action_save_as(then=proceed)
                elif self._save_to(self.document.path):
                    proceed()

        self.app.push_screen(UnsavedChangesDialog(self.document.name, doing), answered)

    # -- Plan mode ---------------------------------------------------------

    def _plan_key(self) -> PlanKey | None:
        start = self.document.grid.effective_start
        if start is None:
            return None
        return PlanKey(self.document.revision, start, self.order)

    def _ensure_plan(self) -> None:
        """Show the plan for the map as it is now, planning it again if it is stale."""
        key = self._plan_key()
        if key is None:
            self.refuse("The map has no free cell to start from")
            return
        if self.session is not None and self.session.key == key:
            self._show_session()
            return
        self._pause()
        self.session = None
        self.view.show_planner(None)
        self._planning = key
        panel = self.query_one("#plan-panel", PlanPanel)
        panel.show_planning(f"Planning {self.document.grid.width}x{self.document.grid.height}…")
        self.status("Planning…")
        self._plan_in_thread(key)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_in_thread(self, key: PlanKey) -> None:
        # A snapshot of the map: the planner must not see later edits.
        grid = self.document.grid.copy()
        worker = get_current_worker()
        try:
            session = PlanSession(
                grid, key.start, key.order, key.revision, cancelled=lambda: worker.is_cancelled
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
        self.session = message.session
        if self.mode == "plan":
            self._show_session()
            session = self.session
            self.status(f"Planned {session.total:,} moves: → steps, space plays, ? lists keys")
        self._refresh_keys()

    @on(PlanFailed)
    def _plan_failed(self, message: PlanFailed) -> None:
        if message.key == self._planning:
            self._planning = None
            self.refuse(f"Cannot plan: {message.reason}")

    def _show_session(self) -> None:
        session = self.session
        assert session is not None
        self.view.show_planner(session.planner)
        self._show_plan_panel()
        self._show_cursor()

    def current_plan(self) -> Plan:
        """The complete plan for the map, start and order as they are now."""
        key = self._plan_key()
        if key is None:
            raise ValueError("the map has no free cell")
        if self.session is not None and self.session.key == key:
            return self.session.plan
        return plan_coverage(self.document.grid.copy(), key.start, key.order)

    def _draw_moves(self, moves: list[Move], forward: bool) -> None:
        view = self.view
        if len(moves) > MOVES_DRAWN_SINGLY:
            view.sync_planner()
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
        """One move forward (``direction`` 1) or back (-1), exactly."""
        session = self.session
        if session is None:
            return
        self._pause()
        forward = direction > 0
        moves = session.forward(1) if forward else session.back(1)
        if not moves:
            self.status("At the last move: coverage is complete" if forward else "At move 0")
        self._draw_moves(moves, forward=forward)

    def action_home(self) -> None:
        if self.session is None:
            return
        self._pause()
        self.session.home()
        self.view.sync_planner()
        self._request_panel()
        self.status("Back at move 0")

    def action_end(self) -> None:
        if self.session is None:
            return
        self._pause()
        self.session.to_end()
        self.view.sync_planner()
        self.view.scroll_to_cell(self.session.planner.position)
        self._request_panel()
        self.status(f"At the last move, {self.session.total:,}")

    def action_next_backtrack(self) -> None:
        session = self.session
        if session is None:
            return
        self._pause()
        target = session.next_backtrack()
        if target is None:
            self.status("No backtrack after this move")
            return
        moves = session.forward(target - session.step)
        self._draw_moves(moves, forward=True)
        self.status(f"Backtrack begins at move {target:,}")

    def action_play(self) -> None:
        session = self.session
        if session is None:
            return
        if self.playing:
            self._pause()
            self.status("Paused")
            return
        if session.at_end:
            session.home()
            self.view.sync_planner()
        self.playing = True
        self.playback.start(time.monotonic())
        assert self._play_timer is not None
        self._play_timer.resume()
        self.status(f"Playing at {self.playback.speed} steps/s; space pauses")
        self._request_panel()

    def _pause(self) -> None:
        if self.playing:
            self.playing = False
            if self._play_timer is not None:
                self._play_timer.pause()
            self._request_panel()

    def _play_tick(self) -> None:
        session = self.session
        if not self.playing or session is None:
            return
        due = self.playback.due(time.monotonic())
        if due:
            self._draw_moves(session.forward(due), forward=True)
        if session.at_end:
            self._pause()
            self.status(f"Done: {session.total:,} moves")

    def action_speed(self, direction: int) -> None:
        speed = self.playback.speed
        self.playback.speed = faster(speed) if direction > 0 else slower(speed)
        self.playback.start(time.monotonic())
        self.status(f"Speed: {self.playback.speed} steps/s")
        self._request_panel()

    def action_plan_settings(self) -> None:
        key = self._plan_key()
        if key is None:
            return

        def chosen(answer: tuple[str, Cell] | None) -> None:
            if answer is None:
                return
            order, start = answer
            self.order = order
            if start != key.start:
                try:
                    self._after_edit(self.document.set_start(start))
                except EditRefused as refused:
                    self.refuse(str(refused))
                    return
            self._ensure_plan()

        self.app.push_screen(PlanSettingsDialog(self.document.grid, self.order, key.start), chosen)

    def action_export(self) -> None:
        session = self.session
        if session is None:
            return
        from ccpp_tui.export import write_plan_csv

        doc = self.document
        suggestion = Path(doc.path.with_suffix(".csv").name if doc.path else "plan.csv")
        if doc.path is not None:
            suggestion = doc.path.with_suffix(".csv")

        def chosen(path: Path | None) -> None:
            if path is None:
                return
            try:
                write_plan_csv(session.plan, session.grid, path, session.robot.cell_size)
            except OSError as error:
                self.refuse(f"Not exported: {error.strerror or error} ({path})")
                return
            self.status(f"Exported {session.total:,} moves to {path}")

        self.app.push_screen(
            PathDialog(
                "Export the plan as CSV",
                suggestion,
                note="boundary, obstacles and the path, for the robot",
                placeholder="plan.csv",
            ),
            chosen,
        )

    def _request_panel(self) -> None:
        """Show the Plan panel now, or on the next panel tick if it was shown very recently."""
        if time.monotonic() - self._panel_shown_at >= PANEL_INTERVAL:
            self._show_plan_panel()
        else:
            self._panel_due = True

    def _flush_panel(self) -> None:
        if self._panel_due:
            self._show_plan_panel()

    def _show_plan_panel(self) -> None:
        self._panel_due = False
        session = self.session
        if session is None or self.mode != "plan":
            return
        self._panel_shown_at = time.monotonic()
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
            )
        )
        self._show_cursor()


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
        mode: Mode = "edit",
        link: LinkOptions | None = None,
    ) -> None:
        super().__init__()
        self.map_screen = MapScreen(document, order=order, mode=mode, link=link)

    def get_default_screen(self) -> Screen[None]:
        return self.map_screen

    async def action_quit(self) -> None:
        """Quit, after asking about unsaved changes."""
        if self.screen is not self.map_screen:
            # A dialog is open: leave it be, quitting is asked from the map.
            self.pop_screen()
        self.map_screen.confirm_unsaved("quit", self.exit)
