"""What each cell of the map view shows: a row of look codes, and the cells' styles (no widget).

:func:`row_codes` combines the map, the planner's coverage, the trail, a
planned path, the overlay layers, the C-costs, the robots (one, or a fleet's,
each in its colour) and the cursor into
one look code per cell (the bits in :mod:`~ccpp_tui.ui.drawing.look`);
:func:`layered_style` turns a code's component classes into one Rich style.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.base import Planner
from ccpp_tui.ui.drawing.look import (
    BACKTRACK,
    COST_SHIFT,
    COVERED,
    CURSOR,
    EXIT_SHIFT,
    INFINITE,
    LAYER_SHIFT,
    NO_COST,
    ON_PLAN,
    PLANNED_SHIFT,
    REVISIT,
    ROBOT_SHIFT,
    START,
    TEAM_SHIFT,
    TEAMS,
    team_of,
)
from ccpp_tui.ui.drawing.overlays import Marker, Overlays
from ccpp_tui.ui.drawing.trail import Trail


def row_codes(
    grid: Grid,
    y: int,
    x0: int,
    x1: int,
    planner: Planner | None,
    trail: Trail | None,
    planned: Trail | None,
    overlays: Overlays,
    costs: np.ndarray | None,
    robot: Marker | None,
    cursor: Cell,
) -> np.ndarray:
    """The look codes of row ``y`` from ``x0`` to ``x1``, vectorised.

    ``costs``: the row's C-cost codes at the cost zoom (else None); ``robot``:
    the one robot's marker drawn (a fleet's are in ``overlays``).
    """
    blocked = grid.blocked[y, x0:x1]
    codes = blocked.astype(np.uint32)
    start = grid.start
    if start is not None and start[1] == y and x0 <= start[0] < x1:
        codes[start[0] - x0] |= START
    if planner is not None:
        covered = np.frombuffer(planner.row_covered(y, x0, x1), dtype=np.uint8) == 1
        codes |= covered.astype(np.uint32) * COVERED
    if trail is not None:
        codes |= trail.exits[y, x0:x1].astype(np.uint32) << EXIT_SHIFT
        codes |= (trail.visits[y, x0:x1] > 1).astype(np.uint32) * REVISIT
        codes |= trail.backtrack[y, x0:x1].astype(np.uint32) * BACKTRACK
    if planned is not None:
        exits = planned.exits[y, x0:x1].astype(np.uint32)
        on_plan = (exits == 0) & (planned.visits[y, x0:x1] > 0)
        codes |= np.where(on_plan, ON_PLAN, exits) << PLANNED_SHIFT
    codes |= overlays.layers[y, x0:x1].astype(np.uint32) << LAYER_SHIFT
    if costs is not None:
        codes |= costs << COST_SHIFT
    if overlays.owners is not None:
        row = overlays.owners[y, x0:x1]
        teams = np.where(row > 0, (row.astype(np.int64) - 1) % TEAMS + 1, 0)
        codes |= teams.astype(np.uint32) << TEAM_SHIFT
    if robot is not None:
        (rx, ry), heading = robot
        if ry == y and x0 <= rx < x1:
            codes[rx - x0] |= (1 + heading) << ROBOT_SHIFT
    for number, ((rx, ry), heading) in enumerate(overlays.robots, start=1):
        if ry == y and x0 <= rx < x1:
            # The marker takes its robot's colour, whoever's ground it is on.
            kept = codes[rx - x0] & ~np.uint32(0xF << TEAM_SHIFT | 7 << ROBOT_SHIFT)
            codes[rx - x0] = kept | (1 + heading) << ROBOT_SHIFT | team_of(number) << TEAM_SHIFT
    cx, cy = cursor
    if cy == y and x0 <= cx < x1:
        codes[cx - x0] |= CURSOR
    return codes


def codes_strip(
    codes: np.ndarray,
    looks: dict[int, tuple[str, Style]],
    look: Callable[[int], tuple[str, Style]],
    cell_width: int,
) -> Strip:
    """A strip of look codes (``looks``: a cache that ``look`` fills), runs of one style merged."""
    segments: list[Segment] = []
    texts: list[str] = []
    run_style: Style | None = None
    for code in codes.tolist():
        text, style = looks.get(code) or look(code)
        if style is not run_style:
            if texts:
                segments.append(Segment("".join(texts), run_style))
            texts = []
            run_style = style
        texts.append(text)
    segments.append(Segment("".join(texts), run_style))
    return Strip(segments, len(codes) * cell_width)


def line_runs(lines: list[int]) -> list[tuple[int, int]]:
    """Sorted line numbers as runs of consecutive lines: (first, count) each."""
    runs: list[tuple[int, int]] = []
    for line in lines:
        if runs and runs[-1][0] + runs[-1][1] == line:
            runs[-1] = (runs[-1][0], runs[-1][1] + 1)
        else:
            runs.append((line, 1))
    return runs


def row_costs(
    grid: Grid,
    y: int,
    x0: int,
    x1: int,
    planner: Planner | None,
    planner_costs: bool,
    initial: np.ndarray | None,
) -> np.ndarray:
    """The C-cost codes the cost zoom shows on row ``y``: ``initial``, the planner's, or none.

    ``initial``: the map's initial costs, shown when there is no planner (if given).
    """
    blocked = grid.blocked[y, x0:x1]
    if planner is None and initial is not None:
        costs = initial[y, x0:x1].astype(np.uint32)
    elif planner is None or not planner_costs:
        return np.where(blocked, INFINITE, NO_COST).astype(np.uint32)
    else:
        costs = np.array(planner.row_costs(y, x0, x1), dtype=np.uint32)
    costs[blocked] = INFINITE
    return costs


def layered_style(names: tuple[str, ...], style_of: Callable[..., Style]) -> Style:
    """Layer component styles: each sets only the attributes its CSS sets.

    ``style_of`` is the widget's ``get_component_rich_style``, which does not
    merge several classes, so each class is resolved alone (which blends its
    colours against the widget's background) and added on top of the ones
    before.
    """
    style = style_of(names[0])
    for name in names[1:]:
        full = style_of(name)
        partial = style_of(name, partial=True)
        style += Style(
            color=full.color if partial.color is not None else None,
            bgcolor=full.bgcolor if partial.bgcolor is not None else None,
            bold=partial.bold,
            dim=partial.dim,
            italic=partial.italic,
            underline=partial.underline,
            reverse=partial.reverse,
            strike=partial.strike,
        )
    return style


def line_cells(source: Cell, target: Cell) -> list[Cell]:
    """The cells of a straight line from ``source`` to ``target`` (Bresenham), both ends in."""
    x, y = source
    tx, ty = target
    dx, dy = abs(tx - x), -abs(ty - y)
    sx = 1 if tx > x else -1
    sy = 1 if ty > y else -1
    error = dx + dy
    cells = [(x, y)]
    while (x, y) != (tx, ty):
        double = 2 * error
        if double >= dy:
            error += dy
            x += sx
        if double <= dx:
            error += dx
            y += sy
        cells.append((x, y))
    return cells
