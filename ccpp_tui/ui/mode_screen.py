"""What every mode of the map screen shares: the document, the mode, the status line, files.

:class:`ModeScreen` is the base of the mode mixins (``ui/edit_mode.py``,
``ui/plan_mode.py``) and of :class:`~ccpp_tui.ui.app.MapScreen`, which
combines them.  The mixins subclass it (and so ``Screen``), so Textual finds
their ``action_*`` methods and ``@on`` handlers on the combined screen.

The status line follows one rule in every mode: it shows the latest message
until the next one replaces it; switching mode replaces it with the new mode's
hint, and an action that ends clears its own prompt.  Failures also ring the
bell, and failures of files and background jobs (which may come back after the
user has moved on) are shown as a notification too.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual.reactive import reactive
from textual.screen import Screen

from ccpp_tui.editing import CellsEdit, EditRefused, GridEdit, MapDocument
from ccpp_tui.grid import Grid
from ccpp_tui.planner import DEFAULT_ORDER, Plan, RobotModel
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.ui.keys import Mode
from ccpp_tui.ui.screens.confirm import UnsavedChangesDialog
from ccpp_tui.ui.screens.save_as import PathDialog
from ccpp_tui.ui.widgets.map_view import MapView
from ccpp_tui.ui.widgets.status import StatusBar


class ModeScreen(Screen[None]):
    """The map screen's shared state and services; see the module docstring."""

    #: the mode; changing it refreshes the Footer (``bindings=True``), and
    #: ``MapScreen.watch_mode`` rearranges the screen
    mode: reactive[Mode] = reactive[Mode]("edit", bindings=True, init=False)

    def __init__(
        self, document: MapDocument, *, order: str = DEFAULT_ORDER, planner: str = DEFAULT_PLANNER
    ) -> None:
        super().__init__()
        self.document = document
        self.order = order
        #: the registry name of the planner Plan mode steps through
        self.planner_name = planner

    # -- hooks the modes provide -------------------------------------------

    def document_changed(self, edit: CellsEdit | GridEdit | None) -> None:
        """Call after changing :attr:`document`: redraws what shows the map's state."""
        raise NotImplementedError

    def ensure_plan(self) -> None:
        """Show the plan for the map as it is now (planning it anew if it is stale)."""
        raise NotImplementedError

    def cursor_details(self, x: int, y: int) -> list[str]:
        """What the status line says about the cursor's cell beyond free/obstacle/start."""
        return []

    # -- services ----------------------------------------------------------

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

    def fail(self, text: str, title: str) -> None:
        """A failure that may come back late: on the status line and as a notification."""
        self.refuse(text)
        self.app.notify(text, title=title, severity="error")

    def update_header(self) -> None:
        doc = self.document
        grid = doc.grid
        marker = " ●" if doc.dirty else ""
        new = " (new file)" if doc.path is not None and not doc.path.exists() else ""
        self.app.title = f"{doc.name}{marker}{new}"
        self.app.sub_title = f"{grid.width}×{grid.height} · {self.mode.capitalize()} mode"

    def show_cursor(self) -> None:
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
        parts += self.cursor_details(x, y)
        self.status_bar.show_cursor("  ·  ".join(parts))

    # -- files -------------------------------------------------------------

    def action_save(self) -> None:
        if self.document.path is None:
            self.action_save_as()
        else:
            self.save_to(self.document.path)

    def action_save_as(self, then: Callable[[], object] | None = None) -> None:
        doc = self.document

        def chosen(path: Path | None) -> None:
            if path is not None and self.save_to(path) and then is not None:
                then()

        self.app.push_screen(
            PathDialog("Save map as", doc.save_suggestion, current=doc.path), chosen
        )

    def save_to(self, path: Path) -> bool:
        try:
            saved = self.document.save(path)
        except EditRefused as refused:
            self.refuse(f"Not saved: {refused}")
            return False
        except OSError as error:
            reason = error.strerror or str(error)
            self.fail(f"Not saved: {reason} ({path}); the old file is unchanged", "Not saved")
            return False
        except Exception as error:  # any failure (a refused FIFO...) is a message, never an exit
            reason = str(error) or type(error).__name__
            self.fail(f"Not saved: {reason}; the old file is unchanged", "Not saved")
            return False
        self.update_header()
        self.status(f"Saved {saved}")
        if self.document.grid.frame is not None:
            self.app.notify(
                "Text and .map files keep no metric frame (origin, cell size): the map saved"
                " has cells only. Exports in metres from this session still use the frame.",
                title="Saved without the metric frame",
            )
        return True

    def confirm_unsaved(self, doing: str, proceed: Callable[[], object]) -> None:
        """Run ``proceed()`` now if nothing would be lost, else after asking save/discard/cancel."""
        if not self.document.dirty:
            proceed()
            return

        def answered(choice: str | None) -> None:
            if choice == "discard":
                proceed()
            elif choice == "save":
                if self.document.path is None:
                    self.action_save_as(then=proceed)
                elif self.save_to(self.document.path):
                    proceed()

        self.app.push_screen(UnsavedChangesDialog(self.document.name, doing), answered)

    # -- exports -----------------------------------------------------------

    def export_plan(self, plan: Plan, grid: Grid, *, title: str, name: str, note: str) -> None:
        """Ask for a file and write ``plan`` over ``grid`` there, in the format its name asks for.

        ``name`` is the suggested file's suffix after the map's name (``.csv``);
        ``.waypoints.csv``, ``.yaml``, ``.geojson``, ``.png`` and ``.h`` names
        write the other exports (:mod:`ccpp_tui.export.by_name`).
        """
        from ccpp_tui.export.by_name import NAMES_NOTE, write_named_export

        doc = self.document
        base = doc.save_suggestion
        suggestion = Path(f"{base.stem}{name}") if base is not None else Path(f"plan{name}")
        if base is not None:
            suggestion = base.with_name(suggestion.name)

        def chosen(path: Path | None) -> None:
            if path is None:
                return
            try:
                kind = write_named_export(
                    path, plan, grid, RobotModel(), source=doc.name, keep=doc.source_files()
                )
            except ValueError as refused:
                self.refuse(f"Not exported: {refused}")
                return
            except OSError as error:
                self.fail(f"Not exported: {error.strerror or error} ({path})", "Not exported")
                return
            except Exception as error:  # a refused target (a FIFO...): a message, never an exit
                self.fail(f"Not exported: {error or type(error).__name__}", "Not exported")
                return
            self.status(f"Exported {len(plan.path) - 1:,} moves to {path} ({kind})")

        self.app.push_screen(
            PathDialog(
                title,
                suggestion,
                note=f"{note}\nby the name: {NAMES_NOTE}",
                placeholder=suggestion.name,
            ),
            chosen,
        )
