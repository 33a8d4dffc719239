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
            yield Label(
                f"Save them before you {self.doing}?\ns: Save · d: Discard · escape: Cancel",
                classes="dialog-note",
            )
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


class ConfirmDialog(ModalScreen[bool]):
    """Ask before a key does something that cannot be undone; ``escape`` (or n) says no."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,n", "answer(False)", "No"),
        Binding("y", "answer(True)", "Yes", show=False),
    ]

    def __init__(self, question: str, note: str, yes: str) -> None:
        super().__init__()
        self.question = question
        self.note = note
        self.yes = yes

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.question, classes="dialog-title")
            yield Label(
                f"{self.note}\ny or enter on {self.yes}: yes; escape or n: no",
                classes="dialog-note",
            )
            with Horizontal(classes="dialog-buttons"):
                yield Button(self.yes, variant="error", id="yes")
                yield Button("Cancel", id="no")

    def on_mount(self) -> None:
        self.query_one("#no", Button).focus()

    @on(Button.Pressed)
    def pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)


class ChangedOnDiskDialog(ConfirmDialog):
    """Replace a file another program changed since the map was opened, or keep it.

    ``escape`` keeps it (answers False), so nobody's work is lost by accident.
    """

    def __init__(self, path: Path) -> None:
        super().__init__(
            f"{path.name} changed on disk",
            f"Another program changed {path} since it was opened here."
            " Replace it with this map, losing those changes?",
            "Replace",
        )
        self.path = path
