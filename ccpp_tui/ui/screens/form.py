"""The frame every form dialog shares: a title, fields, an error line, OK and Cancel."""

from __future__ import annotations

from typing import ClassVar, TypeVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static

Answer = TypeVar("Answer")


class FormDialog(ModalScreen[Answer | None]):
    """A modal form: ``enter`` (or OK) submits, ``escape`` (or Cancel) answers ``None``.

    Subclasses yield their fields from :meth:`compose_fields` and turn them
    into an answer in :meth:`answer`, raising ``ValueError`` with a message
    the dialog shows, so a bad value never closes it.
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel"),
    ]

    #: the label of the button that submits
    ok_label = "OK"

    def __init__(self, title: str) -> None:
        super().__init__()
        self.dialog_title = title

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.dialog_title, classes="dialog-title")
            yield from self.compose_fields()
            yield Static("", classes="dialog-error")
            with Horizontal(classes="dialog-buttons"):
                yield Label("escape cancels", classes="dialog-keys")
                yield Button(self.ok_label, variant="primary", id="ok")
                yield Button("Cancel", id="cancel")

    def compose_fields(self) -> ComposeResult:
        yield from ()

    def answer(self) -> Answer:
        raise NotImplementedError

    def show_error(self, message: str) -> None:
        self.query_one(".dialog-error", Static).update(message)

    @on(Input.Submitted)
    @on(Button.Pressed, "#ok")
    def submit(self) -> None:
        self.submit_answer()

    def submit_answer(self) -> None:
        """Close with :meth:`answer`; a dialog whose answer takes a while overrides this."""
        try:
            answer = self.answer()
        except ValueError as error:
            self.show_error(str(error))
            return
        self.dismiss(answer)

    @on(Button.Pressed, "#cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)
