"""What every mode of the map screen shares: the document, the mode, the status line, files.

:class:`ModeScreen` is the base of the mode mixins (``ui/edit_mode.py``,
``ui/plan_mode.py``) and of :class:`~ccpp_tui.ui.app.MapScreen`, which
combines them.  The mixins subclass it (and so ``Screen``), so Textual finds
their ``action_*`` methods and ``@on`` handlers on the combined screen.

The status line follows one rule in every mode: it shows the latest message
until the next one replaces it; switching mode replaces it with the new mode's
hint, and an action that ends clears its own prompt.  Failures also ring the
bell, and failures of files and background jobs (which may come back after the
user has moved on) are shown as a notification too.

Background jobs.  Anything that can take more than a few tens of
milliseconds on a big map (a jump to the end, a far jump, an export, planning
for the monitor) runs as a *job*: :meth:`ModeScreen.run_job` runs it in a
thread worker, which posts a :class:`JobDone` message with its result; after
half a second the status line shows that it is running, and ``escape``
cancels it.  One job at a time.  Workers never close the app: they are made
with ``exit_on_error=False`` and the one ``Worker.StateChanged`` handler here
shows a failure as a notification.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from textual import on
from textual.message import Message
from textual.reactive import reactive
from textual.screen import Screen
from textual.timer import Timer
from textual.worker import Worker, WorkerState

from ccpp_tui.errors import InputError
from ccpp_tui.maps.document import (
    CellsEdit,
    ChangedOnDisk,
    EditRefused,
    GridEdit,
    MapDocument,
)
from ccpp_tui.maps.grid import Grid
from ccpp_tui.planner import DEFAULT_ORDER, Plan, RobotModel
from ccpp_tui.planner.registry import DEFAULT_PLANNER
from ccpp_tui.ui.keys import Mode
from ccpp_tui.ui.long_lived import freeze_long_lived
from ccpp_tui.ui.navigation import MapNavigation
from ccpp_tui.ui.screens.confirm import ChangedOnDiskDialog, UnsavedChangesDialog
from ccpp_tui.ui.screens.save_as import PathDialog
from ccpp_tui.ui.widgets.map_view import MapView
from ccpp_tui.ui.widgets.status import StatusBar

Result = TypeVar("Result")

#: a job shows that it is running once it has run this long (seconds)
JOB_QUIET = 0.5
#: how often a running job's line on the status bar is brought up to date
JOB_TICK = 0.25

_job_ids = itertools.count(1)


@dataclass
class JobDone(Message):
    """A job's worker finished (or noticed it was cancelled) with ``result``."""

    job: int
    result: Any
    cancelled: bool


class PreferencesChanged(Message):
    """The user changed something the app remembers (zoom, speed, side panel)."""


@dataclass
class Job:
    """A running job: what the status line calls it, and what to do with its result."""

    id: int
    label: str
    done: Callable[[Any, bool], None]
    began: float = field(default_factory=time.monotonic)
    worker: Worker[None] | None = None
    #: set by escape; the work asks it.  (Textual's own cancel of a thread
    #: worker can drop the work before it starts, and then no result comes.)
    cancel: threading.Event = field(default_factory=threading.Event)
    #: the work shares nothing with the app: escape ends the job at once
    detached: bool = False


class ModeScreen(MapNavigation, Screen[None]):
    """The map screen's shared state and services; see the module docstring."""

    #: the mode; changing it refreshes the Footer (``bindings=True``), and
    #: ``MapScreen.watch_mode`` rearranges the screen
    mode: reactive[Mode] = reactive[Mode]("edit", bindings=True, init=False)

    def __init__(
        self, document: MapDocument, *, order: str = DEFAULT_ORDER, planner: str = DEFAULT_PLANNER
    ) -> None:
        super().__init__()
        self.document = document
        self.order = order
        #: the registry name of the planner Plan mode steps through
        self.planner_name = planner
        #: the running job, if any
        self.job: Job | None = None
        self._job_timer: Timer | None = None

    # -- hooks the modes provide -------------------------------------------

    def document_changed(self, edit: CellsEdit | GridEdit | None) -> None:
        """Call after changing :attr:`document`: redraws what shows the map's state."""
        raise NotImplementedError

    def ensure_plan(self) -> None:
        """Show the plan for the map as it is now (planning it anew if it is stale)."""
        raise NotImplementedError

    def cursor_details(self, x: int, y: int) -> list[str]:
        """What the status line says about the cursor's cell beyond free/obstacle/start."""
        return []

    # -- services ----------------------------------------------------------

    @property
    def view(self) -> MapView:
        return self.query_one("#map", MapView)

    @property
    def status_bar(self) -> StatusBar:
        return self.query_one("#status", StatusBar)

    def status(self, text: str, error: bool = False) -> None:
        self.status_bar.show_message(text, error)

    def refuse(self, text: str) -> None:
        self.status(text, error=True)
        self.app.bell()

    def fail(self, text: str, title: str) -> None:
        """A failure that may come back late: on the status line and as a notification."""
        self.refuse(text)
        self.app.notify(text, title=title, severity="error")

    def update_header(self) -> None:
        doc = self.document
        grid = doc.grid
        marker = " ●" if doc.dirty else ""
        new = " (new file)" if doc.path is not None and not doc.path.exists() else ""
        self.app.title = f"{doc.name}{marker}{new}"
        self.app.sub_title = f"{grid.width}×{grid.height} · {self.mode.capitalize()} mode"

    def show_cursor(self) -> None:
        if self.mode == "monitor":
            # The Monitor panel shows its own map and cursor.
            self.status_bar.show_cursor("")
            return
        x, y = self.view.cursor
        grid = self.document.grid
        if not grid.in_bounds(x, y):
            return
        parts = [f"x {x}, y {y}", "obstacle" if grid.blocked[y, x] else "free"]
        if grid.start == (x, y):
            parts.append("start")
        parts += self.cursor_details(x, y)
        self.status_bar.show_cursor("  ·  ".join(parts))

    # -- files -------------------------------------------------------------

    def action_save(self) -> None:
        if self.document.path is None:
            self.action_save_as()
        else:
            self.save_to(self.document.path)

    def action_save_as(self, then: Callable[[], object] | None = None) -> None:
        doc = self.document

        def chosen(path: Path | None) -> None:
            if path is not None:
                self.save_to(path, then)

        self.app.push_screen(
            PathDialog("Save map as", doc.save_suggestion, current=doc.path), chosen
        )

    def save_to(
        self,
        path: Path,
        then: Callable[[], object] | None = None,
        *,
        replace_changed: bool = False,
    ) -> None:
        """Save to ``path``, then ``then()``; a failure is a message and ``then`` is not run.

        When another program changed the file since it was opened, ask first:
        Replace saves over it (then ``then()``), Cancel saves nothing.
        """
        try:
            saved = self.document.save(path, replace_changed=replace_changed)
        except ChangedOnDisk:

            def answered(replace: bool | None) -> None:
                if replace:
                    self.save_to(path, then, replace_changed=True)
                else:
                    self.status(f"Not saved: {path.name} changed on disk; it is left as it is")

            self.app.push_screen(ChangedOnDiskDialog(path), answered)
            return
        except EditRefused as refused:
            self.refuse(f"Not saved: {refused}")
            return
        except OSError as error:
            reason = error.strerror or str(error)
            self.fail(f"Not saved: {reason} ({path}); the old file is unchanged", "Not saved")
            return
        except Exception as error:  # any failure (a refused FIFO...) is a message, never an exit
            reason = str(error) or type(error).__name__
            self.fail(f"Not saved: {reason}; the old file is unchanged", "Not saved")
            return
        self.update_header()
        self.status(f"Saved {saved}")
        if self.document.grid.frame is not None:
            self.app.notify(
                "Text and .map files keep no metric frame (origin, cell size): the map saved"
                " has cells only. Exports in metres from this session still use the frame.",
                title="Saved without the metric frame",
            )
        if then is not None:
            then()

    def confirm_unsaved(self, doing: str, proceed: Callable[[], object]) -> None:
        """Run ``proceed()`` now if nothing would be lost, else after asking save/discard/cancel."""
        if not self.document.dirty:
            proceed()
            return

        def answered(choice: str | None) -> None:
            if choice == "discard":
                proceed()
            elif choice == "save":
                if self.document.path is None:
                    self.action_save_as(then=proceed)
                else:
                    self.save_to(self.document.path, proceed)

        self.app.push_screen(UnsavedChangesDialog(self.document.name, doing), answered)

    # -- exports -----------------------------------------------------------

    def export_plan(self, plan: Plan, grid: Grid, *, title: str, name: str, note: str) -> None:
        """Ask for a file and write ``plan`` over ``grid`` there, in the format its name asks for.

        ``name`` is the suggested file's suffix after the map's name (``.csv``);
        ``.waypoints.csv``, ``.yaml``, ``.geojson``, ``.png`` and ``.h`` names
        write the other exports (:mod:`ccpp_tui.export.targets`).
        """
        from ccpp_tui.export.targets import PlanExport, format_for_name, write_export

        source = self.document.name

        def write(path: Path) -> str:
            fmt = format_for_name(path)
            said = write_export(fmt, PlanExport(plan, grid, RobotModel(), source=source), path)
            done = f"Exported {len(plan.xy) - 1:,} moves to {path} ({fmt.kind})"
            return done if said is None else f"{done}; {said}"

        self.export_to(title, name, note, write)

    def export_to(
        self,
        title: str,
        name: str,
        note: str,
        write: Callable[[Path], str],
        files: Callable[[Path], list[Path]] | None = None,
    ) -> None:
        """Ask for an export's file (suggested: the map's name and ``name``), then
        ``write(path)`` in a job, which says what it wrote on the status line.

        ``files(path)`` names the files the export writes, if not ``path``
        alone: each is checked, and replacing any of them asks first.
        """
        from ccpp_tui.export.targets import NAMES_NOTE, check_target, format_for_name

        doc = self.document
        base = doc.save_suggestion
        suggestion = Path(f"{base.stem}{name}") if base is not None else Path(f"plan{name}")
        if base is not None:
            suggestion = base.with_name(suggestion.name)

        keep = doc.source_files()

        def check(path: Path) -> None:
            """Refuse a name in the dialog, before it asks whether to replace the file."""
            format_for_name(path)  # ValueError: no export has the name
            for file in [path] if files is None else files(path):
                try:
                    check_target(str(file), file.name, keep)
                except InputError as error:
                    raise ValueError(f"found {error.found}, expected {error.expected}") from None

        def chosen(path: Path | None) -> None:
            if path is None:
                return

            def work(cancelled: Callable[[], bool]) -> str | Exception:
                # An atomic write: cancelling it only stops waiting for it.
                try:
                    check(path)
                    return write(path)
                except Exception as error:  # a refused target (a FIFO...): a message
                    return error

            def written(outcome: str | Exception, cancelled: bool) -> None:
                if isinstance(outcome, InputError):
                    found = f"found {outcome.found}, expected {outcome.expected}"
                    self.refuse(f"Not exported: {outcome.source}: {found}")
                elif isinstance(outcome, ValueError):
                    self.refuse(f"Not exported: {outcome}")
                elif isinstance(outcome, OSError):
                    reason = outcome.strerror or outcome
                    self.fail(f"Not exported: {reason} ({path})", "Not exported")
                elif isinstance(outcome, Exception):
                    reason = str(outcome) or type(outcome).__name__
                    self.fail(f"Not exported: {reason}", "Not exported")
                else:
                    self.status(outcome)

            self.run_job(f"Exporting to {path.name}", work, written)

        self.app.push_screen(
            PathDialog(
                title,
                suggestion,
                note=f"{note}\nby the name: {NAMES_NOTE}",
                placeholder=suggestion.name,
                check=check,
                writes=files,
            ),
            chosen,
        )

    # -- background jobs -----------------------------------------------------

    def run_job(
        self,
        label: str,
        work: Callable[[Callable[[], bool]], Result],
        done: Callable[[Result, bool], None],
        *,
        detached: bool = False,
    ) -> bool:
        """Run ``work(cancelled)`` in a thread; then ``done(result, cancelled)`` on the UI thread.

        ``work`` must not touch widgets; it asks ``cancelled()`` now and then
        and returns early when it says True.  Refused (False) while another
        job runs.

        ``detached``: the work reads only a snapshot and makes a new result,
        so escape need not wait for its next look at ``cancelled()``: the job
        ends at once with ``done(None, True)``, and the result the thread
        hands back later is dropped.
        """
        if self.job is not None:
            self.refuse(f"Busy: {self.job.label} (escape cancels it)")
            return False
        job = Job(next(_job_ids), label, done, detached=detached)

        def body() -> None:
            result = work(job.cancel.is_set)
            self.post_message(JobDone(job.id, result, job.cancel.is_set()))

        self.job = job
        job.worker = self.run_worker(
            body, name=label, group="job", thread=True, exit_on_error=False
        )
        if self._job_timer is None:
            self._job_timer = self.set_interval(JOB_TICK, self._show_job)
        self._job_timer.resume()
        self.refresh_bindings()
        return True

    def action_cancel_job(self) -> None:
        job = self.job
        if job is None:
            return
        job.cancel.set()
        if job.detached:
            self._end_job(job.id)  # its JobDone, when it comes, is for no job
            self.status(f"Cancelled: {job.label}")
            job.done(None, True)
            return
        self.status(f"Cancelling: {job.label}…")

    def _show_job(self) -> None:
        job = self.job
        if job is None:
            if self._job_timer is not None:
                self._job_timer.pause()
            return
        seconds = time.monotonic() - job.began
        if job.cancel.is_set():
            self.status(f"Cancelling: {job.label}… {seconds:.1f} s")
        elif seconds >= JOB_QUIET:
            self.status(f"{job.label}… {seconds:.1f} s (escape cancels)")

    def _end_job(self, job_id: int) -> Job | None:
        job = self.job
        if job is None or job.id != job_id:
            return None
        self.job = None
        self.refresh_bindings()
        return job

    @on(JobDone)
    def _job_done(self, message: JobDone) -> None:
        job = self._end_job(message.job)
        if job is not None:
            job.done(message.result, message.cancelled)
            # A trail or a run of millions of items, kept from now on.
            freeze_long_lived(self.document.grid.width * self.document.grid.height)

    @on(Worker.StateChanged)
    def _worker_changed(self, event: Worker.StateChanged) -> None:
        """The one place a failing worker of the screen is reported; the app lives on."""
        worker = event.worker
        if event.state is not WorkerState.ERROR:
            return
        if self.job is not None and self.job.worker is worker:
            self._end_job(self.job.id)
        self.fail(f"{worker.name or 'Background work'} failed: {worker.error}", "Failed")
