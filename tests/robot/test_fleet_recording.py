"""A fleet's recording replays as the same run: every hold, hand-over, route and count again.

The run is the fleet's host and simulated streaming robots in process, on one
virtual clock (:class:`~tests.robot.helpers.FleetLoop`), its every call taken
through the recording's journal; the replay is the app's and the headless
monitor's (:class:`~ccpp_tui.robot.fleet_links.FleetLinks` over a
:class:`~ccpp_tui.robot.fleet_recording.FleetReplay`).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ccpp_tui.fleet import choose_starts, plan_fleet
from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.robot.fleet_links import FleetRequest
from ccpp_tui.robot.fleet_recording import read_header
from ccpp_tui.robot.fleet_run import FleetRun
from ccpp_tui.robot.recording import BadRecording
from tests.fleet.helpers import component
from tests.helpers import MAPS_DIR
from tests.robot.helpers import FleetLoop
from tests.strategies import grids

ROOM = MAPS_DIR / "room.txt"
HIDDEN = [(5, 3), (10, 6)]


def replayed(grid: Grid, path: Path) -> FleetRun:
    """The recording at ``path`` replayed as fast as it goes, as the monitor replays it."""
    links = FleetRequest(replay=str(path), replay_speed=1e9).open(grid, "", "")
    links.start()
    while links.running or not links.over:
        links.step()
        time.sleep(0.005)
    assert links.join() == []
    return links.fleet


def finished(loop: FleetLoop) -> bool:
    """The fleet is done and every robot still there has heard its DONE answered."""
    robots = enumerate(loop.robots, start=1)
    return loop.fleet.done and all(sim.finished for n, sim in robots if n not in loop.cut_off)


def recorded(
    grid: Grid, count: int, path: Path, cut_at: int | None = None, hidden: list[Cell] = HIDDEN
) -> FleetLoop:
    """A fleet of ``count`` recorded to ``path``; robot 2 cut off after ``cut_at`` steps."""
    start = grid.effective_start
    assert start is not None
    loop = FleetLoop(grid, plan_fleet(grid, choose_starts(grid, start, count)), hidden, path)
    steps = 0
    while not finished(loop):
        assert loop.t < 600, loop.fleet.summary()
        loop.step()
        steps += 1
        if steps == cut_at:
            loop.cut(2)
    loop.close()
    return loop


def test_a_recorded_run_with_a_hand_over_replays_to_the_same_summary(tmp_path: Path) -> None:
    grid = load_map(ROOM)
    path = tmp_path / "fleet.jsonl"
    loop = recorded(grid, 3, path, cut_at=150)
    summary = loop.fleet.summary()
    assert summary["hand_overs"] == 1 and summary["done"]
    again = replayed(grid, path)
    assert again.summary() == summary
    assert np.array_equal(again.covered_by, loop.fleet.covered_by)
    header = read_header(path)
    assert header.links == ("simulated robot 1", "simulated robot 2", "simulated robot 3")
    assert [robot["link"] for robot in summary["robots"]] == list(header.links)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grids(max_side=10), st.data())
def test_recorded_runs_on_random_maps_replay_to_the_same_summary(
    tmp_path_factory: pytest.TempPathFactory, grid: Grid, data: st.DataObject
) -> None:
    start = grid.effective_start
    assume(start is not None and len(component(grid, start)) >= 6)
    count = data.draw(st.integers(2, 3))
    cut_at = data.draw(st.none() | st.integers(1, 40))
    path = tmp_path_factory.mktemp("fleet") / "fleet.jsonl"
    loop = recorded(grid, count, path, cut_at, hidden=[])
    assert replayed(grid, path).summary() == loop.fleet.summary()


def test_a_recording_cut_short_or_on_another_map_is_refused(tmp_path: Path) -> None:
    grid = load_map(ROOM)
    path = tmp_path / "fleet.jsonl"
    recorded(grid, 2, path)
    lines = path.read_text().splitlines()
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join([lines[0], '{"t": 5, "r": 1, "poll": 1}', '{"t": 1, "check": true}']))
    with pytest.raises(BadRecording, match=r"bad.jsonl:3: found time 1 going back from 5"):
        FleetRequest(replay=str(bad)).open(grid, "", "")
    other = load_map(MAPS_DIR / "rectangle.txt")
    with pytest.raises(BadRecording, match="found a run on another map"):
        FleetRequest(replay=str(path)).open(other, "", "")
