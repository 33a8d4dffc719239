"""Big results are kept out of the garbage collector's full passes, and still freed when dropped."""

from __future__ import annotations

import gc
import weakref
from collections.abc import Iterator

import numpy as np
import pytest

from ccpp_tui.bench.suite import sparse_rectangles
from ccpp_tui.planner.registry import planner_names
from ccpp_tui.ui.monitor_run import prepare_run
from ccpp_tui.ui.planning import PlanSession


@pytest.fixture
def collector_off() -> Iterator[None]:
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


@pytest.mark.parametrize("name", planner_names())
def test_the_results_the_app_freezes_are_freed_by_reference_counting(
    name: str, collector_off: None
) -> None:
    # gc.freeze() leaves reference cycles uncollected: the big results must have none.
    grid = sparse_rectangles(40, 30, 0.05, 7)
    session = PlanSession(grid.copy(), (0, 0), "NESW", 1, planner_name=name)
    prepared = prepare_run(grid.copy(), session.plan, "NESW", name)
    assert prepared is not None
    run = prepared.run
    held = [session, session.planner, session.plan, prepared, run, run.state, run.feeder]
    refs = [weakref.ref(item) for item in [*held, prepared.planned]]
    del session, prepared, run, held
    assert [ref() for ref in refs] == [None] * len(refs)


def test_the_paper_planners_cells_are_never_walked_by_a_full_collection() -> None:
    # A 4096x4096 planner's lists held 16.8 million items each, which a full
    # collection walked (for a second or more) unless frozen.  The paper's
    # planner now keeps its cells, states and path in numpy arrays, which the
    # collector does not track at all.  (Here a small map stands for a big one.)
    session = PlanSession(sparse_rectangles(200, 150, 0.05, 7), (0, 0), "NESW", 1)
    planner = vars(session.planner)
    arrays = [name for name, value in planner.items() if isinstance(value, np.ndarray)]
    assert {"_cells", "_state", "_path", "_kinds", "_queue"} <= set(arrays)
    assert not any(gc.is_tracked(planner[name]) for name in arrays)
    assert not any(isinstance(value, list) and len(value) > 1000 for value in planner.values())


def test_small_maps_are_never_frozen() -> None:
    # Freezing keeps the cyclic garbage of the moment: not worth it for quick collections.
    before = gc.get_freeze_count()
    PlanSession(sparse_rectangles(100, 100, 0.05, 7), (0, 0), "NESW", 1)
    assert gc.get_freeze_count() == before
