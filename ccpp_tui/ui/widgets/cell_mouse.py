"""Mouse presses and drags over a grid of cells, turned into cell messages.

The base of :class:`~ccpp_tui.ui.widgets.map_view.MapView`: a press posts
``CellClicked``, each further cell under the held pointer ``CellDragged``
(interpolated along a straight line, so a fast drag gives a continuous line),
and the release, or losing the mouse, ``DragEnded``.  Subclasses say which
cell is under a point (:meth:`CellMouse.cell_at`) and follow the pointer
(:meth:`CellMouse.dragged_to`).
"""

from __future__ import annotations

from dataclasses import dataclass

from textual import events
from textual.geometry import Offset
from textual.message import Message
from textual.scroll_view import ScrollView

from ccpp_tui.maps.grid import Cell
from ccpp_tui.ui.drawing.picture import line_cells


@dataclass
class _CellMessage(Message):
    """A message about one cell of a map view (``map_view`` is the view)."""

    map_view: CellMouse
    cell: Cell

    @property
    def control(self) -> CellMouse:
        return self.map_view


class CellMouse(ScrollView):
    """A scroll view of cells that reports presses and drags by cell."""

    class CursorMoved(_CellMessage):
        """The cursor is on a new cell."""

    @dataclass
    class CellClicked(_CellMessage):
        """A mouse button went down on a cell (1 left, 2 middle, 3 right)."""

        button: int

    @dataclass
    class CellDragged(_CellMessage):
        """The pointer reached another cell while the button is held."""

        button: int

    @dataclass
    class DragEnded(_CellMessage):
        """The button went up; ``cell`` is the last cell of the press or drag."""

        button: int

    #: the button held and the last cell reported, while dragging
    _drag: tuple[int, Cell] | None = None

    def cell_at(self, offset: Offset, clamp: bool = False) -> Cell | None:
        """The cell under a content offset (``None`` off the map, unless ``clamp``)."""
        raise NotImplementedError

    def dragged_to(self, cell: Cell) -> None:
        """The pointer pressed or dragged onto ``cell``."""
        raise NotImplementedError

    # -- mouse -------------------------------------------------------------

    def on_mouse_down(self, event: events.MouseDown) -> None:
        offset = event.get_content_offset(self)
        cell = None if offset is None else self.cell_at(offset)
        if cell is None:
            return
        event.stop()
        self.focus()
        self.capture_mouse()
        self._drag = (event.button, cell)
        self.dragged_to(cell)
        self.post_message(self.CellClicked(self, cell, event.button))

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self._drag is None:
            return
        button, last = self._drag
        target = self.cell_at(event.get_content_offset_capture(self), clamp=True)
        if target is None or target == last:
            return
        for cell in line_cells(last, target)[1:]:
            self.post_message(self.CellDragged(self, cell, button))
        self._drag = (button, target)
        self.dragged_to(target)

    def on_mouse_up(self, event: events.MouseUp) -> None:
        self._end_drag()

    def on_mouse_release(self, event: events.MouseRelease) -> None:
        # Losing the capture (another widget took it, the app lost focus) ends the drag too.
        self._end_drag()

    def _end_drag(self) -> None:
        if self._drag is None:
            return
        button, cell = self._drag
        self._drag = None
        self.release_mouse()
        self.post_message(self.DragEnded(self, cell, button))
