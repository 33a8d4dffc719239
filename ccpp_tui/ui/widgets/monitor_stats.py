"""The Monitor panel's numbers: one short row each, so a 30-column panel never cuts one."""

from __future__ import annotations

from ccpp_tui.robot.coverage import CoverageState
from ccpp_tui.robot.feeder import VERSION, StreamStatus


def clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02}:{secs:02}" if hours else f"{minutes}:{secs:02}"


def fault_rows(malformed: int, stream: StreamStatus | None) -> list[tuple[str, str]]:
    """The malformed count; for a version-2 robot, its faults and its window instead."""
    if stream is None or stream.version != VERSION:
        return [("malformed", f"{malformed:,}")]
    faults = f"{stream.corrupt:,} corrupt, {stream.lost:,} lost"
    held = f"{stream.acked_end - stream.robot_step} moves held"
    return [
        ("faults", faults + (f", {malformed:,} malformed" if malformed else "")),
        ("window", held + (f", {stream.in_flight[0]} sent" if stream.in_flight else ", acked")),
    ]


def stats_rows(
    state: CoverageState, now: float, stream: StreamStatus | None
) -> list[tuple[str, str]]:
    """(name, value) rows of the run's progress at time ``now`` (the link's clock)."""
    since = state.since_last(now)
    robot = "-" if state.robot is None else f"{state.robot} heading {state.heading or '-'}"
    # Short rows, so that a 30-column side panel never cuts a number.
    rows = [
        ("robot", robot),
        (
            "reached",
            f"{state.reached:,} ({state.coverage:.1%})" + (" DONE" if state.done else ""),
        ),
        ("planned", f"{state.planned_count:,} cells"),
        ("covered", f"{state.covered:,} cells"),
        ("off plan", f"{state.off_plan_count:,} cells"),
        ("elapsed", clock(state.elapsed(now))),
        ("lines", f"{state.lines:,} ({state.line_rate(now):,.0f}/s)"),
        *fault_rows(state.malformed, stream),
        ("last line", "-" if since is None else f"{since:.1f} s ago"),
        ("obstacles", f"{len(state.obstacles)} found, {state.replans} replans"),
    ]
    if state.remaining is not None:
        rows.append(("rest", f"{len(state.remaining.xy) - 1:,} moves (e)"))
    if state.cut_off:
        rows.append(("cut off", f"{state.cut_off:,} cells"))
    return rows
