"""Ask what to do with unsaved changes before they would be lost."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar, Literal

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Label

UnsavedChoice = Literal["save", "discard", "cancel"]


class UnsavedChangesDialog(ModalScreen[UnsavedChoice]):
    """Save, discard or cancel; ``escape`` cancels, so nothing is lost by accident."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "choose('cancel')", "Cancel"),
        Binding("s", "choose('save')", "Save", show=False),
        Binding("d", "choose('discard')", "Discard", show=False),
    ]

    def __init__(self, name: str, doing: str) -> None:
        super().__init__()
        self.map_name = name
        self.doing = doing

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(f"{self.map_name} has unsaved changes", classes="dialog-title")
            yield Label(f"Save them before you {self.doing}?", classes="dialog-note")
            with Horizontal(classes="dialog-buttons"):
                yield Button("Save", variant="primary", id="save")
                yield Button("Discard", variant="error", id="discard")
                yield Button("Cancel", id="cancel")

    def on_mount(self) -> None:
        self.query_one("#cancel", Button).focus()

    @on(Button.Pressed)
    def pressed(self, event: Button.Pressed) -> None:
        assert event.button.id in ("save", "discard", "cancel")
        self.dismiss(event.button.id)  # type: ignore[arg-type]

    def action_choose(self, choice: UnsavedChoice) -> None:
        self.dismiss(choice)


class ChangedOnDiskDialog(ModalScreen[bool]):
    """Replace a file another program changed since the map was opened, or keep it.

    ``escape`` keeps it (answers False), so nobody's work is lost by accident.
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "choose(False)", "Cancel"),
    ]

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(f"{self.path.name} changed on disk", classes="dialog-title")
            yield Label(
                f"Another program changed {self.path} since it was opened here."
                " Replace it with this map, losing those changes?",
                classes="dialog-note",
            )
            with Horizontal(classes="dialog-buttons"):
                yield Button("Replace", variant="error", id="replace")
                yield Button("Cancel", id="cancel")

    def on_mount(self) -> None:
        self.query_one("#cancel", Button).focus()

    @on(Button.Pressed)
    def pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "replace")

    def action_choose(self, replace: bool) -> None:
        self.dismiss(replace)
