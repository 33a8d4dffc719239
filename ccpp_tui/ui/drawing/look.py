"""How the map view draws a cell: one integer look code per cell, its glyphs and classes.

A cell's look is one small integer (a bit field, below), so a row of the map
is a numpy array of codes and equal codes share one cached text and style.
:func:`look_of` turns a code into the text of one cell and the component
classes (``map-view--*``) the view layers into its style.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntFlag

from ccpp_tui.ui.drawing.trail import EAST, NONE, NORTH, SOUTH, WEST


class Layer(IntFlag):
    """Sets of cells drawn over the map (bits of one mask per cell)."""

    PREVIEW = 1  # cells a shape tool would change
    REPORTED = 2  # cells the robot reported covered
    OFF_PLAN = 4  # reported cells that are not on the plan, or out of order
    DISCOVERED = 8  # obstacles the robot found that the map did not have
    COVERED = 16  # cells covered with no planner drawn (a fleet's robots, stepped or watched)


HEADINGS = {"N": NORTH, "S": SOUTH, "E": EAST, "W": WEST}

# The look code's bits:
OBSTACLE = 1
START = 1 << 1
COVERED = 1 << 2
EXIT_SHIFT = 3  # 3 bits: trail direction out of the cell
REVISIT = 1 << 6
BACKTRACK = 1 << 7
PLANNED_SHIFT = 8  # 3 bits: planned direction, or ON_PLAN for the plan's last cell
LAYER_SHIFT = 11  # 5 bits: Layer
ROBOT_SHIFT = 16  # 3 bits: 0 none, else 1 + heading
CURSOR = 1 << 19
COST_SHIFT = 20  # 4 bits: C-cost 0-8, INFINITE, or NO_COST
TEAM_SHIFT = 24  # 4 bits: 0 no robot's, else the team colour 1-TEAMS (see team_of)
ON_PLAN = 5
INFINITE = 9
NO_COST = 15

#: how many robot colours there are; robot k takes colour team_of(k), so they repeat after 8
TEAMS = 8
# Okabe and Ito's colour-blind-safe palette (with a grey for the eighth): its
# colours stay apart for the common colour blindnesses, and each is mid-bright
# enough to tint the surface of a dark theme and of a light one alike.
_TEAM_COLOURS = (
    "#E69F00",
    "#56B4E9",
    "#009E73",
    "#F0E442",
    "#0072B2",
    "#D55E00",
    "#CC79A7",
    "#999999",
)


def team_of(robot: int) -> int:
    """The colour (1 to TEAMS) robot number ``robot`` (1-based) is drawn in."""
    return (robot - 1) % TEAMS + 1


def robot_marker_class(robot: int) -> str:
    """The map view's component class of robot number ``robot``'s marker (its full colour),
    for widgets that show the robot beside the map in the same colour."""
    return f"map-view--team-{team_of(robot)}-robot"


_ARROWS = {NORTH: "↑", SOUTH: "↓", EAST: "→", WEST: "←"}
_DOUBLE_ARROWS = {NORTH: "⇑", SOUTH: "⇓", EAST: "⇒", WEST: "⇐"}
# ► and ◄ rather than ▶ and ◀, which some terminals draw as wide emoji.
_ROBOT_GLYPHS = {NONE: "●", NORTH: "▲", SOUTH: "▼", EAST: "►", WEST: "◄"}


@dataclass(frozen=True)
class Swatch:
    """One legend entry: a sample cell as the map draws it, and what it means."""

    key: str
    label: str
    code: int


#: Everything the map can show, in legend order; the Legend shows a subset.
SWATCHES = (
    Swatch("free", "free", 0),
    Swatch("obstacle", "obstacle", OBSTACLE),
    Swatch("start", "start", START),
    Swatch("covered", "covered (arrow: next move)", COVERED | EAST << EXIT_SHIFT),
    Swatch("revisit", "revisited", COVERED | REVISIT | EAST << EXIT_SHIFT),
    Swatch("backtrack", "backtrack move", COVERED | BACKTRACK | NORTH << EXIT_SHIFT),
    Swatch("robot", "robot", COVERED | (1 + EAST) << ROBOT_SHIFT),
    Swatch("cursor", "cursor", CURSOR),
    Swatch("preview", "shape preview", Layer.PREVIEW << LAYER_SHIFT),
    Swatch("planned", "planned path", EAST << PLANNED_SHIFT),
    Swatch("reported", "reported covered", Layer.REPORTED << LAYER_SHIFT),
    Swatch("off-plan", "off the plan", Layer.OFF_PLAN << LAYER_SHIFT),
    Swatch("discovered", "discovered obstacle", OBSTACLE | Layer.DISCOVERED << LAYER_SHIFT),
)


def robot_swatches(count: int) -> tuple[Swatch, ...]:
    """Legend entries for a fleet of ``count`` robots: each one's marker on its covered ground.

    Keys are ``robot-1``, ``robot-2``, ...; past TEAMS robots the colours repeat,
    so the legend names the robots that share one.
    """
    swatches = []
    for team in range(1, min(count, TEAMS) + 1):
        robots = ", ".join(str(robot) for robot in range(team, count + 1, TEAMS))
        code = COVERED | (1 + EAST) << ROBOT_SHIFT | team << TEAM_SHIFT
        label = f"robot{'s' if ',' in robots else ''} {robots}"
        swatches.append(Swatch(f"robot-{team}", label, code))
    return tuple(swatches)


def look_of(code: int, width: int) -> tuple[str, tuple[str, ...]]:
    """The text (``width`` characters) of a look code, and its classes in layer order."""
    obstacle = code & OBSTACLE
    layers = (code >> LAYER_SHIFT) & 0x1F
    exit_dir = (code >> EXIT_SHIFT) & 7
    planned = (code >> PLANNED_SHIFT) & 7
    robot = (code >> ROBOT_SHIFT) & 7
    cost = (code >> COST_SHIFT) & 0xF
    team = (code >> TEAM_SHIFT) & 0xF
    names = ["map-view--obstacle" if obstacle else "map-view--free"]
    if layers & Layer.DISCOVERED:
        names.append("map-view--discovered")
    covered = code & COVERED or layers & (Layer.COVERED | Layer.REPORTED)
    if code & COVERED or layers & Layer.COVERED:
        names.append("map-view--covered")
    if layers & Layer.REPORTED:
        names.append("map-view--reported")
    if team and not obstacle:
        # A robot's ground, light; what it covered, strong.
        names.append(f"map-view--team-{team}{'-covered' if covered else ''}")
    if layers & Layer.OFF_PLAN:
        names.append("map-view--off-plan")
    if code & START:
        names.append("map-view--start")
    # The marker: the robot, else the trail's arrow, else a discovered
    # obstacle (the old plan may run through it), else the plan's arrow.
    marker = ""
    if robot:
        marker = _ROBOT_GLYPHS[robot - 1]
    elif exit_dir:
        marker = (_DOUBLE_ARROWS if code & REVISIT else _ARROWS)[exit_dir]
    elif layers & Layer.DISCOVERED:
        marker = "×"
    elif planned:
        marker = _ARROWS.get(planned, "∘")
        if not layers & Layer.REPORTED:
            # Still to do: in the plan's colour; once reported, the arrow
            # takes the covered look's text colour, readable on it.
            names.append("map-view--planned")
    if code & REVISIT:
        names.append("map-view--revisit")
    if code & BACKTRACK and exit_dir:
        names.append("map-view--backtrack")
    if layers & Layer.PREVIEW:
        names.append("map-view--preview")
    if robot:
        names.append(f"map-view--team-{team}-robot" if team else "map-view--robot")
    if code & CURSOR:
        names.append("map-view--cursor")
    start = "S" if code & START else ""
    if width < 3:
        text = (marker or start or (" " if obstacle else "·")).ljust(width)
    else:
        # Cost zoom: start mark, C-cost, marker ("S5→", " ∞ ", " 3↑");
        # with no planner to give costs, the marker takes the middle.
        if cost == NO_COST:
            middle, marker = marker or "·", ""
        else:
            middle = "∞" if cost == INFINITE else str(cost)
        text = ((start or " ") + middle + (marker or " ")).ljust(width)
    return text, tuple(names)


#: the map view's component classes: one per look, layered by :func:`look_of`'s order
COMPONENT_CLASSES = frozenset(
    {
        "map-view--free",
        "map-view--obstacle",
        "map-view--start",
        "map-view--covered",
        "map-view--robot",
        "map-view--backtrack",
        "map-view--revisit",
        "map-view--cursor",
        "map-view--preview",
        "map-view--planned",
        "map-view--reported",
        "map-view--off-plan",
        "map-view--discovered",
        *(
            f"map-view--team-{team}{look}"
            for team in range(1, TEAMS + 1)
            for look in ("", "-covered", "-robot")
        ),
    }
)

#: their default colours, all theme variables, so every theme restyles the map
MAP_VIEW_CSS = """
MapView {
    background: $surface;
    scrollbar-size: 1 1;
}
MapView > .map-view--free { color: $text-muted; background: $surface; }
MapView > .map-view--obstacle { color: $surface; background: $foreground-darken-1; }
MapView > .map-view--start { color: $text; background: $primary; text-style: bold; }
MapView > .map-view--covered { color: $text; background: $success-muted; }
MapView > .map-view--robot { color: $text; background: $warning; text-style: bold; }
MapView > .map-view--backtrack { color: $error-lighten-1; text-style: bold; }
MapView > .map-view--revisit { background: $primary-muted; text-style: bold; }
MapView > .map-view--cursor { text-style: reverse bold; }
MapView > .map-view--preview { color: $text; background: $accent-muted; }
MapView > .map-view--planned { color: $primary-lighten-2; }
MapView > .map-view--reported { color: $text; background: $success-darken-1; }
MapView > .map-view--off-plan { color: $text; background: $error-muted; }
MapView > .map-view--discovered { color: $text; background: $error; text-style: bold; }
""" + "".join(
    # Alpha blends each colour into the theme's surface: a tint for a robot's
    # ground, most of the colour for what it covered, all of it for the robot.
    f"MapView > .map-view--team-{team} {{ background: {colour} 22%; }}\n"
    f"MapView > .map-view--team-{team}-covered {{ color: $text; background: {colour} 62%; }}\n"
    f"MapView > .map-view--team-{team}-robot"
    f" {{ color: $text; background: {colour}; text-style: bold; }}\n"
    for team, colour in enumerate(_TEAM_COLOURS, start=1)
)
