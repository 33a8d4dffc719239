"""The drive planner's improvement pass: sweeps reached by a trip moved to where the path passed."""

from __future__ import annotations

import math
from functools import partial
from itertools import pairwise

import numpy as np

from ccpp_tui.planner.drive.searches import Bridges, Distances
from ccpp_tui.planner.flat import BLOCKED, COVERED, FlatMap
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT
from ccpp_tui.planner.stepping import move_codes

#: improvement rounds over a finished path; later rounds find little
IMPROVE_ROUNDS = 3

#: cells the improvement pass's searches may reach per move of the path, each round
IMPROVE_WORK = 20

#: how far (in moves) from a sweep's ends an earlier pass of the path is looked for
INSERT_RADIUS = 10

#: earlier passes, nearest first, tried as insertion points per sweep
INSERT_TRIES = 4


def drive_cost(cells: list[int], move_seconds: float, turn_seconds: float) -> float:
    """Seconds to drive along ``cells`` (flat indices), counting the turns between its moves."""
    turns = 0
    heading = 0
    for before, after in pairwise(cells):
        step = after - before
        if heading and step != heading:
            turns += 2 if step == -heading else 1
        heading = step
    return (len(cells) - 1) * move_seconds + turns * turn_seconds


def _turns(before: int, after: int) -> int:
    """Quarter turns from the step ``before`` to the step ``after`` (0: no step before)."""
    if not before or before == after:
        return 0
    return 2 if after == -before else 1


def _leg(cells: list[int]) -> tuple[int, int, int, int]:
    """Moves, turns, first step and last step along ``cells`` (at least two)."""
    turns = 0
    heading = 0
    for before, after in pairwise(cells):
        step = after - before
        turns += _turns(heading, step)
        heading = step
    return len(cells) - 1, turns, cells[1] - cells[0], heading


def _fewest_turns(entry: int, origin: int, goal: int, leave: int, pw: int) -> int:
    """A lower bound on the quarter turns of any path from ``origin`` to ``goal``.

    The path is entered with the step ``entry`` and left with ``leave``
    (flat offsets; 0 for none), and it must step in the direction of each
    axis the displacement has: every heading it takes beside the first costs
    a turn, and leaving in the entry's heading after another costs one more.
    """
    row, col = divmod(goal, pw)
    origin_row, origin_col = divmod(origin, pw)
    row -= origin_row
    col -= origin_col
    headings = {heading for heading in (entry, leave) if heading}
    if row:
        headings.add(pw if row > 0 else -pw)
    if col:
        headings.add(1 if col > 0 else -1)
    if not headings:
        return 0
    return len(headings) - 1 + (1 if entry and entry == leave and len(headings) > 1 else 0)


def _joined(
    out: tuple[int, int, int, int],
    back: tuple[int, int, int, int],
    sweep_moves: int,
    first_step: int,
    last_step: int,
) -> int:
    """The turns where a leg out meets a sweep (of ``sweep_moves``) and the sweep a leg back."""
    if not sweep_moves:
        return _turns(out[3], back[2])
    return _turns(out[3], first_step) + _turns(last_step, back[2])


def improve(flat: FlatMap, path: list[int], robot: RobotModel) -> list[int]:
    """The local improvement pass: move sweeps reached by a trip to where the path passed by.

    The path is a chain of sweeps (first visits) joined by backtracking
    trips over covered ground.  A sweep ``S`` reached by a trip often lies
    beside ground the path covered long before; then driving ``S`` as a
    detour from that earlier pass (there, round ``S``, and back, in either
    direction) and joining the cells before and after ``S`` by a shortest
    path costs less than the two trips.  Every cell stays on the path, so the
    plan stays complete; a move is made only when it saves drive time under
    ``robot``, and moves that touch the same stretch of path are not combined.
    A few rounds, each O(moves) plus small searches round the moved sweeps.
    Lower bounds on a detour's and a bridge's cost skip, before any routing,
    the moves that cannot pay; a later round looks only at the trips near
    what the round before changed; bridges, over cells that never change,
    are remembered from round to round.
    """
    move_seconds = robot.cell_size / robot.speed
    turn_seconds = robot.turn_seconds
    passable = (flat.initial.ravel() != BLOCKED).astype(np.uint8)
    precovered = (flat.initial == COVERED).ravel()
    near_start = Distances(passable, flat.pw)
    near_end = Distances(passable, flat.pw)
    bridges = Bridges(passable, flat.pw)
    near: np.ndarray | None = None
    rows = len(passable) // flat.pw
    for _ in range(IMPROVE_ROUNDS):
        improved = _improve_once(
            path, precovered, (near_start, near_end, bridges), move_seconds, turn_seconds, near
        )
        if improved is None:
            break
        path, changed = improved
        path = _without_trailing_revisits(path, precovered)
        near = _blocks_near(changed, flat.pw, rows, INSERT_RADIUS + 1)
    return path


def _without_trailing_revisits(path: list[int], precovered: np.ndarray) -> list[int]:
    """``path`` without the revisits it ends with, which cover nothing.

    A round can leave some: a bridge or a detour may pass over the cells of
    the last sweep before the sweep comes to them.
    """
    if path.index(path[-1]) == len(path) - 1 and not precovered[path[-1]]:
        return path  # the last move covers a cell: the usual case, found without numpy
    codes = move_codes(np.asarray(path, dtype=np.intp), precovered)
    end = len(path)
    while end > 1 and codes[end - 1] == BACK_REVISIT:
        end -= 1
    return path[:end]


#: the side of the blocks in which :func:`improve` remembers where a round changed the path
CHANGE_BLOCK = 4


def _blocks_near(cells: list[int], pw: int, rows: int, margin: int) -> np.ndarray:
    """How far each block of :data:`CHANGE_BLOCK` cells a side is from ``cells``, in blocks.

    Returns an array over the map's blocks (a cell's block is its row and
    column // the side) of the block distance (the larger of the row and
    column differences) to the nearest block holding one of ``cells``, up to
    the blocks ``margin`` moves span; farther blocks hold one more.
    """
    side = CHANGE_BLOCK
    farthest = _blocks_spanned(margin)
    hot = np.zeros((rows // side + 1, pw // side + 1), dtype=bool)
    y, x = np.divmod(np.asarray(cells, dtype=np.intp), pw)
    hot[y // side, x // side] = True
    level = np.full(hot.shape, farthest + 1, dtype=np.int8)
    level[hot] = 0
    for distance in range(1, farthest + 1):
        # Grown by one block on every side, one axis at a time.
        grown = hot.copy()
        grown[1:] |= hot[:-1]
        grown[:-1] |= hot[1:]
        hot = grown.copy()
        hot[:, 1:] |= grown[:, :-1]
        hot[:, :-1] |= grown[:, 1:]
        level[hot & (level > distance)] = distance
    return level


def _blocks_spanned(moves: int) -> int:
    """The most blocks apart two cells ``moves`` apart can be."""
    return (moves + CHANGE_BLOCK - 1) // CHANGE_BLOCK


def _improve_once(
    path: list[int],
    precovered: np.ndarray,
    searches: tuple[Distances, Distances, Bridges],
    move_seconds: float,
    turn_seconds: float,
    near: np.ndarray | None = None,
) -> tuple[list[int], list[int]] | None:
    """One round of :func:`improve`; ``None`` when nothing was worth moving.

    ``near``: each block's distance from the round before's changes (see
    :func:`_blocks_near`; ``None`` in the first round): a trip whose ends
    are all farther from them than its searches reach is not looked at
    again, since what decides its move (the path round its ends, the earlier
    passes within its search radius) is as it was when it was last looked
    at.  Returns the new path and the cells this round changed or found a
    move for.
    """
    cost = partial(drive_cost, move_seconds=move_seconds, turn_seconds=turn_seconds)
    near_start, near_end, bridges = searches
    pw = near_start.pw
    flat_path = np.asarray(path, dtype=np.intp)
    codes = np.frombuffer(move_codes(flat_path, precovered), dtype=np.uint8)
    revisit = codes == BACK_REVISIT
    trip_starts = np.flatnonzero(revisit & ~np.r_[False, revisit[:-1]]).tolist()
    arrivals = np.flatnonzero(codes == BACK_ARRIVE).tolist()
    if not trip_starts:
        return None  # a round before moved the last trip away
    first_pass = np.full(len(precovered), -1, dtype=np.intp)
    first_pass[flat_path[::-1]] = np.arange(len(path) - 1, -1, -1)
    passed_at = first_pass.tolist()
    # turned[k]: the turns made at or before cell k of the path, so that the
    # drive time of path[i..j] is (j - i) moves and turned[j - 1] - turned[i] turns.
    step = np.diff(flat_path)
    change = np.zeros(len(path), dtype=np.int64)
    change[1:-1] = (step[1:] != step[:-1]).astype(np.int64) + (step[1:] == -step[:-1])
    turned = np.cumsum(change).tolist()

    def stretch(i: int, j: int) -> float:
        """Seconds to drive path[i..j]."""
        return (j - i) * move_seconds + (turned[j - 1] - turned[i]) * turn_seconds if j > i else 0.0

    last = len(path) - 1
    moves = []
    # The searches may reach IMPROVE_WORK cells per move of the path in a round;
    # on a cluttered map with a trip every few moves that bounds the round's time.
    budget = near_start.reached + near_end.reached + bridges.reached + IMPROVE_WORK * len(path)
    # How far (in blocks) each trip's ends are from the round before's changes.
    if near is None:
        apart = [0] * len(trip_starts)
    else:
        starts = np.asarray(trip_starts, dtype=np.intp)
        ends = np.r_[starts[1:] - 1, last]
        rejoins = np.r_[np.asarray(arrivals[1:], dtype=np.intp), last]
        cells = np.concatenate(
            [flat_path[starts - 1], flat_path[arrivals], flat_path[ends], flat_path[rejoins]]
        )
        y, x = np.divmod(cells, pw)
        apart = near[y // CHANGE_BLOCK, x // CHANGE_BLOCK].reshape(4, -1).min(axis=0).tolist()
    farthest = _blocks_spanned(INSERT_RADIUS)
    for number, (begin, arrive) in enumerate(zip(trip_starts, arrivals, strict=True)):
        if apart[number] > farthest:
            continue  # as below, for the largest radius
        if near_start.reached + near_end.reached + bridges.reached > budget:
            break
        before = begin - 1  # where the sweep before the trip ends
        has_next = number + 1 < len(trip_starts)
        end = trip_starts[number + 1] - 1 if has_next else last  # the sweep is path[arrive..end]
        rejoin = arrivals[number + 1] if has_next else last + 1
        outer = max(before - 1, 0)
        old_cost = stretch(outer, min(rejoin + 1, last))
        sweep_cost = stretch(arrive, end)
        # A bridge is at least as long as the grid distance: the most the move can save.
        bridge_floor = 0
        if has_next:
            y0, x0 = divmod(path[before], pw)
            y1, x1 = divmod(path[rejoin], pw)
            bridge_floor = abs(x1 - x0) + abs(y1 - y0)
            # The stretch round the bridge costs at least its moves and fewest turns.
            tail = path[rejoin + 1 : rejoin + 2]
            entry = path[before] - path[outer]
            leave = tail[0] - path[rejoin] if tail else 0
            joins = before - outer + len(tail)
            fewest = _fewest_turns(entry, path[before], path[rejoin], leave, pw)
            least_after = (bridge_floor + joins) * move_seconds + fewest * turn_seconds
        else:
            least_after = stretch(outer, before)  # the path ends where the sweep before did
        reach = int((old_cost - bridge_floor * move_seconds - sweep_cost) / move_seconds)
        if reach <= 0:
            continue
        reach = min(reach, INSERT_RADIUS)
        # A detour's legs (a move each at least) cost less than what the move
        # can save, beside the sweep and the turns (two at most) saved where
        # the detour leaves the path: a leg is shorter than ``legs - 1``.
        legs = (old_cost - least_after - sweep_cost + 2 * turn_seconds) / move_seconds
        radius = min(reach, math.ceil(legs) - 2)
        # An insertion point is within ``reach`` of both ends: none if they are far apart.
        y0, x0 = divmod(path[arrive], pw)
        y1, x1 = divmod(path[end], pw)
        ends_apart = abs(x1 - x0) + abs(y1 - y0)
        if ends_apart > 2 * reach or ends_apart >= legs or radius <= 0:
            continue
        if apart[number] > _blocks_spanned(radius):
            continue  # nothing it depends on changed since it was last looked at
        sweep = path[arrive : end + 1]
        start_base, around_start = near_start.search(sweep[0], radius)
        latest = before - 1
        passes = [cell for cell in around_start if 0 < passed_at[cell] < latest]
        if not passes:
            continue
        # A sweep of one cell (a pocket) ends where it starts: one search
        # serves both ends.  Else the leg back is shorter than ``legs`` less
        # the shortest leg out.
        end_search = near_start if len(sweep) == 1 else near_end
        if len(sweep) == 1:
            end_base = start_base
        else:
            nearest = int(near_start.stamp[passes[0]]) - start_base - 1
            back_radius = min(radius, math.ceil(legs) - 1 - nearest)
            if back_radius <= 0:
                continue
            end_base = near_end.search(sweep[-1], back_radius)[0]
        start_stamp = near_start.stamp
        end_stamp = end_search.stamp
        options = []
        for cell in passes:
            back = int(end_stamp[cell]) - end_base - 1
            if back >= 0:
                options.append((int(start_stamp[cell]) - start_base - 1 + back, passed_at[cell]))
        if not options:
            continue
        options.sort()
        # The sweep's own moves and turns, and its first and last steps, are
        # the same in every detour: only the legs out and back are counted.
        sweep_moves = end - arrive
        sweep_turns = turned[end - 1] - turned[arrive] if sweep_moves else 0
        first_step = sweep[1] - sweep[0] if sweep_moves else 0
        last_step = sweep[-1] - sweep[-2] if sweep_moves else 0
        # No detour costs less than its moves and the sweep's turns, less the
        # turns it saves at the insertion point: options that cannot beat the
        # best so far, or leave a bridge too short to reach, are not routed.
        sweep_floor = sweep_moves * move_seconds + sweep_turns * turn_seconds
        floors = [
            distance * move_seconds + sweep_floor - (turned[when] - turned[when - 1]) * turn_seconds
            for distance, when in options[:INSERT_TRIES]
        ]
        if min(floors) >= old_cost - least_after:
            continue
        best = None
        for floor, (_, when) in zip(floors, options[:INSERT_TRIES], strict=True):
            if best is not None and floor >= best[0]:
                continue
            cell = path[when]
            out_to_start = near_start.route(start_base, cell)[::-1]
            end_to_back = end_search.route(end_base, cell)
            here = stretch(when - 1, when + 1)
            for forward, leg_out, leg_back in (
                (True, out_to_start, end_to_back),
                (False, end_to_back[::-1], out_to_start[::-1]),
            ):
                out_leg = _leg([path[when - 1], *leg_out])
                back_leg = _leg([*leg_back, path[when + 1]])
                if forward:
                    joined = _joined(out_leg, back_leg, sweep_moves, first_step, last_step)
                else:
                    joined = _joined(out_leg, back_leg, sweep_moves, -last_step, -first_step)
                driven = out_leg[0] + sweep_moves + back_leg[0]
                turns = out_leg[1] + sweep_turns + back_leg[1] + joined
                extra = driven * move_seconds + turns * turn_seconds - here
                if best is None or extra < best[0]:
                    best = (extra, when, forward, leg_out, leg_back)
        assert best is not None
        extra, when, forward, leg_out, leg_back = best
        detour = leg_out[1:] + (sweep[1:] if forward else sweep[::-1][1:]) + leg_back[1:]
        if has_next:
            # The bridge may be no longer than what leaves the move a saving.
            longest = math.floor((old_cost - extra - fewest * turn_seconds) / move_seconds - joins)
            if longest < bridge_floor:
                continue
            found = bridges.connect(path[before], longest, path[rejoin])
            if found is None:
                continue
            bridge = found
        else:
            bridge = [path[before]]
            tail = []
        saved = old_cost - cost(path[outer:before] + bridge + tail)
        if extra < saved:
            moves.append((saved - extra, before, rejoin, bridge[1:-1], when, detour))
    if not moves:
        return None
    moves.sort(key=lambda move: -move[0])
    locked = bytearray(len(path) + 2)
    insert_at: dict[int, list[list[int]]] = {}
    replace_at: dict[int, tuple[int, list[int]]] = {}
    # Where the next round looks: round every move found, made or not (one
    # not made may be worth making once its neighbour has been).
    changed = [path[move[1]] for move in moves] + [path[min(move[2], last)] for move in moves]
    changed += [cell for move in moves for cell in move[5]]
    for _, before, rejoin, bridge, when, detour in moves:
        span = slice(max(before - 1, 0), rejoin + 2)
        around = slice(when - 1, when + 2)
        if locked[span].count(1) or locked[around].count(1) or span.start <= when < span.stop:
            continue
        locked[span] = b"\x01" * len(locked[span])
        locked[around] = b"\x01\x01\x01"
        insert_at.setdefault(when, []).append(detour)
        replace_at[before + 1] = (rejoin, bridge)
        changed += path[when - 1 : when + 2]
        changed += bridge
    # The path again, a slice at a time between the places that change.
    improved: list[int] = []
    index = 0
    for at in sorted([*replace_at, *insert_at]):
        if at in replace_at:
            improved += path[index:at]
            index, bridge = replace_at[at]
            improved += bridge
        else:
            improved += path[index : at + 1]
            for detour in insert_at[at]:
                improved += detour
            index = at + 1
    improved += path[index:]
    return improved, changed
