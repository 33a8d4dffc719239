"""The numba set-up every compiled planner loop shares: the cache and the first compile.

The planners' hot loops are numba kernels (``@kernel``: ``njit(cache=True,
nogil=True)``), each in a ``*_kernel`` module beside the planner it serves.
``cache=True`` keeps the machine code between runs; numba would put it in a
``__pycache__`` beside the source, which is read-only in many installs, so
the cache lives in the user's cache folder instead (platformdirs:
``~/.cache/ccpp-tui/kernels`` on Linux), unless ``NUMBA_CACHE_DIR`` is set.

``nogil=True`` lets a planner run in a thread (the app's background
planning) while the UI thread goes on.

A kernel compiles on its first call in a process whose cache does not hold
it yet.  The functions below see the kernels of the modules imported so far:
import the planners first (``ccpp_tui.planner``, whose registry imports every
one), and the plan CSV's and the app trail's modules where they are used.
:func:`compile_all` compiles every kernel up front on tiny maps when the
cache lacks one, and tells its caller first, so the CLI can say so and the
app can do it in a background worker.  numba compiles on one core: the
kernels that take longest and share least with the rest (the drive planner's
improvement pass, :func:`warm_up_apart`) compile in a second process at the
same time, which on two cores takes the first compile from some 50 s to 22 s.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import platformdirs

#: where compiled kernels are kept, unless NUMBA_CACHE_DIR says otherwise
CACHE_DIR = Path(os.environ.get("NUMBA_CACHE_DIR") or platformdirs.user_cache_dir("ccpp-tui"))
if "NUMBA_CACHE_DIR" not in os.environ:
    CACHE_DIR = CACHE_DIR / "kernels"
    # numba reads this when it is first imported.
    os.environ["NUMBA_CACHE_DIR"] = str(CACHE_DIR)

import numba  # noqa: E402  (after NUMBA_CACHE_DIR is set)
from numba.core import types  # noqa: E402
from numba.core.registry import CPUDispatcher  # noqa: E402

# Another library may have imported numba first; its caches are made per
# kernel, at decoration, from this setting.
numba.config.CACHE_DIR = str(CACHE_DIR)  # type: ignore[attr-defined]

#: what a first compile of every kernel takes on a 2-core machine (see docs/benchmarks.md)
COMPILE_SECONDS_ESTIMATE = 20

Kernel = TypeVar("Kernel", bound=Callable[..., Any])

_KERNELS: list[Any] = []
_WARM_UPS: list[Callable[[], object]] = []
_APART_WARM_UPS: list[Callable[[], object]] = []


def kernel(function: Kernel) -> Kernel:
    """Compile ``function`` with numba in nopython mode, cached on disk, releasing the GIL.

    For a kernel called from Python; :func:`needs_compiling` checks its cache.
    """
    compiled = inner_kernel(function)
    _KERNELS.append(compiled)
    return compiled


def inner_kernel(function: Kernel) -> Kernel:
    """:func:`kernel` for a function only other kernels call.

    Its machine code is part of theirs (numba caches it inside each caller),
    so its own cache is not needed to load them.
    """
    compiled = _TypedByType(
        py_func=function, locals={}, targetoptions={"nopython": True, "nogil": True}
    )
    compiled.enable_caching()
    return cast(Kernel, compiled)


class _TypedByType(CPUDispatcher):
    """numba's dispatcher (what ``njit`` makes), but a call from another kernel is typed by its
    arguments' types alone.

    numba types a constant argument in a call between kernels by its value
    (``push(path, 1, cell)`` passes ``Literal[int](1)``) and compiles the
    callee, and every kernel it calls, once more for each such value: 11
    kernels, the improvement pass's largest among them, compiled two or three
    times, some 6 s of a 56 s first compile.  Typed as plain ``int64`` or
    ``bool``, every call site shares one compile.
    """

    def get_call_template(self, args: Any, kws: Any) -> Any:
        plain = types.unliteral
        return super().get_call_template(
            tuple(plain(arg) for arg in args),  # type: ignore[no-untyped-call]
            {name: plain(arg) for name, arg in kws.items()},  # type: ignore[no-untyped-call]
        )


def warm_up(run: Callable[[], object]) -> Callable[[], object]:
    """Register ``run`` (a tiny plan) as a way to compile a planner's kernels."""
    _WARM_UPS.append(run)
    return run


def needs_compiling() -> bool:
    """Whether some kernel has no usable compiled code in the cache yet.

    Reads the cache index of each kernel called from Python (numba keeps no
    public way to ask): an index that is missing, of another numba version
    or for another source reads as empty.  Every such kernel must run in a
    :func:`warm_up`, or it would be reported missing on every run.
    """
    for compiled in _KERNELS:
        if compiled.signatures:
            continue
        cache = getattr(compiled, "_cache", None)
        index_file = getattr(cache, "_cache_file", None)
        if index_file is None or not index_file._load_index():
            return True
    return False


def warm_up_apart(run: Callable[[], object]) -> Callable[[], object]:
    """:func:`warm_up` for a plan whose kernels compile in a process of their own.

    For kernels that take long to compile and call few of the others'
    kernels: :func:`compile_all` runs ``run`` in a second process while this
    one compiles the rest, then here, where it loads what that process cached.
    """
    _APART_WARM_UPS.append(run)
    return run


def compile_all(announce: Callable[[int], None] | None = None) -> bool:
    """Compile every kernel that the cache cannot serve; returns whether that was needed.

    ``announce`` is called with :data:`COMPILE_SECONDS_ESTIMATE` first.  With
    a warm cache nothing is loaded here: each kernel loads on its first call,
    so a run pays only for the kernels it uses.
    """
    if not needs_compiling():
        return False
    if announce is not None:
        announce(COMPILE_SECONDS_ESTIMATE)
    apart = _start_apart_warm_ups()
    for run in _WARM_UPS:
        run()
    if apart is not None:
        apart.wait()
    # Loads what the other process cached; compiles here if it failed.
    run_apart_warm_ups()
    return True


def run_apart_warm_ups() -> None:
    """Run every :func:`warm_up_apart` plan (in the second process of :func:`compile_all`)."""
    for run in _APART_WARM_UPS:
        run()


#: what the second process of compile_all() runs
_APART_SCRIPT = (
    "import ccpp_tui.planner; from ccpp_tui.planner.kernels import run_apart_warm_ups; "
    "run_apart_warm_ups()"
)


def _start_apart_warm_ups() -> subprocess.Popen[bytes] | None:
    """The second process of :func:`compile_all`, when there is a second core for it."""
    if not _APART_WARM_UPS or (os.cpu_count() or 1) < 2:
        return None
    try:
        # Silent: in the app its output would land on the screen.  It shares
        # this process's cache folder through NUMBA_CACHE_DIR (set above).
        return subprocess.Popen(
            [sys.executable, "-c", _APART_SCRIPT],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    except OSError:
        return None


def entry_point(compiled: Kernel, *args: object) -> Kernel:
    """The machine code of kernel ``compiled`` for the types of ``args``, loaded or compiled.

    Calling it skips numba's dispatch, which works out the types of every
    argument on each call (about 1.8 µs for ten arrays against 0.8 µs):
    for kernels called once a move, such as the app's stepping.  It still
    checks each argument as it unboxes it, and rejects an array of another
    type; the caller must pass arguments of the same types as ``args``.
    """
    signature = tuple(numba.typeof(arg) for arg in args)  # type: ignore[no-untyped-call]
    return cast(Kernel, compiled.compile(signature))  # type: ignore[attr-defined]


def compile_stats() -> dict[str, tuple[int, int]]:
    """Per kernel, the cache hits and misses numba counted in this process."""
    return {
        compiled.py_func.__module__ + "." + compiled.__name__: (
            sum(compiled.stats.cache_hits.values()),
            sum(compiled.stats.cache_misses.values()),
        )
        for compiled in _KERNELS
    }
