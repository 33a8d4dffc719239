"""Edit mode: draw obstacles with the brush and the shape tools, set the start, undo, resize.

Every edit is one undo step of the :class:`~ccpp_tui.maps.document.MapDocument`;
after each, :meth:`EditMode.document_changed` redraws the rows it touched and
the Edit panel.  The keys are ``EDIT_KEYS`` in ``ui/keys.py``.
"""

from __future__ import annotations

import numpy as np
from textual import on
from textual.reactive import reactive

from ccpp_tui.maps.document import CellsEdit, EditRefused, GridEdit, MapDocument
from ccpp_tui.maps.grid import Cell
from ccpp_tui.maps.shapes import Tool, clip_cells, shape_cells
from ccpp_tui.ui.modes.base import ModeScreen
from ccpp_tui.ui.screens.resize import SizeDialog
from ccpp_tui.ui.widgets.map_view import MapView
from ccpp_tui.ui.widgets.side_panel import EditPanel, EditState


class EditMode(ModeScreen):
    """Edit mode's actions and mouse handling, mixed into the map screen."""

    #: the first corner of the shape being drawn (keyboard or mouse); ``escape``
    #: (cancel) is offered only while there is one
    corner: reactive[Cell | None] = reactive[Cell | None](None, bindings=True, init=False)

    def __init__(self, document: MapDocument, **kwargs: str) -> None:
        super().__init__(document, **kwargs)
        self.tool = Tool.BRUSH
        self.erase = False
        self._mouse_shape = False

    def edit_action_state(self, action: str) -> bool | None:
        """Whether an Edit mode action can run now (None: shown, but disabled)."""
        if action == "undo":
            return self.document.can_undo or None
        if action == "redo":
            return self.document.can_redo or None
        if action == "cancel_shape":
            return self.corner is not None
        return True

    # -- tools -------------------------------------------------------------

    def action_tool(self, name: str) -> None:
        self.cancel_shape()
        self.tool = Tool(name)
        hint = (
            "space toggles the cell, drag paints"
            if self.tool is Tool.BRUSH
            else "space at one corner, then at the other (or drag)"
        )
        self.status(f"Tool: {self.tool.value}; {hint}")
        self.show_edit_panel()

    def action_toggle_eraser(self) -> None:
        self.erase = not self.erase
        self.status("Shapes now paint free cells" if self.erase else "Shapes now paint obstacles")
        if self.corner is not None:
            self._show_preview(self.corner, self.view.cursor)
        self.show_edit_panel()

    def action_apply_tool(self) -> None:
        cursor = self.view.cursor
        if self.tool is Tool.BRUSH:
            self.document_changed(self.document.toggle(cursor))
            return
        if self.corner is None:
            self.corner = cursor
            self._mouse_shape = False
            self._show_preview(cursor, cursor)
            self.status(f"{self.tool.value}: corner at {cursor}; move and press space again")
            self.show_edit_panel()
        else:
            self._finish_shape(cursor)

    def action_cancel_shape(self) -> None:
        self.cancel_shape()
        self.status("Shape cancelled")

    def cancel_shape(self) -> None:
        if self.corner is not None:
            self.corner = None
            self._mouse_shape = False
            self.view.set_preview(())
            self.show_edit_panel()

    def _finish_shape(self, cell: Cell) -> None:
        corner = self.corner
        assert corner is not None
        self.corner = None
        self._mouse_shape = False
        self.view.set_preview(())
        edit = self.document.fill_shape(self.tool, corner, cell, value=not self.erase)
        # The corner's prompt is over: say what the shape did instead.
        shape = self.tool.value
        if edit is None:
            kind = "free" if self.erase else "obstacles"
            self.status(f"No {shape} drawn: its cells were {kind} already")
        else:
            cells = len(edit.index)
            verb = "Erased" if self.erase else "Drew"
            plural = "" if cells == 1 else "s"
            self.status(f"{verb} a {shape} of {cells:,} cell{plural} (ctrl+z undoes it)")
        self.document_changed(edit)

    def _show_preview(self, a: Cell, b: Cell) -> None:
        grid = self.document.grid
        xs, ys = clip_cells(*shape_cells(self.tool, a, b), grid.width, grid.height)
        mask = np.zeros(grid.blocked.shape, dtype=bool)
        mask[ys, xs] = True
        # Only the cells the shape would change: obstacles under it stay visible.
        mask &= grid.blocked if self.erase else ~grid.blocked
        self.view.set_preview(mask)

    @on(MapView.CursorMoved)
    def _cursor_moved(self, event: MapView.CursorMoved) -> None:
        self.show_cursor()
        if self.corner is not None and not self._mouse_shape:
            self._show_preview(self.corner, event.cell)

    # -- the map's start, history and size ------------------------------------

    def action_set_start(self) -> None:
        cursor = self.view.cursor
        try:
            edit = self.document.set_start(cursor)
        except EditRefused as refused:
            self.refuse(f"Start refused: {refused}")
            return
        self.status(f"Start set to ({cursor[0]}, {cursor[1]})")
        self.document_changed(edit)

    def action_undo(self) -> None:
        edit = self.document.undo()
        if edit is not None:
            self.status(f"Undone: {edit.label}")
            self.document_changed(edit)

    def action_redo(self) -> None:
        edit = self.document.redo()
        if edit is not None:
            self.status(f"Redone: {edit.label}")
            self.document_changed(edit)

    def action_clear(self) -> None:
        edit = self.document.clear()
        self.status("Map cleared (ctrl+z brings it back)" if edit else "The map is already clear")
        self.document_changed(edit)

    def action_resize(self) -> None:
        def resized(size: tuple[int, int] | None) -> None:
            if size is None:
                return
            edit = self.document.resize(*size)
            if edit is not None:
                self.status(f"Resized to {size[0]}x{size[1]} (ctrl+z undoes it)")
            self.document_changed(edit)

        grid = self.document.grid
        self.app.push_screen(
            SizeDialog("Resize map", grid.size, "Cells keep their x, y; new cells are free."),
            resized,
        )

    def action_new_map(self) -> None:
        def create(size: tuple[int, int] | None) -> None:
            if size is None:
                return
            self.replace_document(MapDocument.blank(*size))
            self.status(f"New {size[0]}x{size[1]} map; ctrl+s asks where to save it")

        def ask_size() -> None:
            self.app.push_screen(SizeDialog("New map", self.document.grid.size), create)

        self.confirm_unsaved("start a new map", ask_size)

    def replace_document(self, document: MapDocument) -> None:
        """Edit ``document`` from now on (a new or another opened map)."""
        self.document = document
        self.cancel_shape()
        self.view.show_grid(document.grid)
        self.document_changed(None)

    # -- the mouse ---------------------------------------------------------

    @on(MapView.CellClicked)
    def _mouse_down(self, event: MapView.CellClicked) -> None:
        if self.mode != "edit":
            return
        if self.tool is Tool.BRUSH:
            erase = event.button == 3 or None
            changed = self.document.begin_stroke(event.cell, False if erase else None)
            self.view.refresh_cells(changed)
            self.show_edit_panel()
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
            self.document_changed(self.document.end_stroke())
        elif self.corner is not None and self._mouse_shape:
            self._finish_shape(event.cell)

    # -- redrawing after an edit ---------------------------------------------

    def document_changed(self, edit: CellsEdit | GridEdit | None) -> None:
        """Redraw what an edit changed and everything that shows the map's state.

        In Plan mode the plan follows the map: it is made anew for the edited map.
        """
        if isinstance(edit, GridEdit):
            self.view.show_grid(self.document.grid)
        elif isinstance(edit, CellsEdit):
            # The view redraws whole rows, so one cell per changed row is enough.
            self.view.refresh_cells((0, y) for y in edit.rows(self.document.grid.width))
        if isinstance(edit, CellsEdit) and edit.start_before and edit.start_after is None:
            self.status("The start was under the new obstacles and was removed", error=True)
        self.update_header()
        self.show_edit_panel()
        self.show_cursor()
        # Undo and redo may have become possible or impossible.
        self.refresh_bindings()
        if self.mode == "plan":
            self.ensure_plan()

    def show_edit_panel(self) -> None:
        """Fill the Edit panel (shown in Edit mode; filled whenever the map changes)."""
        doc = self.document
        grid = doc.grid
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
