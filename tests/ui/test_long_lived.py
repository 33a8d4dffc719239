"""Big results are kept out of the garbage collector's full passes, and still freed when dropped."""

from __future__ import annotations

import gc
import weakref
from collections.abc import Iterator

import pytest

from ccpp_tui.bench.suite import sparse_rectangles
from ccpp_tui.planner.registry import planner_names
from ccpp_tui.ui import long_lived
from ccpp_tui.ui.monitor_run import prepare_run
from ccpp_tui.ui.planning import PlanSession
from tests.ui.helpers import SIZE, app_on, enter_plan_mode, screen_of, until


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


async def test_the_planners_lists_are_out_of_full_collections(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A 4096x4096 planner's lists hold 16.8 million items each: a full
    # collection that walks them stalls the app for a second or more.  (Here a
    # small map stands for a big one.)
    monkeypatch.setattr(long_lived, "FREEZE_FROM_CELLS", 1000)
    async with app_on(sparse_rectangles(200, 150, 0.05, 7)).run_test(size=SIZE) as pilot:
        await enter_plan_mode(pilot)
        session = screen_of(pilot).session
        assert session is not None

        def big_lists_collected() -> list[str]:
            planner = vars(session.planner)
            big = {k: v for k, v in planner.items() if isinstance(v, list) and len(v) > 1000}
            assert big, "the planner keeps lists (the test looks for them)"
            collected = {id(item) for item in gc.get_objects()}  # frozen ones are not listed
            return [name for name, item in big.items() if id(item) in collected]

        assert big_lists_collected() == []
        screen_of(pilot).action_end()
        await until(pilot, lambda: screen_of(pilot).job is None)
        await pilot.press("home")  # the planner makes its lists anew
        assert session.step == 0 and big_lists_collected() == []


def test_small_maps_are_never_frozen() -> None:
    # Freezing keeps the cyclic garbage of the moment: not worth it for quick collections.
    before = gc.get_freeze_count()
    PlanSession(sparse_rectangles(100, 100, 0.05, 7), (0, 0), "NESW", 1)
    assert gc.get_freeze_count() == before
