"""Protocol version 2: the checked-line codec, and the host's feeder driving a simulated robot."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.maps.load import load_map
from ccpp_tui.planner import Plan
from ccpp_tui.planner.ccost import plan_coverage
from ccpp_tui.robot.checked import checksum, frame, unframe
from ccpp_tui.robot.feeder import STEP_OF, Phase, StreamFeeder, headings
from ccpp_tui.robot.protocol import (
    Control,
    Corrupt,
    Done,
    LineBuffer,
    Position,
    Ready,
    Rerouted,
    Text,
)
from ccpp_tui.robot.sim.streaming import BitNoise, StreamRobot
from tests.helpers import MAPS_DIR
from tests.robot.helpers import ClosedLoop, reachable
from tests.strategies import grids_with_start

#: Figure 11's 5x5 map and plan, for the property tests (loaded once: they do not change it).
FIG11 = load_map(MAPS_DIR / "paper-fig11.txt")
FIG11_PLAN = plan_coverage(FIG11)

#: Printable ASCII but the framing's own $ and *: what a body may hold.
BODY = st.text(
    alphabet=st.characters(min_codepoint=0x20, max_codepoint=0x7E, exclude_characters="$*"),
    max_size=80,
)


def crc8_bitwise(data: bytes) -> int:
    """CRC-8, polynomial 0x07, as the streaming sketch computes it, bit by bit."""
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


# -- the codec -----------------------------------------------------------------------


def test_the_check_is_crc8_with_its_catalogued_check_value() -> None:
    # CRC-8 (poly 0x07, init 0, no reflection, no final XOR): "123456789" -> 0xF4.
    assert checksum("123456789") == 0xF4
    assert frame("123456789") == "$123456789*F4"


@pytest.mark.parametrize("body", ["POS,12,7", "READY,0,2,256", "MOVES,3,1,24,0,NNEESSWW", ""])
def test_frames_check_with_the_sketchs_bitwise_crc(body: str) -> None:
    line = frame(body)
    assert line == f"${body}*{crc8_bitwise(body.encode()):02X}"
    assert unframe(line) == body
    assert unframe(line + "\r") == body


@pytest.mark.parametrize(
    "line",
    [
        "POS,12,7",  # not framed
        "$POS,12,7",  # no check
        "$POS,12,7*",
        "$POS,12,7*3",
        "$POS,12,7*ZZ",
        " $POS,12,7*" + f"{checksum('POS,12,7'):02X}",  # junk before the frame
        "$POS,$12,7*00",
        "$POS,12,8*" + f"{checksum('POS,12,7'):02X}",  # one digit changed
    ],
)
def test_lines_that_fail_the_check_do_not_decode(line: str) -> None:
    assert unframe(line) is None


@given(body=BODY)
def test_check_digits_are_upper_case_only(body: str) -> None:
    # A flipped bit 5 turns 'B' into 'b': the same value, so lower case must not pass.
    digits = f"{checksum(body):02X}"
    if digits.lower() != digits:
        assert unframe(f"${body}*{digits.lower()}") is None


def test_a_frame_rejects_its_own_delimiters() -> None:
    with pytest.raises(ValueError):
        frame("POS*1")
    with pytest.raises(ValueError):
        frame("caf\u00e9")


@given(body=BODY, wrong=st.integers(0, 255))
def test_a_line_whose_check_fails_never_decodes(body: str, wrong: int) -> None:
    if wrong == checksum(body):
        wrong ^= 0x5A
    assert unframe(f"${body}*{wrong:02X}") is None


@given(body=BODY, flips=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 7)), min_size=1))
def test_an_odd_number_of_bit_flips_in_the_body_never_decodes(
    body: str, flips: list[tuple[int, int]]
) -> None:
    if not body:
        return
    if len(flips) % 2 == 0:
        flips = flips[:-1]
    data = bytearray(body.encode())
    for index, bit in flips:
        data[index % len(data)] ^= 1 << bit
    changed = bytes(data) != body.encode()
    line = "$" + data.decode("latin-1") + f"*{checksum(body):02X}"
    if changed:
        assert unframe(line) is None


@given(
    data=st.binary(max_size=400),
    cuts=st.lists(st.integers(0, 400), max_size=12),
)
def test_arbitrary_bytes_in_any_chunking_never_crash_the_codec_or_the_feeder(
    data: bytes, cuts: list[int]
) -> None:
    grid, plan = FIG11, FIG11_PLAN
    bounds = sorted({0, len(data), *(min(cut, len(data)) for cut in cuts)})
    chunked = [data[a:b] for a, b in pairwise(bounds)]
    whole = LineBuffer().feed(data + b"\n")
    buffer = LineBuffer()
    lines = [line for chunk in [*chunked, b"\n"] for line in buffer.feed(chunk)]
    assert lines == whole
    feeder = StreamFeeder(grid, plan, plan.order)
    for text, _cut in lines:
        body = unframe(text)
        assert body is None or frame(body) == text.removesuffix("\r")
        for _logged, event in feeder.receive(text, 0.0):
            assert not isinstance(event, Position) or body is not None
        feeder.poll(1.0)
    feeder.outgoing()


@given(
    lines=st.lists(
        st.one_of(
            BODY.map(frame),
            st.sampled_from(["POS", "ACK", "HERE", "OBS", "WAIT", "DONE", "READY"]).flatmap(
                lambda kind: st.lists(st.integers(0, 2**33), max_size=7).map(
                    lambda numbers: frame(",".join([kind, *map(str, numbers)]))
                )
            ),
        ),
        max_size=30,
    )
)
def test_checked_lines_with_any_fields_never_crash_the_feeder(lines: list[str]) -> None:
    grid, plan = FIG11, FIG11_PLAN
    feeder = StreamFeeder(grid, plan, plan.order)
    for t, line in enumerate(lines):
        for _logged, event in feeder.receive(line, float(t)):
            if isinstance(event, Position):
                assert grid.is_free(*event.cell)
        feeder.poll(t + 0.5)
        for sent in feeder.outgoing():
            assert unframe(sent) is not None


def test_headings_spell_a_path() -> None:
    assert headings([(0, 0), (0, 1), (1, 1), (1, 0), (0, 0)]) == "NESW"
    with pytest.raises(ValueError):
        headings([(0, 0), (2, 0)])


def headings_cell_by_cell(path: list[Cell]) -> str:
    """The heading letters one cell at a time: what the whole-array ``headings`` must equal."""
    letter_of = {step: letter for letter, step in STEP_OF.items()}
    letters = []
    for previous, cell in pairwise(path):
        letter = letter_of.get((cell[0] - previous[0], cell[1] - previous[1]))
        if letter is None:
            raise ValueError(f"{previous} to {cell} is not a move to a 4-neighbour")
        letters.append(letter)
    return "".join(letters)


#: Steps a random path takes: mostly moves to a 4-neighbour, now and then a jump or a stay.
PATH_STEPS = st.one_of(
    st.sampled_from(list(STEP_OF.values())),
    st.tuples(st.integers(-3, 3), st.integers(-3, 3)),
)


@given(
    start=st.tuples(st.integers(0, 4095), st.integers(0, 4095)),
    steps=st.lists(PATH_STEPS, max_size=60),
    as_array=st.booleans(),
)
def test_headings_equal_the_cell_by_cell_loop(
    start: Cell, steps: list[tuple[int, int]], as_array: bool
) -> None:
    path = [start]
    for dx, dy in steps:
        path.append((path[-1][0] + dx, path[-1][1] + dy))
    given_path = np.array(path, dtype=np.intp) if as_array else path
    try:
        expected = headings_cell_by_cell(path)
    except ValueError as error:
        with pytest.raises(ValueError) as raised:
            headings(given_path)
        assert str(raised.value) == str(error)
    else:
        assert headings(given_path) == expected


# -- version 1 is untouched ----------------------------------------------------------


def test_version_1_lines_pass_through_and_nothing_is_sent(fig11: tuple[Grid, Plan]) -> None:
    grid, plan = fig11
    feeder = StreamFeeder(grid, plan, plan.order)
    assert feeder.receive("READY", 0.0) == [("READY", Ready())]
    assert feeder.receive("POS,0,0", 0.1) == [("POS,0,0", Position((0, 0)))]
    assert feeder.receive("hello", 0.2) == [("hello", Text())]
    feeder.poll(5.0)
    assert feeder.command("PAUSE", 5.0) is False  # sent plain by the link
    assert feeder.outgoing() == []
    assert feeder.status.version == 1


# -- closed loop with the simulated robot ----------------------------------------------


def test_unknown_obstacles_are_driven_around_and_coverage_is_every_reachable_cell(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    hidden = frozenset({(5, 3), (10, 6)})
    loop = ClosedLoop(grid, plan, StreamRobot(grid, hidden))
    loop.run()
    assert loop.robot.found == [(5, 3), (10, 6)]
    expected = reachable(grid, plan.start, hidden)
    assert loop.covered() == expected
    assert set(loop.robot.trail) | {plan.start} == expected
    assert loop.state.done and loop.state.coverage == 1.0
    replans = [item.event for item in loop.log if isinstance(item.event, Rerouted)]
    assert [event.obstacle for event in replans] == [(5, 3), (10, 6)]
    assert all(event.plan is not None for event in replans)
    assert loop.feeder.status.phase is Phase.FINISHED
    # The host never sent more moves than the robot could hold.
    assert loop.feeder.status.acked_end == loop.robot.step


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_corrupt_and_lost_lines_are_counted_exactly_and_coverage_stays_exact(
    room: tuple[Grid, Plan], seed: int
) -> None:
    grid, plan = room
    hidden = frozenset({(5, 3), (10, 6)})
    out_noise, in_noise = BitNoise(0.05, 0.05, seed), BitNoise(0.05, 0.05, seed + 100)
    loop = ClosedLoop(grid, plan, StreamRobot(grid, hidden), out_noise, in_noise)
    loop.run()
    assert loop.covered() == reachable(grid, plan.start, hidden)
    status = loop.feeder.status
    assert status.corrupt == out_noise.corrupted == loop.state.corrupt
    assert status.lost == out_noise.dropped
    corrupt_lines = [item.line for item in loop.log if isinstance(item.event, Corrupt)]
    assert len(corrupt_lines) == out_noise.corrupted
    assert status.resent > 0  # the host's lost and corrupted lines were sent again


def test_a_reset_mid_run_resumes_from_the_robots_cell_and_covers_each_cell(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    hidden = frozenset({(5, 3)})
    robot = StreamRobot(grid, hidden, reset_at=300)
    loop = ClosedLoop(grid, plan, robot)
    loop.run()
    assert robot.resets == 1
    assert loop.covered() == reachable(grid, plan.start, hidden)
    resumed = [
        item.event
        for item in loop.log
        if isinstance(item.event, Rerouted) and item.event.plan is None
    ]
    assert [(event.step, event.reason) for event in resumed] == [
        (300, f"resumed at step 300 on {robot.trail[299]}")
    ]
    # It went on along the same route, not from the start: the cells it drove are
    # exactly those of the same run without a reset.
    uninterrupted = StreamRobot(grid, hidden)
    ClosedLoop(grid, plan, uninterrupted).run()
    assert robot.trail == uninterrupted.trail


def test_a_robot_moved_by_hand_is_replanned_from_where_it_says_it_is(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    robot = StreamRobot(grid, moved_at=(50, (30, 10)))
    loop = ClosedLoop(grid, plan, robot)
    loop.run()
    assert loop.covered() == reachable(grid, plan.start, ())
    replans = [item.event for item in loop.log if isinstance(item.event, Rerouted)]
    assert len(replans) == 1 and replans[0].plan is not None
    assert replans[0].plan.start == (30, 10) and replans[0].step == 50
    assert "off its route" in replans[0].reason


def test_a_hand_move_whose_here_is_lost_is_not_driven_on_the_old_route(
    room: tuple[Grid, Plan],
) -> None:
    # The robot keeps saying HERE, and refuses the old route's moves, until the new route comes.
    grid, plan = room
    robot = StreamRobot(grid, moved_at=(50, (30, 10)))
    loop = ClosedLoop(grid, plan, robot, out_noise=BitNoise(0.3, 0.0, 11))
    loop.run()
    assert loop.covered() == reachable(grid, plan.start, ())
    # The host showed only cells the robot stood on: it never took the old route's moves
    # from the cell it was carried to.
    assert loop.covered() == set(robot.trail) | {plan.start}


def test_a_cold_boot_is_told_its_cell_and_carries_on(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    robot = StreamRobot(grid)
    loop = ClosedLoop(grid, plan, robot)
    loop.run(until=lambda: robot.step >= 80)
    robot._boot(remember=False)  # a power cycle: the kept cell is gone
    robot.cell, robot.step = None, 0
    loop.run()
    at_lines = [line for line in loop.sent if line.startswith("$AT,")]
    assert len(at_lines) == 2  # at the start, and after the power cycle
    assert loop.covered() == reachable(grid, plan.start, ())


def test_with_the_host_gone_the_robot_drives_its_moves_then_waits_and_goes_on(
    room: tuple[Grid, Plan],
) -> None:
    grid, plan = room
    robot = StreamRobot(grid, capacity=64)
    loop = ClosedLoop(grid, plan, robot)
    loop.run(until=lambda: robot.step >= 30)
    loop.host_away = True
    held = loop.feeder.status.acked_end
    loop.run(until=lambda: loop.t > 20.0)  # long enough to drive everything in hand
    assert robot.step == held  # it drove what it held, and no further
    assert not robot.finished
    loop.host_away = False
    loop.run()
    assert loop.covered() == reachable(grid, plan.start, ())


def test_pause_resume_and_stop_keep_their_meaning(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    robot = StreamRobot(grid)
    loop = ClosedLoop(grid, plan, robot)
    loop.run(until=lambda: robot.step >= 20)
    assert loop.feeder.command("PAUSE", loop.t)
    loop.run(until=lambda: robot.paused)
    paused_at = robot.step
    loop.run(until=lambda: loop.t > 30.0)
    assert robot.step == paused_at
    loop.feeder.command("RESUME", loop.t)
    loop.run(until=lambda: robot.step >= paused_at + 10)
    loop.feeder.command("STOP", loop.t)
    loop.run(until=lambda: robot.stopped)
    loop.run(until=lambda: loop.t > 40.0)
    assert loop.feeder.status.phase is Phase.STOPPED
    kinds = [item.event for item in loop.log if isinstance(item.event, Control)]
    names = [event.kind for event in kinds]
    assert names.index("PAUSED") < names.index("RESUMED") < names.index("STOPPED")
    assert not any(isinstance(item.event, Done) for item in loop.log)


def test_a_duplicate_window_is_acknowledged_and_ignored(room: tuple[Grid, Plan]) -> None:
    grid, plan = room
    robot = StreamRobot(grid)
    loop = ClosedLoop(grid, plan, robot)
    loop.run(until=lambda: robot.step >= 5)
    window = next(line for line in loop.sent if line.startswith("$MOVES,"))
    held = robot._end
    robot.outgoing()  # what it had still to say
    robot.receive(window)
    robot.receive(window)
    assert robot._end == held
    acks = [line for line in robot.outgoing() if line.startswith("$ACK,")]
    assert len(acks) == 2


def paused_for_a_fault(loop: ClosedLoop) -> bool:
    return loop.feeder.status.sensor_faults > 0 and loop.robot.paused


@given(
    case=grids_with_start(max_side=8),
    hidden_seed=st.integers(0, 2**32 - 1),
    noise=st.sampled_from([0.0, 0.05, 0.2]),
    noise_seed=st.integers(0, 2**16),
    reset_at=st.one_of(st.none(), st.integers(1, 40)),
)
def test_any_map_any_hidden_obstacles_any_noise_ends_with_every_reachable_cell_covered(
    case: tuple[Grid, tuple[int, int], str],
    hidden_seed: int,
    noise: float,
    noise_seed: int,
    reset_at: int | None,
) -> None:
    grid, start, order = case
    plan = plan_coverage(grid, start, order)
    free = [cell for cell in grid.free_cells() if cell != start]
    chosen = np.random.default_rng(hidden_seed).permutation(len(free))[: len(free) // 5]
    hidden = frozenset(free[int(i)] for i in chosen)
    robot = StreamRobot(grid, hidden, reset_at=reset_at)
    loop = ClosedLoop(
        grid,
        plan,
        robot,
        BitNoise(noise, noise, noise_seed),
        BitNoise(noise, noise, noise_seed + 1),
    )
    loop.run(until=lambda: robot.finished or paused_for_a_fault(loop), limit=3000.0)
    found = set(robot.found)
    assert found <= hidden
    if robot.finished:
        assert loop.covered() == reachable(grid, start, found)
    else:
        # Obstacles one after another on every side the robot could leave by: the host
        # paused it, as for a bumper stuck closed, rather than wall it in.
        assert robot.cell is not None
        x, y = robot.cell
        sides = {side for side in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1))}
        sides = {side for side in sides if grid.is_free(*side)}
        assert len(sides) >= 2 and sides <= hidden
        assert loop.covered() <= reachable(grid, start, found)
    # Three flipped bits may take both the $ and the * from a line before the first checked
    # one: it is then a version-1 line of text.
    assert loop.feeder.status.corrupt + loop.state.texts == loop.out_noise.corrupted


@pytest.mark.parametrize("damaged", ["%READY,0,2,256*0D", "$READY,0,2,256+0D", "$READY,0,2,257*0D"])
def test_a_corrupt_first_line_is_corrupt_not_version_1_text(damaged: str) -> None:
    feeder = StreamFeeder(FIG11, FIG11_PLAN, FIG11_PLAN.order)
    events = feeder.receive(damaged, 0.0)
    assert [type(event) for _text, event in events] == [Corrupt]
    assert feeder.status.corrupt == 1
