"""The command palette's entries: every key binding the current screen allows now.

Entries come from the bindings themselves (the focused widget's, such as the
Monitor panel's, and the screen's), so the palette, the key bar and the help
screen always agree, and a command is offered only when its ``check_action``
allows it (no "step" while editing, no "undo" with nothing to undo).  Besides
its name, each command is found by the words people type for it
(:data:`~ccpp_tui.ui.keys.SEARCH_WORDS`): "run" finds Play, "speed" Faster
and Slower.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable, Iterator
from functools import partial

from textual.binding import Binding
from textual.command import DiscoveryHit, Hit, Hits, Provider
from textual.dom import DOMNode
from textual.screen import Screen

from ccpp_tui.ui.keys import SEARCH_WORDS


def allowed_bindings(screen: Screen[object]) -> Iterator[tuple[DOMNode, Binding]]:
    """The described bindings active on ``screen`` now, one per action, with their node."""
    seen: set[tuple[int, str]] = set()
    for namespace, binding, enabled, _tooltip in screen.active_bindings.values():
        if not binding.description or not enabled:
            continue
        if (id(namespace), binding.action) in seen:
            continue
        seen.add((id(namespace), binding.action))
        yield namespace, binding


class ScreenActionsProvider(Provider):
    """Offers the current screen's allowed actions, with their keys as help."""

    def _entries(self) -> list[tuple[str, str, Callable[[], Awaitable[bool]], str]]:
        entries: list[tuple[str, str, Callable[[], Awaitable[bool]], str]] = []
        for node, binding in allowed_bindings(self.screen):
            key = self.app.get_key_display(binding)
            help_text = binding.tooltip or f"key: {key}"
            if binding.tooltip:
                help_text += f"  (key: {key})"
            words = SEARCH_WORDS.get(binding.action, "")
            run = partial(self.app.run_action, binding.action, node)
            entries.append((binding.description, words, run, help_text))
        return entries

    async def discover(self) -> Hits:
        for title, _words, run, help_text in self._entries():
            yield DiscoveryHit(title, run, help=help_text)

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for title, words, run, help_text in self._entries():
            # A word of its own counts a little less than the command's name.
            score = max(matcher.match(title), 0.9 * matcher.match(words) if words else 0.0)
            if score > 0:
                yield Hit(score, matcher.highlight(title), run, help=help_text)
