"""Big, long-lived results kept out of the cyclic garbage collector's full passes.

A planner on a 4096x4096 map holds Python lists of some 16.8 million items
(its flat map and its initial costs; its path grows to 16.5 million): the
hot loop reads and writes list items, which numpy arrays would make several
times slower.  A full collection of the cyclic garbage collector walks
every item of every list it tracks, which on such a map takes 0.3 s to over
1.5 s while holding the interpreter, and the keys pressed meanwhile make
enough short-lived objects to start one every few seconds: the screen froze
for a second at a time while End ran (``python benchmarks/app_latency_bench.py``).

:func:`freeze_long_lived` moves every object alive now into the collector's
permanent generation (``gc.freeze()``, which costs nothing however many
objects there are), so that later collections skip them.  The app calls it
once such results exist on a big map: a planner just made or reset, a job's
result arrived, a run set up or replanned.  Frozen objects are still freed
by reference counting when the app lets go of them, and the planners,
sessions, plans, trails and Monitor runs hold no reference cycles
(``tests/ui/test_long_lived.py``), so none of them is kept alive by being
frozen.  What freezing does keep is the cyclic garbage not yet collected
at that moment (a few thousand of the UI's objects): so maps under
:data:`FREEZE_FROM_CELLS` cells, whose collections are quick anyway, are
never frozen, and on a big map that is a few hundred kilobytes beside the
hundreds of megabytes each of those results takes.
"""

from __future__ import annotations

import gc

#: maps of fewer cells are never frozen: a full collection of their lists takes a few ms
FREEZE_FROM_CELLS = 1_000_000


def freeze_long_lived(cells: int) -> None:
    """Leave every object alive now out of future full collections, on a map of ``cells``."""
    if cells >= FREEZE_FROM_CELLS:
        gc.freeze()
