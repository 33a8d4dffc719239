"""The key bar: the keys the screen allows now, most important first, cut only between keys.

It replaces Textual's Footer, which, when the keys did not fit, drew its
command-palette hint over the last key and left a stray letter, and which never
showed how to quit (the app's ``ctrl+q`` is a hidden priority binding).  Here
the bar is one line of whole entries: the pinned ones (help, quit, from
:data:`~ccpp_tui.ui.keys.PINNED_ACTIONS`) always at the right end, then as
many of the others as fit, in the order :func:`~ccpp_tui.ui.keys.footer_rank`
gives (the focused widget's own keys, the mode's, the map's, the rest; the
command palette's key last).  A
click on an entry presses its key.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

from rich.style import Style
from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.screen import Screen
from textual.widget import Widget

from ccpp_tui.ui.keys import GLOBAL_KEYS, PINNED_ACTIONS, footer_rank

#: between two entries
GAP = "  "


class Entry(NamedTuple):
    key: str  # the key to press, as Textual names it
    shown: str  # the key as shown (^s, ?)
    description: str
    enabled: bool


class KeyBar(Widget):
    """One line of the keys the screen allows now; see the module docstring."""

    COMPONENT_CLASSES: ClassVar[set[str]] = {"key-bar--key", "key-bar--disabled"}

    DEFAULT_CSS = """
    KeyBar {
        height: 1;
        background: $footer-background;
        color: $footer-foreground;
    }
    KeyBar > .key-bar--key {
        color: $footer-key-foreground;
        text-style: bold;
    }
    KeyBar > .key-bar--disabled {
        color: $text-disabled;
    }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        #: (first column, last column + 1, key) of each entry drawn, for clicks
        self._spans: list[tuple[int, int, str]] = []

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self._bindings_changed)

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def _bindings_changed(self, screen: Screen[object]) -> None:
        self.refresh()

    def entries(self) -> tuple[list[Entry], list[Entry]]:
        """The pinned entries and the others, in the order they are offered."""
        app = self.app
        pinned = [
            Entry(b.key, app.get_key_display(b), b.description, True)
            for action in PINNED_ACTIONS
            for b in Binding.make_bindings(GLOBAL_KEYS)
            if b.action == action
        ]
        # One entry per action, its first key (``right,n`` shows ``→``).
        seen = {*PINNED_ACTIONS}
        ranked: list[tuple[tuple[int, int], int, Entry]] = []
        for order, (namespace, binding, enabled, _tooltip) in enumerate(
            self.screen.active_bindings.values()
        ):
            if not binding.show or binding.action in seen:
                continue
            seen.add(binding.action)
            rank = footer_rank(binding.action) if namespace is self.screen else (0, 0)
            entry = Entry(binding.key, app.get_key_display(binding), binding.description, enabled)
            ranked.append((rank, order, entry))
        if app.ENABLE_COMMAND_PALETTE:
            # Last, where there is room: the palette finds every command by name.
            palette = Binding(app.COMMAND_PALETTE_BINDING, "command_palette", "Commands")
            ranked.append(
                ((5, 0), 0, Entry(palette.key, app.get_key_display(palette), "Commands", True))
            )
        # Pinned keys show each of their keys once (``?`` for help, not also ``f1``).
        unique: dict[str, Entry] = {}
        for entry in pinned:
            unique.setdefault(entry.description, entry)
        return list(unique.values()), [entry for _, _, entry in sorted(ranked)]

    def render(self) -> Text:
        width = self.size.width
        pinned, others = self.entries()
        key_style = self.get_component_rich_style("key-bar--key")
        disabled = self.get_component_rich_style("key-bar--disabled")

        def length(entry: Entry) -> int:
            return len(entry.shown) + 1 + len(entry.description)

        right = sum(length(e) for e in pinned) + len(GAP) * max(0, len(pinned) - 1)
        room = width - right - len(GAP)
        shown: list[Entry] = []
        used = 0
        for entry in others:
            need = length(entry) + (len(GAP) if shown else 0)
            if used + need > room:
                continue  # a shorter entry further on may still fit
            shown.append(entry)
            used += need
        text = Text(no_wrap=True, overflow="crop", end="")
        self._spans = []
        for index, entry in enumerate(shown):
            if index:
                text.append(GAP)
            self._append(text, entry, key_style, disabled)
        if right <= width:
            text.append(" " * max(0, width - len(text) - right))
            for index, entry in enumerate(pinned):
                if index:
                    text.append(GAP)
                self._append(text, entry, key_style, disabled)
        return text

    def _append(self, text: Text, entry: Entry, key_style: Style, disabled: Style) -> None:
        start = len(text)
        text.append(entry.shown, key_style if entry.enabled else disabled)
        text.append(" " + entry.description, None if entry.enabled else disabled)
        self._spans.append((start, len(text), entry.key))

    def on_click(self, event: events.Click) -> None:
        for first, last, key in self._spans:
            if first <= event.x < last:
                self.app.simulate_key(key)
                return
