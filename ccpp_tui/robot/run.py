"""One monitor run, for ``monitor --no-ui`` and the app's Monitor mode alike.

A :class:`MonitorRun` is what watching a robot over one map starts from: the
:class:`~ccpp_tui.robot.coverage.CoverageState` it fills in and the version-2
:class:`~ccpp_tui.robot.feeder.StreamFeeder` that hands a streaming robot its
path, made together (seconds on a 4096x4096 map, so the app makes it in a
background job, which can cancel it between the pieces); it opens links that
feed the run and applies their batches under one lock.

A :class:`LineInbox` carries the link's batches (and, for the headless
monitor, its statuses) from the link's thread to the thread that applies them.
It holds at most :data:`INBOX_LINES` lines: when it is full the link waits, so
a flood waits in the pipe or the port, not in memory, and every line is still
applied.  A batch no one can take (the link is closing, or there is no run) is
thrown away and counted in :attr:`LineInbox.dropped` instead of waiting.
"""

from __future__ import annotations

import contextlib
import queue
import threading
from collections import deque
from collections.abc import Callable, Iterator

from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import DEFAULT_PLANNER, Plan
from ccpp_tui.robot.coverage import CoverageChange, CoverageState
from ccpp_tui.robot.feeder import VERSION, StreamFeeder
from ccpp_tui.robot.link import LineDecoder, LinkStatus, RobotLink
from ccpp_tui.robot.protocol import FeedLine
from ccpp_tui.robot.recording import Recorder
from ccpp_tui.robot.sources import SourceSpec

#: lines waiting to be applied (some 12 MB); the link waits when there are more
INBOX_LINES = 50_000
#: how often a link waiting for room asks whether it may still wait (seconds)
ROOM_LOOK = 0.05

#: What an inbox carries: a batch of lines, or a status of the link.
InboxItem = list[FeedLine] | LinkStatus


class LineInbox:
    """Batches (and statuses) from the link's thread, holding at most ``limit`` lines.

    :meth:`put` waits while that many are waiting (a status counts as one
    line), and takes any one batch, however big, when the inbox is empty.
    ``arrived`` is called (on the putting thread) when something comes into an
    inbox nobody has looked at since: the app posts a message there.
    """

    def __init__(self, limit: int = INBOX_LINES, arrived: Callable[[], None] | None = None) -> None:
        self._limit = limit
        self._arrived = arrived
        self._items: deque[tuple[InboxItem, int]] = deque()
        self._lines = 0
        self._told = False
        self._changed = threading.Condition()
        #: lines thrown away: they came when no one could take them
        self.dropped = 0

    @property
    def waiting(self) -> bool:
        return bool(self._items)

    @property
    def waiting_lines(self) -> int:
        return self._lines

    @property
    def guard(self) -> threading.Condition:
        """The inbox's lock: held, nothing comes in or goes out (to decide on it atomically)."""
        return self._changed

    def put(self, item: InboxItem, may_wait: Callable[[], bool] = lambda: True) -> None:
        """Queue ``item``, waiting for room while ``may_wait()`` says so.

        When the inbox is full and ``may_wait()`` says no one will take them,
        the lines are counted in :attr:`dropped` instead.
        """
        size = len(item) if isinstance(item, list) else 1
        with self._changed:
            while self._items and self._lines + size > self._limit:
                if not may_wait():
                    self.dropped += size
                    return
                self._changed.wait(ROOM_LOOK)
            self._items.append((item, size))
            self._lines += size
            self._changed.notify_all()
            tell = self._arrived is not None and not self._told
            self._told = True
        if tell and self._arrived is not None:
            self._arrived()

    def get(self, timeout: float) -> InboxItem:
        """The oldest item; raises ``queue.Empty`` if none comes within ``timeout`` s."""
        with self._changed:
            if not self._items and not self._changed.wait_for(lambda: self._items, timeout):
                raise queue.Empty
            item, size = self._items.popleft()
            self._lines -= size
            self._told = bool(self._items)
            self._changed.notify_all()
        return item

    def take_all(self, when_empty: Callable[[], None] = lambda: None) -> list[InboxItem]:
        """Everything waiting, oldest first (nothing waits after), without waiting for more.

        With nothing waiting, ``when_empty()`` runs before the inbox lets go of its
        lock: a consumer that stops there cannot miss a batch that comes just then.
        """
        with self._changed:
            if not self._items:
                when_empty()
            items = [item for item, _ in self._items]
            self._items.clear()
            self._lines = 0
            self._told = False
            self._changed.notify_all()  # a link waiting for room goes on
        return items


class MonitorRun:
    """A robot's run over ``grid`` following ``plan``: its coverage state and its feeder.

    Make one with :meth:`prepare` (which a job can cancel); :meth:`link` opens
    a robot link that feeds it, and :meth:`apply` applies a batch under
    :attr:`lock`, which anyone else changing the state (keeping the found
    obstacles, say) holds too.
    """

    def __init__(self, state: CoverageState, feeder: StreamFeeder) -> None:
        self.state = state
        self.feeder = feeder
        self.lock = threading.Lock()

    @classmethod
    def prepare(
        cls,
        grid: Grid,
        plan: Plan,
        order: str,
        planner: str = DEFAULT_PLANNER,
        cancelled: Callable[[], bool] = lambda: False,
        settle: Callable[[], None] = lambda: None,
    ) -> MonitorRun | None:
        """A new run (seconds on a 4096x4096 map); ``None`` if ``cancelled()`` between pieces.

        ``settle()`` runs after each piece: the app keeps the long-lived
        results out of the garbage collector's full passes there.
        """
        state = CoverageState(grid, plan, order, planner)
        settle()
        if cancelled():
            return None
        feeder = StreamFeeder(grid, plan, order, planner=planner)
        settle()
        if cancelled():
            return None
        return cls(state, feeder)

    def link(
        self,
        spec: SourceSpec,
        deliver: Callable[[list[FeedLine]], None],
        on_status: Callable[[LinkStatus], None],
        *,
        decoder: LineDecoder | None = None,
        recorder: Recorder | None = None,
        retry_for: float | None = None,
    ) -> RobotLink:
        """A link to the robot at ``spec`` that feeds this run (version 2 from its thread)."""
        return RobotLink(
            spec,
            self.state.grid.size,
            deliver,
            on_status,
            decoder=decoder,
            recorder=recorder,
            retry_for=retry_for,
            session=self.feeder,
        )

    @contextlib.contextmanager
    def unless_applying(self) -> Iterator[bool]:
        """Whether no batch is being applied; if none, none starts until the block ends.

        For another thread that reads or changes the state: one that waited
        would hold up, say, the UI thread for a replan's seconds.
        """
        free = self.lock.acquire(blocking=False)
        try:
            yield free
        finally:
            if free:
                self.lock.release()

    def apply(self, lines: list[FeedLine]) -> CoverageChange:
        """Apply ``lines`` to the state (an ``OBS`` line replans: seconds on a big map)."""
        with self.lock:
            return self.state.apply(lines)

    def summary(self) -> dict[str, object]:
        """The run's JSON summary: the coverage state's, and version 2's counts if it streamed."""
        summary = self.state.summary()
        if self.feeder.status.version == VERSION:
            summary.update(self.feeder.status.summary())
        return summary
