"""Messages: what the app's workers post back to the UI (``post_message`` is thread-safe),
and the Monitor panel's requests to its screen and news for whoever watches it.

Data goes down, requests come up: the panel never looks at its screen, it posts these."""

from __future__ import annotations

from dataclasses import dataclass

from textual.message import Message
from textual.widget import Widget

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.coverage import CoverageChange
from ccpp_tui.robot.link import LinkStatus
from ccpp_tui.ui.fleet_session import FleetSession
from ccpp_tui.ui.planning import PlanKey, PlanSession


@dataclass
class PlanReady(Message):
    """A plan finished computing in the planning thread."""

    session: PlanSession


@dataclass
class FleetReady(Message):
    """A fleet's plan finished computing in the planning thread."""

    session: FleetSession


@dataclass
class PlanFailed(Message):
    """Planning failed (say, the start is not a free cell); ``reason`` is shown to the user."""

    key: PlanKey
    reason: str


@dataclass
class MonitorUpdated(Message):
    """The Monitor panel applied and drew a batch of lines."""

    panel: Widget
    change: CoverageChange


@dataclass
class LinkChanged(Message):
    """The Monitor panel's link changed state (connected, retrying, ended, ...)."""

    panel: Widget
    status: LinkStatus


@dataclass
class RunWanted(Message):
    """The Monitor panel needs a map and a plan: answered with ``MonitorPanel.begin_run``."""


@dataclass
class KeepObstacles(Message):
    """The user kept the discovered obstacles: add ``cells`` to the edited map."""

    cells: list[Cell]


@dataclass
class ExportRest(Message):
    """The user asked to export the replanned rest of the path, over ``grid``."""

    plan: Plan
    grid: Grid


@dataclass
class MonitorNotice(Message):
    """Something for the status line from the Monitor panel (``error``: it went wrong)."""

    text: str
    error: bool = False
