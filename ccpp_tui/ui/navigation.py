"""Moving around a map view: the actions the map screen and the Monitor panel share."""

from __future__ import annotations

from ccpp_tui.ui.screens.go_to import go_to
from ccpp_tui.ui.widgets.map_view import MapView


class MapNavigation:
    """``action_cursor``, ``action_page``, ``action_row_end`` and ``action_go_to`` on :attr:`view`.

    Mixed into a Textual node, which binds the keys and says which map view they move.
    """

    @property
    def view(self) -> MapView:
        raise NotImplementedError

    def action_cursor(self, dx: int, dy: int) -> None:
        self.view.move_cursor(dx, dy)

    def action_page(self, direction: int) -> None:
        self.view.page(direction)

    def action_row_end(self, direction: int) -> None:
        self.view.row_end(direction)

    def action_go_to(self) -> None:
        go_to(self.view)
