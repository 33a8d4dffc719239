"""Ask where the robot is: a serial port, a device path or a pyserial URL, and a baud rate."""

from __future__ import annotations

from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.widgets import Input, Label, OptionList
from textual.widgets.option_list import Option

from ccpp_tui.robot.sources import DEFAULT_BAUD, SerialSpec, list_ports
from ccpp_tui.ui.screens.form import FormDialog


class ConnectDialog(FormDialog[SerialSpec]):
    """The ports found (F5 looks again), the device or URL, and the baud rate."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("f5", "rescan", "Rescan ports"),
    ]

    ok_label = "Connect"

    def __init__(self, url: str = "", baudrate: int = DEFAULT_BAUD) -> None:
        super().__init__("Connect to the robot")
        self._url = url
        self._baudrate = baudrate

    def compose_fields(self) -> ComposeResult:
        yield Label("Serial ports (F5 rescans):")
        yield OptionList(id="ports")
        yield Label("Device or URL:", classes="dialog-field")
        yield Input(
            self._url,
            placeholder="/dev/ttyACM0, loop://, socket://HOST:PORT, rfc2217://HOST:PORT, hwgrep://",
            id="url",
        )
        yield Label("Baud rate:", classes="dialog-field")
        yield Input(str(self._baudrate), type="integer", id="baud")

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

    def answer(self) -> SerialSpec:
        url = self.query_one("#url", Input).value.strip()
        baud = self.query_one("#baud", Input).value.strip()
        if not url:
            raise ValueError("Enter a device path or a URL (or pick a port above)")
        if not baud.isdigit() or int(baud) <= 0:
            raise ValueError("The baud rate is a whole number above 0, such as 115200")
        return SerialSpec(url, int(baud))
