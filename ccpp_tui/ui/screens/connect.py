"""Ask where the robots are: a serial port, a device path or a pyserial URL each, and a baud rate.

The first robot's goes in the one-line field; a fleet's other robots go
below it, a line each: a device or URL, or ``$ COMMAND``, a shell command
whose output is the robot's feed (as ``--exec`` runs it).
"""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal
from textual.widgets import Input, Label, OptionList, TextArea
from textual.widgets.option_list import Option

from ccpp_tui.robot.sources import (
    DEFAULT_BAUD,
    ExecSpec,
    PortError,
    SerialSpec,
    SourceSpec,
    list_ports,
)
from ccpp_tui.ui.screens.form import FormDialog

#: how a line of the robots' list names a shell command
COMMAND_PREFIX = "$ "


class ConnectDialog(FormDialog[list[SourceSpec]]):
    """The ports found (F5 looks again), the device or URL, more robots, and the baud rate.

    The answer is a link a robot: one for one robot, as before fleets.
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("f5", "rescan", "Rescan ports"),
    ]

    ok_label = "Connect"

    def __init__(
        self, url: str = "", baudrate: int = DEFAULT_BAUD, more: tuple[str, ...] = ()
    ) -> None:
        super().__init__("Connect to the robot")
        self._url = url
        self._baudrate = baudrate
        self._more = more

    def compose_fields(self) -> ComposeResult:
        yield Label("Serial ports (F5 rescans):")
        yield OptionList(id="ports")
        yield Label("Device or URL, and the baud rate:", classes="dialog-field")
        # One row for both, so that the form fits a 24-line terminal with its buttons.
        with Horizontal(classes="dialog-row"):
            yield Input(
                self._url,
                placeholder="/dev/ttyACM0, loop://, socket://HOST:PORT, rfc2217://HOST:PORT",
                id="url",
            )
            yield Input(str(self._baudrate), type="integer", id="baud")
        yield Label("More robots, a line each (a fleet):")
        yield TextArea(
            "\n".join(self._more),
            id="more",
            soft_wrap=False,
            placeholder=f"/dev/ttyACM1, a URL, or {COMMAND_PREFIX}COMMAND (a shell command)",
        )

    def on_mount(self) -> None:
        self.action_rescan()
        self.query_one("#url", Input).focus()

    def action_rescan(self) -> None:
        ports = self.query_one("#ports", OptionList)
        ports.clear_options()
        found = list_ports()
        if not found:
            ports.add_option(Option("no serial ports found: type a path or URL", disabled=True))
        for port in found:
            label = f"{port.device}  {port.description}".rstrip()
            ports.add_option(Option(label, id=port.device))

    @on(OptionList.OptionHighlighted, "#ports")
    @on(OptionList.OptionSelected, "#ports")
    def _pick(self, event: OptionList.OptionHighlighted | OptionList.OptionSelected) -> None:
        if event.option.id is not None:
            self.query_one("#url", Input).value = event.option.id
        if isinstance(event, OptionList.OptionSelected):
            self.query_one("#baud", Input).focus()

    def answer(self) -> list[SourceSpec]:
        url = self.query_one("#url", Input).value.strip()
        baud = self.query_one("#baud", Input).value.strip()
        if not url:
            raise ValueError("Enter a device path or a URL (or pick a port above)")
        if not baud.isdigit() or int(baud) <= 0:
            raise ValueError("The baud rate is a whole number above 0, such as 115200")
        more = self.query_one("#more", TextArea).text.splitlines()
        entries = [url, *(line.strip() for line in more if line.strip())]
        return [_spec(entry, int(baud), number) for number, entry in enumerate(entries, start=1)]


def _spec(entry: str, baudrate: int, number: int) -> SourceSpec:
    """Robot ``number``'s link as the dialog names it; ``ValueError`` saying what is wrong."""
    if entry.startswith(COMMAND_PREFIX.strip()):
        command = entry[1:].strip()
        if not command:
            raise ValueError(f"Robot {number}: {COMMAND_PREFIX}is followed by a shell command")
        return ExecSpec(command)
    try:
        return SerialSpec(entry, baudrate)
    except PortError as error:
        if number == 1:
            raise  # (a ValueError) said as it was before fleets
        raise ValueError(f"Robot {number}: {error.found}") from None
