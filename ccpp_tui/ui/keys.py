"""The map screen's keys: one table per room, and which modes may run each action.

Every key is a :class:`~textual.binding.Binding` with a description, so the
Footer, the help screen (``?``) and the command palette (``ctrl+p``) are all
built from these tables.  Which mode allows an action is derived from the
tables it appears in (:data:`ACTION_MODES`), never listed a second time.

Several modes bind the same key to different actions (``left`` moves the
cursor in Edit mode and steps back in Plan mode; ``space`` draws or plays).
Textual tries a key's bindings in order and runs the first one whose
``check_action`` allows it, so :data:`SCREEN_KEYS` lists the Plan table before
the Edit table and each mode only allows its own actions.

The Monitor panel binds its own table, :data:`MONITOR_KEYS` (``ui/modes/monitor.py``);
they apply while it has focus, which it has in Monitor mode.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Literal

from textual.actions import parse
from textual.binding import Binding, BindingType

Mode = Literal["edit", "plan", "monitor"]
MODES: tuple[Mode, ...] = ("edit", "plan", "monitor")

#: cells the cursor jumps with shift and an arrow key
CURSOR_JUMP = 10

GLOBAL_KEYS: list[BindingType] = [
    # First, so that escape stops a running job before it means anything else.
    Binding("escape", "cancel_job", "Cancel", tooltip="Stop what is running in the background"),
    # The mode tabs show these keys, so the Footer leaves room for the mode's own keys.
    Binding("f2", "mode('edit')", "Edit", show=False, tooltip="Draw obstacles, set the start"),
    Binding("f3", "mode('plan')", "Plan", show=False, tooltip="Step through the planner"),
    Binding("f4", "mode('monitor')", "Monitor", show=False, tooltip="Watch a robot cover the map"),
    Binding("ctrl+s", "save", "Save", tooltip="Write the map to its file"),
    Binding("f12", "save_as", "Save as", show=False, tooltip="Write the map to a new file"),
    Binding("ctrl+o", "open", "Open", tooltip="Open another map (asks first about unsaved edits)"),
    Binding("question_mark,f1", "help", "Help", tooltip="List every key"),
    Binding("ctrl+b", "toggle_side", "Panel", tooltip="Hide or show the side panel"),
    Binding("ctrl+q", "app.quit", "Quit", tooltip="Leave (asks first if the map is unsaved)"),
]

#: Edit and Plan mode share the workspace map: these move around it
MAP_KEYS: list[BindingType] = [
    Binding(
        "s", "set_start", "Start", tooltip="Make the cursor's cell the start (and plan from it)"
    ),
    Binding("z", "zoom(1)", "Zoom", tooltip="Next zoom level (C-costs, then the whole map)"),
    Binding("Z", "zoom(-1)", "Zoom out", show=False),
    Binding("g,ctrl+g", "go_to", "Go to", tooltip="Move the cursor to a cell x,y"),
    Binding("pageup", "page(1)", "Page up", show=False, tooltip="The cursor a screenful up"),
    Binding("pagedown", "page(-1)", "Page down", show=False, tooltip="A screenful down"),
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
    Binding("left", "cursor(-1, 0)", "Cursor left", show=False),
    Binding("right", "cursor(1, 0)", "Cursor right", show=False),
    # In Plan mode home and end go to the first and last move instead.
    Binding("home", "row_end(-1)", "Row start", show=False, tooltip="The cursor to x 0"),
    Binding("end", "row_end(1)", "Row end", show=False, tooltip="The cursor to the last x"),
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
    Binding(
        "d", "plan_settings", "Planner", tooltip="Planner, robots, direction order and start cell"
    ),
    Binding(
        "c",
        "compare",
        "Compare",
        show=False,
        tooltip="Every planner on this map side by side; pick one to step through",
    ),
    Binding(
        "ctrl+e",
        "export",
        "Export",
        tooltip="Write the plan: CSV, waypoints, Arduino header, ROS path, GeoJSON or PNG",
    ),
    # "mode" is allowed in every mode, so escape goes back to Edit from Monitor mode too.
    Binding("escape", "mode('edit')", "Edit", show=False),
]

#: the Monitor panel's keys, which apply while it has focus (in Monitor mode)
MONITOR_KEYS: list[BindingType] = [
    # What the robot is doing first, then what to do with what it found (shown only
    # once there is something: the key bar has room at 80 columns), then the link.
    Binding("p", "command('PAUSE')", "Pause", tooltip="Send PAUSE to the robot"),
    Binding("g", "command('RESUME')", "Resume", tooltip="Send RESUME to the robot"),
    Binding("S", "command('STOP')", "Stop", tooltip="Send STOP to the robot (shift+s)"),
    Binding("e", "export", "Export rest", tooltip="Write the replanned rest of the path (CSV)"),
    Binding("k", "keep_obstacles", "Keep found", tooltip="Add the found obstacles to the map"),
    Binding("x", "discard_obstacles", "Drop found", tooltip="Forget the found obstacles"),
    Binding("c", "connect", "Connect", tooltip="Pick a port or type a URL, and connect"),
    Binding("r", "reconnect", "Reconnect", tooltip="Drop the link and open it again now"),
    Binding("d", "disconnect", "Disconnect", tooltip="Close the link; the coverage stays"),
    Binding("f", "follow", "Follow", tooltip="Keep the robot in view, or stop following"),
    Binding("L", "toggle_log", "Log", tooltip="Hide or show the log of lines (shift+l)"),
    Binding("n", "new_run", "New run", tooltip="Forget this run's coverage; plan the map anew"),
    Binding("z", "zoom(1)", "Zoom", tooltip="Next zoom level"),
    Binding("Z", "zoom(-1)", "Zoom out", show=False),
    Binding("up", "cursor(0, 1)", "Cursor up", show=False),
    Binding("down", "cursor(0, -1)", "Cursor down", show=False),
    Binding("left", "cursor(-1, 0)", "Cursor left", show=False),
    Binding("right", "cursor(1, 0)", "Cursor right", show=False),
    # g is RESUME here: ctrl+g goes to a cell, as it does in the other modes.
    Binding("ctrl+g", "go_to", "Go to", tooltip="Move the cursor to a cell x,y"),
    Binding("pageup", "page(1)", "Page up", show=False),
    Binding("pagedown", "page(-1)", "Page down", show=False),
    Binding("home", "row_end(-1)", "Row start", show=False),
    Binding("end", "row_end(1)", "Row end", show=False),
]

#: a table of keys and the modes in which the map screen runs its actions
KeyTable = tuple[frozenset[Mode], list[BindingType]]

#: the tables, each with the modes whose screen runs its actions
KEY_TABLES: tuple[KeyTable, ...] = (
    (frozenset(MODES), GLOBAL_KEYS),
    (frozenset({"edit", "plan"}), MAP_KEYS),
    (frozenset({"plan"}), PLAN_KEYS),
    (frozenset({"edit"}), EDIT_KEYS),
)

#: the map screen's bindings, Plan before Edit (see the module docstring)
SCREEN_KEYS: list[BindingType] = [binding for _, keys in KEY_TABLES for binding in keys]


def action_name(binding: Binding) -> str:
    """The action a binding runs, without its namespace or parameters."""
    return parse(binding.action)[1]


def action_modes(tables: Iterable[KeyTable]) -> dict[str, frozenset[Mode]]:
    """Each action's modes: the union of the modes of every table that binds it."""
    modes: dict[str, frozenset[Mode]] = {}
    for table_modes, keys in tables:
        for binding in Binding.make_bindings(keys):
            name = action_name(binding)
            modes[name] = modes.get(name, frozenset()) | table_modes
    return modes


#: the modes in which the map screen runs each of its actions
ACTION_MODES = action_modes(KEY_TABLES)

#: actions the key bar always shows, at its right end: how to get help and how to leave
PINNED_ACTIONS = ("help", "app.quit")


def footer_rank(action: str) -> tuple[int, int]:
    """Where the key bar puts a map screen action: the mode's own keys first (in table
    order), then the map's, then the rest."""
    for group, keys in ((1, PLAN_KEYS), (1, EDIT_KEYS), (2, MAP_KEYS), (3, GLOBAL_KEYS)):
        for index, binding in enumerate(Binding.make_bindings(keys)):
            if binding.action == action:
                return group, index
    return 4, 0


#: words the command palette also finds each action by (beyond its description)
SEARCH_WORDS: dict[str, str] = {
    "play": "run animate start playing pause",
    "speed(1)": "speed faster quicker",
    "speed(-1)": "speed slower",
    "end": "run to the end last move finish",
    "step(1)": "next move forward",
    "export": "export csv write plan save plan",
    "save": "write file",
    "open": "open load file map",
    "connect": "connect serial port robot arduino url",
    "reconnect": "connect again",
    "new_run": "run restart monitor again",
    "go_to": "goto jump cell position coordinates",
    "toggle_side": "side panel sidebar hide show",
    "toggle_log": "log lines hide show",
    "zoom(1)": "zoom overview scale",
}
