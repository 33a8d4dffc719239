"""Messages the app's workers post back to the UI (``post_message`` is thread-safe)."""

from __future__ import annotations

from dataclasses import dataclass

from textual.message import Message

from ccpp_tui.ui.planning import PlanKey, PlanSession


@dataclass
class PlanReady(Message):
    """A plan finished computing in the planning thread."""

    session: PlanSession


@dataclass
class PlanFailed(Message):
    """Planning failed (say, the start is not a free cell); ``reason`` is shown to the user."""

    key: PlanKey
    reason: str
