"""The Monitor panel's model: what the robot is doing, and its numbers in short rows.

One short row a number, so a 30-column panel never cuts one.

The rows a user watches come first (the robot's state, covered, obstacles,
replans, off plan, and the plan checked against), so that at 80x24, where
the panel shows a dozen rows, none of them is below its fold.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable

from rich.text import Text as RichText

from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.feeder import VERSION, StreamStatus
from ccpp_tui.robot.link import LinkState
from ccpp_tui.robot.protocol import Control, Done, FeedLine, Obstacle, Position, Text

#: what the status line says once a command is sent
SENT = {
    "PAUSE": "PAUSE sent: the robot holds where it is",
    "RESUME": "RESUME sent: the robot goes on",
    "STOP": "STOP sent: the robot ends its run",
}

#: the status line's hint in Monitor mode: with no link, once disconnected (while
#: connected it says the robot's state: :meth:`MonitorPanel.hint`)
HINT = "Monitor mode: c connects to the robot, ? lists every key"
DISCONNECTED_HINT = "Monitor mode: disconnected; r reconnects, c connects to another port"

#: the link label before anything is connected
NOT_CONNECTED = "not connected: press c to connect"
#: at least this many reported cells before "most are off plan" is said
OFF_PLAN_MIN = 10


class Activity(enum.Enum):
    """What the robot is doing, as its lines and the commands sent to it tell."""

    WAITING = "waiting"  # nothing reported yet
    RUNNING = "running"
    PAUSED = "paused"
    STOPPING = "stopping"  # STOP sent, STOPPED not yet come
    STOPPED = "stopped"
    DONE = "done"

    @property
    def over(self) -> bool:
        return self in (Activity.STOPPED, Activity.DONE)

    def allows(self, command: str) -> bool:
        """Whether sending ``command`` (PAUSE, RESUME, STOP) means anything now."""
        if self.over:
            return False
        if command == "RESUME":
            return self is Activity.PAUSED
        if command == "PAUSE":
            return self in (Activity.WAITING, Activity.RUNNING)
        return self is not Activity.STOPPING

    def keys(self) -> str:
        """What the command keys do now, for the status line."""
        if self.over:
            return "n starts a new run"
        keys = [
            text
            for command, text in (
                ("PAUSE", "p pauses"),
                ("RESUME", "g resumes"),
                ("STOP", "S stops"),
            )
            if self.allows(command)
        ]
        return ", ".join(keys) or "waiting for the robot's STOPPED"

    def sent(self, command: str) -> Activity:
        """The state once ``command`` is sent."""
        return {"PAUSE": Activity.PAUSED, "RESUME": Activity.RUNNING, "STOP": Activity.STOPPING}[
            command
        ]

    def after(self, lines: Iterable[FeedLine]) -> Activity:
        """The state once the robot's ``lines`` came (a paused robot's late POS keeps it paused)."""
        activity = self
        for item in lines:
            event = item.event
            if isinstance(event, Done):
                activity = Activity.DONE
            elif isinstance(event, Control) and event.kind in ("PAUSED", "RESUMED", "STOPPED"):
                activity = {
                    "PAUSED": Activity.PAUSED,
                    "RESUMED": Activity.RUNNING,
                    "STOPPED": Activity.STOPPED,
                }[event.kind]
            elif isinstance(event, Text) and item.line.strip().upper() == "STOPPED":
                activity = Activity.STOPPED  # a version-1 robot's answer to STOP
            elif isinstance(event, Position | Obstacle) and activity is Activity.WAITING:
                activity = Activity.RUNNING
        return activity


def mostly_off_plan(state: CoverageState) -> bool:
    """Most of the cells the robot reported are off the plan checked against."""
    return state.covered >= OFF_PLAN_MIN and state.off_plan_count * 2 > state.covered


def plan_checked(state: CoverageState) -> str:
    """The planner, order and start the reports are checked against."""
    return f"{state.planner} {state.order} from {state.plan.start}"


def clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02}:{secs:02}" if hours else f"{minutes}:{secs:02}"


def fault_rows(malformed: int, stream: StreamStatus | None) -> list[tuple[str, str]]:
    """The malformed count; for a version-2 robot, its faults and its window instead."""
    if stream is None or stream.version != VERSION:
        return [("malformed", f"{malformed:,}")]
    faults = f"{stream.corrupt:,} corrupt, {stream.lost:,} lost"
    if stream.duplicates:
        faults += f", {stream.duplicates:,} twice"
    if stream.sensor_faults:
        faults += f", {stream.sensor_faults:,} sensor"
    held = f"{stream.acked_end - stream.robot_step} moves held"
    return [
        ("faults", faults + (f", {malformed:,} malformed" if malformed else "")),
        ("window", held + (f", {stream.in_flight[0]} sent" if stream.in_flight else ", acked")),
    ]


def stats_rows(
    state: CoverageState, now: float, stream: StreamStatus | None, activity: Activity
) -> list[tuple[str, str]]:
    """(name, value) rows of the run's progress at time ``now`` (the link's clock)."""
    since = state.since_last(now)
    robot = "-" if state.robot is None else f"{state.robot}, {state.heading or '-'}"
    found = len(state.obstacles)
    # Short rows, so that a 30-column side panel never cuts a number.
    rows = [
        ("state", activity.value),
        ("covered", f"{state.covered:,} cells"),
        ("obstacles", f"{found:,} found"),
    ]
    if found:
        rows.append(("", "k keeps, x drops"))
    rows.append(("replans", f"{state.replans:,}"))
    if state.remaining is not None:
        rows += [("rest", f"{len(state.remaining.xy) - 1:,} moves"), ("", "e exports them")]
    rows += [
        (
            "off plan",
            f"{state.off_plan_count:,} cells" + (": most!" if mostly_off_plan(state) else ""),
        ),
        ("plan", f"{state.planner} {state.order}"),
        ("from", f"{state.plan.start}"),
        (
            "reached",
            f"{state.reached:,} ({state.coverage:.1%})" + (" DONE" if state.done else ""),
        ),
        ("planned", f"{state.planned_count:,} cells"),
        ("robot", robot),
        ("elapsed", clock(state.elapsed(now))),
        ("lines", f"{state.lines:,} ({state.line_rate(now):,.0f}/s)"),
        *fault_rows(state.malformed, stream),
        ("last line", "-" if since is None else f"{since:.1f} s ago"),
    ]
    if state.cut_off:
        rows.append(("cut off", f"{state.cut_off:,} cells"))
    return rows


def rows_text(rows: Iterable[tuple[str, str]]) -> RichText:
    """The rows as the panel shows them: the names dim in a column, the values beside them."""
    text = RichText()
    for name, value in rows:
        text.append(f"{name:<10}", style="dim")
        text.append(f"{value}\n")
    return text


def mode_hint(link: LinkState | None, activity: Activity) -> str:
    """What the status line says in Monitor mode: what the keys do in the link's state."""
    if link is LinkState.CONNECTED:
        return f"Monitor mode: connected, robot {activity.value}; {activity.keys()}, d disconnects"
    if link is LinkState.DISCONNECTED:
        return DISCONNECTED_HINT
    return HINT
