"""One monitor run and one line-bounded inbox, shared by ``monitor --no-ui`` and the app."""

from __future__ import annotations

import queue
import threading

import pytest

from ccpp_tui.commands import monitor as headless
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import Plan
from ccpp_tui.robot.link import LinkState, LinkStatus
from ccpp_tui.robot.protocol import FeedLine, parse_line
from ccpp_tui.robot.run import LineInbox, MonitorRun
from ccpp_tui.ui.modes import monitor as app_mode


def lines(*texts: str) -> list[FeedLine]:
    return [FeedLine(0.0, text, parse_line(text)) for text in texts]


def test_the_headless_monitor_and_the_app_share_the_run_and_the_inbox() -> None:
    assert headless.MonitorRun is MonitorRun and headless.LineInbox is LineInbox
    assert app_mode.MonitorRun is MonitorRun and app_mode.LineInbox is LineInbox


def test_a_full_inbox_holds_the_link_until_room_is_made() -> None:
    inbox = LineInbox(limit=5)
    inbox.put(lines("POS,0,0", "POS,1,0", "POS,2,0", "POS,3,0"))
    put_done = threading.Event()

    def link_thread() -> None:
        inbox.put(lines("POS,4,0", "POS,5,0"))  # 6 > 5: waits for room
        put_done.set()

    thread = threading.Thread(target=link_thread)
    thread.start()
    assert not put_done.wait(0.3)
    assert inbox.waiting_lines == 4
    assert len(inbox.take_all()) == 1
    assert put_done.wait(10)
    thread.join()
    assert inbox.waiting_lines == 2


def test_an_empty_inbox_takes_any_one_batch_and_a_status_counts_as_a_line() -> None:
    inbox = LineInbox(limit=2)
    inbox.put(lines(*["POS,0,0"] * 10))  # bigger than the limit, but nothing waits
    assert inbox.waiting_lines == 10
    assert isinstance(inbox.get(timeout=1), list)
    status = LinkStatus(LinkState.ENDED, "ended")
    inbox.put(status)
    assert inbox.waiting_lines == 1 and inbox.get(timeout=1) is status
    with pytest.raises(queue.Empty):
        inbox.get(timeout=0.01)


def test_lines_nobody_can_take_are_dropped_and_counted() -> None:
    inbox = LineInbox(limit=3)
    inbox.put(lines("POS,0,0", "POS,1,0", "POS,2,0"))
    inbox.put(lines("POS,3,0", "POS,4,0"), may_wait=lambda: False)
    assert inbox.dropped == 2 and inbox.waiting_lines == 3


def test_arrivals_are_told_once_until_the_inbox_is_looked_at() -> None:
    told: list[int] = []
    inbox = LineInbox(arrived=lambda: told.append(1))
    inbox.put(lines("POS,0,0"))
    inbox.put(lines("POS,1,0"))
    assert len(told) == 1
    emptied: list[bool] = []
    assert len(inbox.take_all(when_empty=lambda: emptied.append(True))) == 2
    assert emptied == []
    assert inbox.take_all(when_empty=lambda: emptied.append(True)) == []
    assert emptied == [True]
    inbox.put(lines("POS,2,0"))
    assert len(told) == 2


def test_a_run_applies_lines_and_sums_them_up(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    run = MonitorRun.prepare(grid, plan, plan.order)
    assert run is not None
    x, y = plan.start
    change = run.apply(lines("READY", f"POS,{x},{y}"))
    assert (x, y) in change.cells
    summary = run.summary()
    assert summary["lines"] == 2 and "protocol" not in summary


def test_a_cancelled_run_is_not_made(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    settled: list[int] = []
    made = MonitorRun.prepare(
        grid, plan, plan.order, cancelled=lambda: True, settle=lambda: settled.append(1)
    )
    assert made is None and settled == [1]
