"""The map view: a scrollable, zoomable grid drawn with Textual's Line API.

It draws a :class:`~ccpp_tui.maps.grid.Grid` and, optionally, a planner (C-costs,
covered cells, the robot and the trail as arrows, as in the paper's Figure 5), a
cursor, a shape preview and Monitor overlays; y is up (top line: ``height - 1``).

Public API::

    view = MapView(grid)                  # MapView() draws nothing until show_grid()
    view.show_grid(grid)                  # a new, replaced or resized map: full redraw
    view.refresh_cells(cells)             # after editing grid.blocked / grid.start in place
    view.show_planner(planner)            # draw its costs, coverage, robot, trail; None stops
    view.follow_move(move)                # after move = planner.step()
    view.undo_move(move)                  # after move = planner.step_back()
    view.sync_planner()                   # after planner.reset(), run(), or many steps at once
    view.set_preview(cells)               # shape-tool preview; () clears
    view.set_layer(Layer.REPORTED, cells), view.add_to_layer(...)  # a Monitor layer: cells/mask
    view.set_planned(path)                # a plan drawn as an overlay of arrows; None clears
    view.set_robot(cell, heading="N")     # the robot's reported cell; set_robot(None) clears
    view.set_owners(owners)               # a fleet: each cell's robot (ints, 0 none); None clears
    view.set_robots([(cell, "N"), ...])   # a fleet's markers, robot i + 1 at index i; () clears
    view.zoom, view.zoom_in(), view.zoom_out()   # 1 char, 2 chars, C-costs, the whole map
    view.cursor, view.move_cursor(dx, dy), view.cursor = (x, y)   # scrolls it into view
    view.scroll_to_cell(cell, jump=True)  # follow the robot: centre it when it leaves the view
    view.cell_at(offset)                  # a content offset -> the cell under it, or None
    view.grid, view.planner, view.trail   # what is drawn (Trail: arrows, visits, backtracks)
    view.layer_cells(layer), view.cell_look(cell)   # a layer's mask; a cell's (text, style)

Every setter refreshes only the rows it changed.  Messages (all carry
``map_view``; cells are ``(x, y)`` with y up):

* :class:`MapView.CursorMoved` ``(cell)``: the cursor moved, by key or mouse;
* :class:`MapView.CellClicked` ``(cell, button)``: a mouse button went down on a cell;
* :class:`MapView.CellDragged` ``(cell, button)``: each further cell under the pointer
  while the button is held, interpolated so a fast drag gives a continuous line;
* :class:`MapView.DragEnded` ``(cell, button)``: the button went up (after every
  ``CellClicked``, dragged or not), so one press-drag-release can be one undo step.

The widget has no key bindings (the app binds keys to :meth:`move_cursor` and
friends).  Colours come from component classes (``map-view--free``, ...), so
``.tcss`` and themes restyle it; :class:`~ccpp_tui.ui.widgets.legend.Legend` explains them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import ClassVar

import numpy as np
from rich.style import Style
from textual import events
from textual.cache import LRUCache
from textual.geometry import Offset, Region, Size, Spacing
from textual.reactive import reactive
from textual.strip import Strip

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Move, initial_costs
from ccpp_tui.planner.base import Planner
from ccpp_tui.ui.drawing import overview, picture
from ccpp_tui.ui.drawing.look import (
    COMPONENT_CLASSES,
    MAP_VIEW_CSS,
    SWATCHES,
    Layer,
    Swatch,
    look_of,
)
from ccpp_tui.ui.drawing.overlays import Marker, Overlays, marker
from ccpp_tui.ui.drawing.trail import Trail
from ccpp_tui.ui.widgets.cell_mouse import CellMouse

__all__ = ["COST_ZOOM", "OVERVIEW_ZOOM", "SWATCHES", "ZOOM_WIDTHS", "Layer", "MapView", "Swatch"]

#: characters per cell (per block, at the overview) at each zoom level
ZOOM_WIDTHS = (1, 2, 3, 1)
#: the zoom level that shows each cell's C-cost
COST_ZOOM = 2
#: the zoom level that fits the whole map: one glyph per block (``map_overview``)
OVERVIEW_ZOOM = 3


class MapView(CellMouse, can_focus=True, inherit_bindings=False):
    """A grid map with costs, trail, cursor and overlays; see the module docstring."""

    COMPONENT_CLASSES: ClassVar[set[str]] = set(COMPONENT_CLASSES)
    DEFAULT_CSS = MAP_VIEW_CSS

    zoom: reactive[int] = reactive(1)
    cursor: reactive[Cell] = reactive((0, 0))

    def __init__(
        self,
        grid: Grid | None = None,
        *,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
        disabled: bool = False,
        map_costs: bool = False,
    ) -> None:
        """``map_costs``: with no planner shown, the cost zoom shows each cell's
        initial C-cost (section II), following edits; otherwise it shows none."""
        super().__init__(name=name, id=id, classes=classes, disabled=disabled)
        self._grid: Grid | None = None
        self._map_costs = map_costs
        # The map's initial C-costs, computed when first drawn after a change.
        self._initial_costs: np.ndarray | None = None
        self._planner: Planner | None = None
        # Whether the cost zoom shows the planner's C-costs (it plans by them).
        self._planner_costs = True
        self._trail: Trail | None = None
        self._planned: Trail | None = None
        self._overlays = Overlays(0, 0)
        # Strips are keyed on what a row shows: its version (bumped by every
        # change to a cell of it), the columns, the scroll and the epoch
        # (bumped when the zoom or the styles change).
        self._row_version: list[int] = []
        self._epoch = 0
        self._strips: LRUCache[tuple[int, ...], Strip] = LRUCache(1024)
        self._looks: dict[int, tuple[str, Style]] = {}
        self._styles: dict[tuple[str, ...], Style] = {}
        self._drag: tuple[int, Cell] | None = None
        self._block = 1  # at the overview: the width of the block of cells a glyph shows
        self._pending_rows: set[int] = set()
        self._flush_scheduled = False
        if grid is not None:
            self.show_grid(grid)

    # -- what is drawn -----------------------------------------------------

    @property
    def grid(self) -> Grid | None:
        return self._grid

    @property
    def planner(self) -> Planner | None:
        return self._planner

    @property
    def trail(self) -> Trail | None:
        """The planner's trail as drawn (arrows, visits, backtrack marks)."""
        return self._trail

    @property
    def block(self) -> int:
        """Cells per glyph across: the overview's block width, else 1."""
        return self._block if self.zoom == OVERVIEW_ZOOM else 1

    @property
    def block_height(self) -> int:
        """Cells per glyph down: the overview's block is twice as tall as it is wide."""
        return overview.TALL * self.block if self.zoom == OVERVIEW_ZOOM else 1

    @property
    def cell_width(self) -> int:
        """Characters per cell at the current zoom."""
        return ZOOM_WIDTHS[self.zoom]

    def show_grid(self, grid: Grid) -> None:
        """Draw ``grid``; drops the planner, overlays and robot if its size changed.  The
        first map puts the cursor on its start; a resize keeps it (or puts it on the edge)."""
        old = self._grid
        self._grid = grid
        self._initial_costs = None
        if old is None or old.size != grid.size:
            self._planner = self._trail = self._planned = None
            self._overlays = Overlays(grid.width, grid.height)
            self._row_version = [0] * grid.height
            cursor = (grid.effective_start or (0, 0)) if old is None else self.cursor
            self.set_reactive(MapView.cursor, self.validate_cursor(cursor))
        self._update_virtual_size()
        self._refresh_all()
        self.scroll_to_cell(self.cursor)

    def refresh_cells(self, cells: Iterable[Cell]) -> None:
        """Redraw the rows of ``cells`` (after the grid changed there)."""
        rows = {y for _, y in cells}
        if self._map_costs and self._planner is None:
            # A cell's change moves the initial costs of the rows beside it too.
            self._initial_costs = None
            rows |= {y + 1 for y in rows} | {y - 1 for y in rows}
        self._touch_rows(rows)

    def show_planner(
        self, planner: Planner | None, costs: bool = True, trail: Trail | None = None
    ) -> None:
        """Draw ``planner``'s C-costs, covered cells, robot and trail (``None`` stops).

        ``costs``: whether the cost zoom shows the C-costs; only for a planner
        that plans by them, where they explain its choices.  ``trail``, if
        given, is the planner's trail as it is now (built off the UI thread);
        otherwise it is built here from the planner's path.
        """
        if planner is not None:
            grid = self._require_grid()
            if planner.grid.size != grid.size:
                raise ValueError(f"planner map is {planner.grid.size}, the view's is {grid.size}")
        self._planner = planner
        self._planner_costs = costs
        self._initial_costs = None
        self.sync_planner(trail)

    def sync_planner(self, trail: Trail | None = None) -> None:
        """Redraw everything from the planner's state (after a reset, a run or a jump).

        ``trail``: the planner's trail as it is now, if the caller built it
        (:meth:`Trail.of_planner`, in a worker for a long path).
        """
        planner = self._planner
        if planner is None:
            self._trail = None
        else:
            self._trail = trail if trail is not None else Trail.of_planner(planner)
        self._refresh_all()

    def follow_move(self, move: Move | None) -> None:
        """Draw the move the planner just made (``planner.step()``'s result)."""
        if move is None or self._planner is None or self._trail is None:
            return
        if len(self._trail) != move.step:
            # Moves were made without telling the view: draw the planner as it is.
            self.sync_planner()
            return
        changed = self._trail.push(move.cell, move.kind)
        self._touch_rows(self._rows_around(move.cell, changed))

    def undo_move(self, move: Move | None) -> None:
        """Draw the planner after ``planner.step_back()`` returned ``move``."""
        if move is None or self._planner is None or self._trail is None:
            return
        if len(self._trail) != move.step + 1:
            self.sync_planner()
            return
        changed = self._trail.pop()
        self._touch_rows(self._rows_around(move.cell, changed))

    def set_preview(self, cells: Iterable[Cell] | np.ndarray) -> None:
        """Show the cells a shape tool would change (empty to clear)."""
        self.set_layer(Layer.PREVIEW, cells)

    def set_layer(self, layer: Layer, cells: Iterable[Cell] | np.ndarray) -> None:
        """Make ``layer`` exactly ``cells`` (cells, or a (height, width) bool mask)."""
        self._touch_rows(self._overlays.set_layer(layer, cells))

    def add_to_layer(self, layer: Layer, cells: Iterable[Cell] | np.ndarray) -> None:
        """Add ``cells`` (cells, or an (n, 2) array of x, y) to ``layer``; numpy throughout."""
        xy = np.asarray(cells if isinstance(cells, np.ndarray) else list(cells), dtype=np.intp)
        self._touch_rows(self._overlays.add_to_layer(layer, xy.reshape(-1, 2)))

    def layer_cells(self, layer: Layer) -> np.ndarray:
        """The (height, width) bool mask of ``layer``."""
        mask: np.ndarray = (self._overlays.layers & layer) != 0
        return mask

    def set_planned(self, path: Sequence[Cell] | np.ndarray | Trail | None) -> None:
        """Draw a planned path (or its prebuilt :class:`Trail`) as arrows; ``None`` clears it."""
        grid = self._require_grid()
        if path is None or isinstance(path, Trail):
            self._planned = path
        else:
            self._planned = Trail.from_path(grid.width, grid.height, path)
        self._refresh_all()

    def set_robot(self, cell: Cell | None, heading: str | None = None) -> None:
        """Show the robot on ``cell`` facing ``heading`` (N, S, E, W or None).

        This wins over the planner's position; ``set_robot(None)`` clears it.
        """
        self._touch_rows(self._overlays.set_robot(None if cell is None else marker(cell, heading)))

    def set_owners(self, owners: np.ndarray | None) -> None:
        """Draw each cell in the colour of its robot: ``owners`` is a (height, width)
        int array of robot numbers (1-based; 0 for nobody's cell), ``None`` clears.

        A robot's uncovered ground is tinted, what is covered there (by the
        planner, the :attr:`Layer.COVERED` or the reported layer) is drawn
        strong: a fleet plan's territories, or who covered what in a run.
        """
        self._require_grid()
        rows = self._overlays.set_owners(owners)
        if rows is None:
            self._refresh_all()
        else:
            self._touch_rows(rows)

    def set_robots(self, robots: Sequence[tuple[Cell, str | None]]) -> None:
        """Show a fleet's robots: robot ``i + 1`` on ``robots[i]``'s cell, facing its
        heading (N, S, E, W or None), each marker in its robot's colour; ``()`` clears."""
        markers = [marker(cell, heading) for cell, heading in robots]
        self._touch_rows(self._overlays.set_robots(markers))

    # -- cursor and zoom ---------------------------------------------------

    def move_cursor(self, dx: int, dy: int) -> None:
        """Move the cursor by (dx, dy) cells (blocks at the overview), y up; stops at the edge."""
        x, y = self.cursor
        self.cursor = (x + dx * self.block, y + dy * self.block_height)

    def page(self, direction: int) -> None:
        """Move the cursor a screenful of rows up (``direction`` 1) or down (-1)."""
        rows = max(1, self.scrollable_content_region.height - 2)
        self.move_cursor(0, direction * rows)

    def row_end(self, direction: int) -> None:
        """Move the cursor to the first (``direction`` -1) or last (1) column of its row."""
        grid = self._grid
        if grid is not None:
            self.cursor = (0 if direction < 0 else grid.width - 1, self.cursor[1])

    def zoom_in(self) -> None:
        self.zoom += 1

    def zoom_out(self) -> None:
        self.zoom -= 1

    def on_mount(self) -> None:
        # Once the view has a size: the cursor is always on screen.
        self.call_after_refresh(self._scroll_to_cursor)

    def on_resize(self, event: events.Resize) -> None:
        block = self._block
        self._update_virtual_size()
        if self._block != block and self.zoom == OVERVIEW_ZOOM:
            self._refresh_all()
        self._scroll_to_cursor()

    def _scroll_to_cursor(self) -> None:
        self.scroll_to_cell(self.cursor)

    def validate_cursor(self, cell: Cell) -> Cell:
        grid = self._grid
        if grid is None:
            return (0, 0)
        x, y = cell
        return (max(0, min(grid.width - 1, x)), max(0, min(grid.height - 1, y)))

    def watch_cursor(self, old: Cell, new: Cell) -> None:
        self._touch_rows({old[1], new[1]})
        self.scroll_to_cell(new)
        self.post_message(self.CursorMoved(self, new))

    def validate_scroll_x(self, value: float) -> float:
        # Whole cells only, so that the left column is never a cut cell (a
        # cost "5→" cropped to "→" would read as something else).  Rounding
        # away from the old offset keeps a one-character scroll (the wheel)
        # moving by one cell instead of snapping back.
        cw = self.cell_width
        cells = value / cw
        if value > self.scroll_x:
            cells = math.ceil(cells)
        elif value < self.scroll_x:
            cells = math.floor(cells)
        return super().validate_scroll_x(round(cells) * cw)

    def validate_scroll_target_x(self, value: float) -> float:
        return self.validate_scroll_x(value)

    def validate_zoom(self, zoom: int) -> int:
        return max(0, min(len(ZOOM_WIDTHS) - 1, zoom))

    def watch_zoom(self, old: int, new: int) -> None:
        # Keep the cursor where it was on the screen, then make sure it is visible.
        x, _ = self.cursor
        screen_x = x * ZOOM_WIDTHS[old] - self.scroll_offset.x
        self._looks.clear()
        self._update_virtual_size()
        self._refresh_all()
        self.scroll_to(x=max(0, x * ZOOM_WIDTHS[new] - screen_x), animate=False)
        self.scroll_to_cell(self.cursor)

    def scroll_to_cell(self, cell: Cell, *, jump: bool = False) -> None:
        """Scroll so that ``cell`` is on screen with a margin, scrolling the least needed;
        with ``jump`` a cell off screen is centred (a view following a robot)."""
        grid = self._grid
        if grid is None or not self.is_mounted:
            return
        cw = self.cell_width
        region = Region(cell[0] * cw, grid.height - 1 - cell[1], cw, 1)
        if self.zoom == OVERVIEW_ZOOM:
            region = Region(*overview.block_of(grid, self._block, cell), 1, 1)
        margin = Spacing(1, cw, 1, cw)
        if jump:
            visible = Region(*self.scroll_offset, *self.scrollable_content_region.size)
            if not visible.shrink(margin).contains_region(region):
                self.scroll_to_region(region, center=True, animate=False, immediate=True)
            return
        self.scroll_to_region(region, spacing=margin, animate=False, immediate=True)

    def cell_at(self, offset: Offset, clamp: bool = False) -> Cell | None:
        """The cell under a content offset (``event.get_content_offset(view)``); off the
        map ``None``, or with ``clamp`` the nearest cell (at the overview: a block's top left)."""
        grid = self._grid
        if grid is None:
            return None
        x = (offset.x + self.scroll_offset.x) // self.cell_width
        y = grid.height - 1 - (offset.y + self.scroll_offset.y)
        if self.zoom == OVERVIEW_ZOOM:
            b = self._block
            x, y = x * b, grid.height - 1 - (grid.height - 1 - y) * overview.TALL * b
        if clamp:
            return self.validate_cursor((x, y))
        return (x, y) if grid.in_bounds(x, y) else None

    def dragged_to(self, cell: Cell) -> None:
        self.cursor = cell

    # -- drawing -----------------------------------------------------------

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self._looks.clear()
        self._styles.clear()
        self._epoch += 1
        self._strips.clear()

    def render_line(self, y: int) -> Strip:
        grid = self._grid
        scroll_x, scroll_y = self.scroll_offset
        width = self.size.width
        map_y = -1 if grid is None else grid.height - 1 - (y + scroll_y)
        if grid is not None and self.zoom == OVERVIEW_ZOOM:
            return self._overview_line(grid, y + scroll_y, scroll_x, width)
        if grid is None or map_y < 0:
            return Strip.blank(width, self.visual_style.rich_style)
        cw = ZOOM_WIDTHS[self.zoom]
        x0 = min(grid.width, scroll_x // cw)
        x1 = min(grid.width, -(-(scroll_x + width) // cw))
        key = (map_y, x0, x1, scroll_x, width, self._epoch, self._row_version[map_y])
        strip = self._strips.get(key)
        if strip is None:
            strip = self._build_strip(map_y, x0, x1)
            crop = scroll_x - x0 * cw
            if crop or strip.cell_length > width:
                strip = strip.crop(crop, crop + width)
            if strip.cell_length < width:
                strip = strip.extend_cell_length(width, self.visual_style.rich_style)
            self._strips[key] = strip
        return strip

    def _overview_line(self, grid: Grid, r: int, scroll_x: int, width: int) -> Strip:
        """Block row ``r`` of the overview, cached on its rows' versions."""
        b, blank = self._block, self.visual_style.rich_style
        y0, y1 = overview.block_rows(grid, b, r)
        key = (-1 - r, b, scroll_x, width, self._epoch, sum(self._row_version[y0:y1]))
        strip = self._strips.get(key)
        if strip is None and y1 <= 0:
            strip = Strip.blank(width, blank)
        elif strip is None:
            shown = (self._trail, self._planned, self._overlays, self._robot_shown(), self.cursor)
            codes = overview.block_row_codes(grid, b, r, *shown)[scroll_x : scroll_x + width]
            strip = self._codes_strip(codes).extend_cell_length(width, blank).crop(0, width)
            self._strips[key] = strip
        return strip

    def row_text(self, y: int, x0: int = 0, x1: int | None = None) -> str:
        """The text map row ``y`` shows from column ``x0`` to ``x1`` (for tests and tools)."""
        grid = self._require_grid()
        return self._build_strip(y, x0, grid.width if x1 is None else x1).text

    def cell_look(self, cell: Cell) -> tuple[str, Style]:
        """The text and style the view draws for ``cell`` now."""
        x, y = cell
        code = int(self._row_codes(y, x, x + 1)[0])
        return self._look(code)

    def swatch(self, swatch: Swatch) -> tuple[str, Style]:
        """How the map draws a legend entry, two characters wide."""
        return self._make_look(swatch.code, 2)

    def _build_strip(self, y: int, x0: int, x1: int) -> Strip:
        """Row ``y``, cells ``x0`` to ``x1``, with runs of one style merged."""
        if x1 <= x0:
            return Strip([], 0)
        return self._codes_strip(self._row_codes(y, x0, x1))

    def _codes_strip(self, codes: np.ndarray) -> Strip:
        return picture.codes_strip(codes, self._looks, self._look, ZOOM_WIDTHS[self.zoom])

    def _row_codes(self, y: int, x0: int, x1: int) -> np.ndarray:
        """The look codes of row ``y`` from ``x0`` to ``x1``, vectorised."""
        grid = self._require_grid()
        costs = self._row_costs(y, x0, x1) if self.zoom == COST_ZOOM else None
        robot = self._robot_shown()
        return picture.row_codes(
            grid,
            y,
            x0,
            x1,
            self._planner,
            self._trail,
            self._planned,
            self._overlays,
            costs,
            robot,
            self.cursor,
        )

    def _robot_shown(self) -> Marker | None:
        """The robot drawn: the reported one, else the planner's position."""
        trail, robot = self._trail, self._overlays.robot
        if robot is None and trail is not None and trail.position is not None:
            return trail.position, trail.heading
        return robot

    def _row_costs(self, y: int, x0: int, x1: int) -> np.ndarray:
        """The C-cost codes the cost zoom shows on row ``y``: initial, the planner's, or none."""
        grid = self._require_grid()
        if self._planner is None and self._map_costs and self._initial_costs is None:
            self._initial_costs = initial_costs(grid.blocked)
        initial = self._initial_costs if self._map_costs else None
        return picture.row_costs(grid, y, x0, x1, self._planner, self._planner_costs, initial)

    def _look(self, code: int) -> tuple[str, Style]:
        look = self._make_look(code, ZOOM_WIDTHS[self.zoom])
        self._looks[code] = look
        return look

    def _make_look(self, code: int, width: int) -> tuple[str, Style]:
        """The text (``width`` characters) and style of a look code."""
        text, names = look_of(code, width)
        return text, self._layered_style(names)

    def _layered_style(self, names: tuple[str, ...]) -> Style:
        style = self._styles.get(names)
        if style is None:
            style = self._styles[names] = picture.layered_style(
                names, self.get_component_rich_style
            )
        return style

    def _require_grid(self) -> Grid:
        if self._grid is None:
            raise RuntimeError("MapView has no grid yet: call show_grid(grid) first")
        return self._grid

    def _update_virtual_size(self) -> None:
        grid = self._grid
        if grid is None:
            return
        window = self.scrollable_content_region.width
        if self.zoom == OVERVIEW_ZOOM:
            self._block = overview.block_size(grid.width, grid.height, *self.size)
            self.virtual_size = Size(*overview.blocks_of(grid, self._block))
            return
        cw = ZOOM_WIDTHS[self.zoom]
        width = grid.width * cw
        if width > window:
            # A blank margin on the right, so that scrolled fully right the
            # offset is still a whole number of cells.
            width += (window - width) % cw
        self.virtual_size = Size(width, grid.height)

    def _refresh_all(self) -> None:
        self._epoch += 1
        self._strips.clear()
        self._pending_rows.clear()
        self.refresh()

    def _rows_around(self, cell: Cell, changed: Iterable[Cell]) -> set[int]:
        """Rows whose look a move onto ``cell`` changed: its 3x3 costs and ``changed``."""
        height = self._require_grid().height
        y = cell[1]
        rows = {row for row in (y - 1, y, y + 1) if 0 <= row < height}
        rows.update(row for _, row in changed)
        return rows

    def _touch_rows(self, rows: Iterable[int]) -> None:
        """Mark map rows changed; their visible lines are repainted before the next frame
        (batched: at 500 steps a second a frame holds several moves)."""
        grid = self._grid
        if grid is None:
            return
        versions = self._row_version
        pending = self._pending_rows
        height = grid.height
        for row in rows:
            if 0 <= row < height:
                versions[row] += 1
                pending.add(row)
        if pending and not self._flush_scheduled and self.is_mounted:
            self._flush_scheduled = True
            self.call_next(self._repaint_pending_rows)

    def _repaint_pending_rows(self) -> None:
        """Refresh the visible lines of the changed rows, one region per run of lines."""
        self._flush_scheduled = False
        grid = self._grid
        rows, self._pending_rows = self._pending_rows, set()
        if grid is None or not rows:
            return
        if self.zoom == OVERVIEW_ZOOM:
            self.refresh()  # a small view: every line is a cached strip
            return
        width, height = self.size
        top = grid.height - 1 - self.scroll_offset.y
        lines = sorted(line for line in (top - row for row in rows) if 0 <= line < height)
        for first, count in picture.line_runs(lines):
            self.refresh(Region(0, first, width, count))
