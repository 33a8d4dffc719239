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
one).  :func:`compile_all` compiles every kernel up front on tiny maps
when the cache lacks one, and tells its caller first, so the CLI can say so
and the app can do it in a background worker.
"""

from __future__ import annotations

import os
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

# Another library may have imported numba first; its caches are made per
# kernel, at decoration, from this setting.
numba.config.CACHE_DIR = str(CACHE_DIR)  # type: ignore[attr-defined]

#: what a first compile of every kernel takes on a 2-core machine (see docs/benchmarks.md)
COMPILE_SECONDS_ESTIMATE = 25

Kernel = TypeVar("Kernel", bound=Callable[..., Any])

_KERNELS: list[Any] = []
_WARM_UPS: list[Callable[[], object]] = []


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
    return cast(Kernel, numba.njit(cache=True, nogil=True)(function))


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
    for run in _WARM_UPS:
        run()
    return True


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
