"""The fleet's clock: waits where paths meet, deadlocks named, turns counted as the metrics do."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.fleet import Clock, Deadlock, plan_waits
from ccpp_tui.fleet.schedule import quarter_turns
from ccpp_tui.planner import RobotModel, count_turns


def path(*cells: tuple[int, int]) -> np.ndarray:
    return np.array(cells, dtype=np.intp)


def test_the_later_robot_waits_where_paths_cross() -> None:
    robot = RobotModel(cell_size=1.0, speed=1.0, turn_seconds=0.0)
    # Robot 1 drives east along y=2; robot 2 north along x=2, crossing (2, 2).
    east = path((0, 2), (1, 2), (2, 2), (3, 2), (4, 2))
    north = path((2, 0), (2, 1), (2, 2), (2, 3), (2, 4))
    waits = plan_waits([east, north], robot)
    clock = Clock.of(robot)
    # Robot 1 holds (2, 2) from 1 s (moving on) to 3 s (moved off): robot 2, due to move on
    # at 1 s too, is the later one by number and waits 2 s on (2, 1).
    assert waits[0] == {}
    assert waits[1] == {1: 2 * clock.per_second}


def test_no_swap_in_one_move() -> None:
    robot = RobotModel(cell_size=1.0, speed=1.0, turn_seconds=0.0)
    # Head-on in a corridor: waiting cannot help, one of them must keep off the other's cells.
    with pytest.raises(Deadlock):
        plan_waits([path((0, 0), (1, 0), (2, 0)), path((2, 0), (1, 0), (0, 0))], robot)


def test_a_robot_parked_on_another_s_way_is_a_deadlock() -> None:
    robot = RobotModel()
    with pytest.raises(Deadlock) as caught:
        plan_waits([path((0, 0), (1, 0)), path((3, 0), (2, 0), (1, 0), (1, 1))], robot)
    assert caught.value.cell == (1, 0)
    assert {caught.value.waiting, caught.value.holding} == {0, 1}


def test_disjoint_paths_never_wait() -> None:
    robot = RobotModel()
    waits = plan_waits([path((0, 0), (0, 1)), path((5, 5), (5, 6), (6, 6))], robot)
    assert waits == [{}, {}]


def test_the_clock_is_exact() -> None:
    clock = Clock.of(RobotModel(cell_size=0.25, speed=0.2, turn_seconds=1.0))
    assert Fraction(clock.move, clock.per_second) == Fraction(0.25) / Fraction(0.2)
    assert Fraction(clock.turn, clock.per_second) == 1
    assert clock.seconds(clock.move) == Fraction(0.25) / Fraction(0.2)


@given(st.lists(st.sampled_from([(0, 1), (1, 0), (0, -1), (-1, 0)]), max_size=40))
def test_quarter_turns_add_up_to_count_turns(steps: list[tuple[int, int]]) -> None:
    xy = np.cumsum(np.array([(0, 0), *steps], dtype=np.intp).reshape(-1, 2), axis=0)
    turns = quarter_turns(xy)
    assert int(turns.sum()) == count_turns(xy)
    assert turns[0] == 0 and turns[-1] == 0
