"""The command palette's entries: every key binding of the map screen that is allowed now.

Entries come from the bindings themselves, so the palette, the Footer and the
help screen always agree, and a command is offered only when the screen's
``check_action`` allows it (no "step" while editing, no "undo" with nothing
to undo).
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

from textual.actions import parse
from textual.binding import Binding
from textual.command import DiscoveryHit, Hit, Hits, Provider
from textual.screen import Screen


def allowed_bindings(screen: Screen[object]) -> Iterator[Binding]:
    """The screen's own described bindings that ``check_action`` allows now, one per action."""
    seen: set[str] = set()
    for binding in Binding.make_bindings(type(screen).BINDINGS):
        if not binding.description or binding.action in seen:
            continue
        seen.add(binding.action)
        name, params = parse(binding.action)[1:]
        if screen.check_action(name, params):
            yield binding


class ScreenActionsProvider(Provider):
    """Offers the current screen's allowed actions, with their keys as help."""

    def _entries(self) -> list[tuple[str, str, str]]:
        screen = self.screen
        entries = []
        for binding in allowed_bindings(screen):
            key = self.app.get_key_display(binding)
            help_text = binding.tooltip or f"key: {key}"
            if binding.tooltip:
                help_text += f"  (key: {key})"
            entries.append((binding.description, binding.action, help_text))
        return entries

    async def discover(self) -> Hits:
        for title, action, help_text in self._entries():
            yield DiscoveryHit(title, partial(self.screen.run_action, action), help=help_text)

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for title, action, help_text in self._entries():
            score = matcher.match(title)
            if score > 0:
                yield Hit(
                    score,
                    matcher.highlight(title),
                    partial(self.screen.run_action, action),
                    help=help_text,
                )
