"""The improvement pass compiled: every round, its move selection, searches and splices.

:func:`improve_path` is :func:`ccpp_tui.planner.drive.improve.improve` over
flat arrays: the path (flat indices), the passable cells and the cells
covered before the plan.  It makes the same moves in the same order as the
pure-Python pass before it (kept in the tests as their oracle): each float
is computed in the same order of operations, the options are sorted by the
same keys, and ties fall the same way.

The searches are those of :mod:`.searches` (:func:`_within` for the legs,
:func:`_astar` and :func:`_route` for the bridges), each on a stamp array of
its own that is never cleared (a search's stamps are its base plus 1 plus
the distance).  The bridges, over cells that never change, are remembered
from round to round in a dictionary keyed by ``origin * cells + goal``: its
value is the bridge's offset in one pool of cells (whose first entry is the
bridge's length), or ``-1 - longest`` for the longest length searched in vain.
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from numba.typed import Dict

from ccpp_tui.planner.drive.costs import (
    CHANGE_BLOCK,
    blocks_near,
    blocks_spanned,
    drive_cost,
    fewest_turns,
    joining_turns,
    leg,
    stretch,
)
from ccpp_tui.planner.drive.searches import _astar, _route, _within
from ccpp_tui.planner.flat_kernel import copy_run, push
from ccpp_tui.planner.kernels import inner_kernel, kernel
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT
from ccpp_tui.planner.stepping import _move_codes

#: improvement rounds over a finished path; later rounds find little
IMPROVE_ROUNDS = 3

#: cells the improvement pass's searches may reach per move of the path, each round
IMPROVE_WORK = 20

#: how far (in moves) from a sweep's ends an earlier pass of the path is looked for
INSERT_RADIUS = 10

#: earlier passes, nearest first, tried as insertion points per sweep
INSERT_TRIES = 4

#: the most cells a search within INSERT_RADIUS moves reaches
_WITHIN_CELLS = 2 * INSERT_RADIUS * (INSERT_RADIUS + 1) + 1

# What the rounds keep in their ``counters`` array.
_START_BASE = 0  # the next search's base round a sweep's first cell
_END_BASE = 1  # ... round its last cell
_BRIDGE_BASE = 2  # ... for a bridge
_REACHED = 3  # cells reached by all the searches so far (the pass's work)
_COUNTERS = 4

#: the highest stamp the int32 stamp arrays hold
_STAMP_LIMIT = 2**31 - 1


@kernel
def improve_path(
    path: np.ndarray,
    passable: np.ndarray,
    precovered: np.ndarray,
    pw: int,
    move_seconds: float,
    turn_seconds: float,
) -> np.ndarray:
    """Every round of the improvement pass over ``path``; returns the improved path.

    A round that finds nothing worth moving ends the pass; after each other
    round the revisits the path ends with are cut (they cover nothing: a
    bridge or a detour may pass over the cells of the last sweep before the
    sweep comes to them), and the next round looks only at the trips near
    what this one changed.
    """
    size = passable.size
    # int32 for the arrays over every cell of the map, which rule the pass's memory.
    stamps = np.zeros((3, size), dtype=np.int32)
    first_pass = np.full(size, -1, dtype=np.int32)
    counters = np.zeros(_COUNTERS, dtype=np.int64)
    known = Dict.empty(key_type=types.int64, value_type=types.int64)
    pool = np.empty(1024, dtype=np.int64)
    pool_length = 0
    near = np.zeros((1, 1), dtype=np.int8)
    for round_number in range(IMPROVE_ROUNDS):
        improved, changed, changes, pool, pool_length = _improve_round(
            path, passable, precovered, pw, move_seconds, turn_seconds,
            near, round_number > 0, stamps, first_pass, counters, known, pool, pool_length,
        )  # fmt: skip
        if changes < 0:
            break
        codes = _move_codes(improved, precovered)
        end = improved.size
        while end > 1 and codes[end - 1] == BACK_REVISIT:
            end -= 1
        path = improved[:end]
        near = blocks_near(changed[:changes], pw, size // pw, INSERT_RADIUS + 1)
    return path


@inner_kernel
def _improve_round(
    path: np.ndarray,
    passable: np.ndarray,
    precovered: np.ndarray,
    pw: int,
    move_seconds: float,
    turn_seconds: float,
    near: np.ndarray,
    near_known: bool,
    stamps: np.ndarray,
    first_pass: np.ndarray,
    counters: np.ndarray,
    known: Dict,
    pool: np.ndarray,
    pool_length: int,
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, int]:
    """One round: the moves worth making, found trip by trip, then made where they do not touch.

    The path is a chain of sweeps (first visits) joined by backtracking
    trips over covered ground.  For the sweep ``S`` a trip reaches, the
    earlier passes of the path near both its ends are insertion points: a
    detour there, round ``S`` (either way) and back, with the cells before
    and after ``S`` joined by a bridge, replaces the two trips when that
    saves drive time.  Lower bounds on a detour's and a bridge's cost skip
    the moves that cannot pay before any routing.

    ``near``: each block's distance from the round before's changes (see
    :func:`blocks_near`; not known in the first round): a trip whose ends
    are all farther from them than its searches reach is not looked at
    again, since what decides its move is as it was when it was last looked
    at.  Returns the new path, the cells this round changed or found a move
    for (and how many; -1 when nothing was worth moving), and the bridges' pool.
    """
    size = passable.size
    count = path.size
    last = count - 1
    start_stamp, end_stamp, bridge_stamp = stamps[0], stamps[1], stamps[2]
    codes = _move_codes(path, precovered)
    trips = 0
    for k in range(count):
        trips += codes[k] == BACK_REVISIT and codes[k - 1] != BACK_REVISIT
    trip_starts = np.empty(trips, dtype=np.int64)
    arrivals = np.empty(trips + 1, dtype=np.int64)
    trips = 0
    arrived = 0
    for k in range(count):
        if codes[k] == BACK_REVISIT and codes[k - 1] != BACK_REVISIT:
            trip_starts[trips] = k
            trips += 1
        elif codes[k] == BACK_ARRIVE:
            arrivals[arrived] = k
            arrived += 1
    if trips == 0:
        # A round before moved the last trip away.
        return path, np.empty(0, dtype=np.int64), -1, pool, pool_length
    for k in range(last, -1, -1):
        first_pass[path[k]] = k
    # turned[k]: the turns made at or before cell k of the path, so that the
    # drive time of path[i..j] is (j - i) moves and turned[j - 1] - turned[i] turns.
    turned = np.zeros(count, dtype=np.int32)
    for k in range(1, last):
        before_step = path[k] - path[k - 1]
        after_step = path[k + 1] - path[k]
        turned[k] = turned[k - 1] + (after_step != before_step) + (after_step == -before_step)
    if last > 0:
        turned[last] = turned[last - 1]
    within = np.empty(_WITHIN_CELLS, dtype=np.int64)
    passes = np.empty(_WITHIN_CELLS, dtype=np.int64)
    options = np.empty(_WITHIN_CELLS, dtype=np.int64)
    floors = np.empty(INSERT_TRIES, dtype=np.float64)
    buckets = (np.empty(64, dtype=np.int64), np.empty(64, dtype=np.int64))
    # The moves found: their saving, where they are, and their cells in ``found``.
    gains = np.empty(16, dtype=np.float64)
    # before, rejoin, when, the bridge's inner cells and the detour's (offset, length) in found
    places = np.empty((16, 7), dtype=np.int64)
    found = np.empty(1024, dtype=np.int64)
    found_length = 0
    moves = 0
    # The searches may reach IMPROVE_WORK cells per move of the path in a round;
    # on a cluttered map with a trip every few moves that bounds the round's time.
    budget = counters[_REACHED] + IMPROVE_WORK * count
    farthest = blocks_spanned(INSERT_RADIUS)
    option_scale = count  # an option's sort key: distance * count + when
    for number in range(trips):
        begin = trip_starts[number]
        arrive = arrivals[number]
        has_next = number + 1 < trips
        end = trip_starts[number + 1] - 1 if has_next else last  # the sweep is path[arrive..end]
        rejoin = arrivals[number + 1] if has_next else last + 1
        # How far (in blocks) the trip's ends are from the round before's changes.
        apart = 0
        if near_known:
            apart = farthest + 1
            for k in (begin - 1, arrive, end, min(rejoin, last)):
                cell = path[k]
                apart = min(apart, near[cell // pw // CHANGE_BLOCK, cell % pw // CHANGE_BLOCK])
        if apart > farthest:
            continue  # as below, for the largest radius
        if counters[_REACHED] > budget:
            break
        before = begin - 1  # where the sweep before the trip ends
        outer = max(before - 1, 0)
        old_cost = stretch(turned, outer, min(rejoin + 1, last), move_seconds, turn_seconds)
        sweep_cost = stretch(turned, arrive, end, move_seconds, turn_seconds)
        # A bridge is at least as long as the grid distance: the most the move can save.
        bridge_floor = 0
        fewest = 0
        joins = 0
        has_tail = False
        if has_next:
            origin, goal = path[before], path[rejoin]
            bridge_floor = abs(goal % pw - origin % pw) + abs(goal // pw - origin // pw)
            # The stretch round the bridge costs at least its moves and fewest turns.
            has_tail = rejoin + 1 <= last
            entry = path[before] - path[outer]
            leave = path[rejoin + 1] - path[rejoin] if has_tail else 0
            joins = before - outer + has_tail
            fewest = fewest_turns(entry, origin, goal, leave, pw)
            least_after = (bridge_floor + joins) * move_seconds + fewest * turn_seconds
        else:
            # The path ends where the sweep before did.
            least_after = stretch(turned, outer, before, move_seconds, turn_seconds)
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
        first_cell, last_cell = path[arrive], path[end]
        ends_apart = abs(last_cell % pw - first_cell % pw) + abs(last_cell // pw - first_cell // pw)
        if ends_apart > 2 * reach or ends_apart >= legs or radius <= 0:
            continue
        if apart > blocks_spanned(radius):
            continue  # nothing it depends on changed since it was last looked at
        start_base = _next_base(start_stamp, counters, _START_BASE, radius + 3)
        reached = _within(passable, start_stamp, within, first_cell, radius, start_base, pw)
        counters[_REACHED] += reached - 1
        latest = before - 1
        passes_found = 0
        for k in range(reached):
            cell = within[k]
            if 0 < first_pass[cell] < latest:
                passes[passes_found] = cell
                passes_found += 1
        if passes_found == 0:
            continue
        # A sweep of one cell (a pocket) ends where it starts: one search
        # serves both ends.  Else the leg back is shorter than ``legs`` less
        # the shortest leg out.
        if arrive == end:
            end_base = start_base
            back_stamp = start_stamp
        else:
            nearest = start_stamp[passes[0]] - start_base - 1
            back_radius = min(radius, math.ceil(legs) - 1 - nearest)
            if back_radius <= 0:
                continue
            end_base = _next_base(end_stamp, counters, _END_BASE, back_radius + 3)
            reached = _within(passable, end_stamp, within, last_cell, back_radius, end_base, pw)
            counters[_REACHED] += reached - 1
            back_stamp = end_stamp
        choices = 0
        for k in range(passes_found):
            cell = passes[k]
            back = back_stamp[cell] - end_base - 1
            if back >= 0:
                distance = start_stamp[cell] - start_base - 1 + back
                options[choices] = distance * option_scale + first_pass[cell]
                choices += 1
        if choices == 0:
            continue
        options[:choices].sort()
        # The sweep's own moves and turns, and its first and last steps, are
        # the same in every detour: only the legs out and back are counted.
        sweep_moves = end - arrive
        sweep_turns = turned[end - 1] - turned[arrive] if sweep_moves else 0
        first_step = path[arrive + 1] - path[arrive] if sweep_moves else 0
        last_step = path[end] - path[end - 1] if sweep_moves else 0
        # No detour costs less than its moves and the sweep's turns, less the
        # turns it saves at the insertion point: options that cannot beat the
        # best so far, or leave a bridge too short to reach, are not routed.
        sweep_floor = sweep_moves * move_seconds + sweep_turns * turn_seconds
        tries = min(choices, INSERT_TRIES)
        lowest = np.inf
        for t in range(tries):
            distance, when = divmod(options[t], option_scale)
            floors[t] = (
                distance * move_seconds
                + sweep_floor
                - (turned[when] - turned[when - 1]) * turn_seconds
            )
            lowest = min(lowest, floors[t])
        if lowest >= old_cost - least_after:
            continue
        have_best = False
        best_extra = 0.0
        best_when = 0
        best_forward = True
        best_out = within[:0]
        best_back = within[:0]
        for t in range(tries):
            if have_best and floors[t] >= best_extra:
                continue
            when = options[t] % option_scale
            cell = path[when]
            from_start = _route(start_stamp, start_base, cell, pw)  # sweep[0] .. cell
            from_end = _route(back_stamp, end_base, cell, pw)  # sweep[-1] .. cell
            here = stretch(turned, when - 1, when + 1, move_seconds, turn_seconds)
            for forward in (True, False):
                # Out to one end of the sweep, along it, back from the other.
                out_route = from_start if forward else from_end
                back_route = from_end if forward else from_start
                out_moves, out_turns, _, out_last = leg(path[when - 1], out_route, True, -1)
                back_moves, back_turns, back_first, _ = leg(-1, back_route, False, path[when + 1])
                # Backwards, the sweep's first step is its last one reversed.
                into = first_step if forward else -last_step
                out_of = last_step if forward else -first_step
                joined = joining_turns(out_last, back_first, sweep_moves, into, out_of)
                driven = out_moves + sweep_moves + back_moves
                turns = out_turns + sweep_turns + back_turns + joined
                extra = driven * move_seconds + turns * turn_seconds - here
                if not have_best or extra < best_extra:
                    have_best = True
                    best_extra, best_when, best_forward = extra, when, forward
                    best_out, best_back = out_route, back_route
        bridge_at = 0
        bridge_length = 1
        if has_next:
            # The bridge may be no longer than what leaves the move a saving.
            longest = math.floor(
                (old_cost - best_extra - fewest * turn_seconds) / move_seconds - joins
            )
            if longest < bridge_floor:
                continue
            bridge_at, pool, pool_length, buckets = _connect(
                passable, bridge_stamp, buckets, known, pool, pool_length,
                path[before], longest, path[rejoin], pw, size, counters,
            )  # fmt: skip
            if bridge_at < 0:
                continue
            bridge_length = pool[bridge_at - 1]
        # What the stretch round the trips costs after the move.
        after = np.empty(before - outer + bridge_length + has_tail, dtype=np.int64)
        copy_run(after, 0, path, outer, before - outer)
        if has_next:
            copy_run(after, before - outer, pool, bridge_at, bridge_length)
        else:
            after[before - outer] = path[before]
        if has_tail:
            after[-1] = path[rejoin + 1]
        saved = old_cost - drive_cost(after, move_seconds, turn_seconds)
        if not best_extra < saved:
            continue
        if moves == gains.size:
            gains = np.concatenate((gains, np.empty(moves, dtype=np.float64)))
            places = np.concatenate((places, np.empty((moves, 7), dtype=np.int64)))
        gains[moves] = saved - best_extra
        # The bridge's inner cells, then the detour: the leg out (from the
        # insertion point, not included, to the sweep), the sweep, the leg back.
        inner_at = found_length
        for k in range(1, bridge_length - 1):
            found = push(found, found_length, after[before - outer + k])
            found_length += 1
        detour_at = found_length
        for k in range(best_out.size - 2, -1, -1):
            found = push(found, found_length, best_out[k])
            found_length += 1
        if best_forward:
            for k in range(arrive + 1, end + 1):
                found = push(found, found_length, path[k])
                found_length += 1
        else:
            for k in range(end - 1, arrive - 1, -1):
                found = push(found, found_length, path[k])
                found_length += 1
        for k in range(1, best_back.size):
            found = push(found, found_length, best_back[k])
            found_length += 1
        places[moves, 0] = before
        places[moves, 1] = rejoin
        places[moves, 2] = best_when
        places[moves, 3] = inner_at
        places[moves, 4] = detour_at - inner_at
        places[moves, 5] = detour_at
        places[moves, 6] = found_length - detour_at
        moves += 1
    for k in range(count):
        first_pass[path[k]] = -1  # as it was, for the next round
    if moves == 0:
        return path, np.empty(0, dtype=np.int64), -1, pool, pool_length
    improved, changed, changes = _make_moves(path, gains[:moves], places[:moves], found)
    return improved, changed, changes, pool, pool_length


@inner_kernel
def _next_base(stamp: np.ndarray, counters: np.ndarray, slot: int, span: int) -> int:
    """The base of the next search on ``stamp``, whose stamps reach ``span`` past it.

    A search that would pass the stamps' range starts again from 0 on a
    cleared array, which reads as the same: every stamp at or under the base.
    """
    base: int = counters[slot]
    if base + span > _STAMP_LIMIT:
        stamp[:] = 0
        base = 0
    counters[slot] = base + span
    return base


@inner_kernel
def _connect(
    passable: np.ndarray,
    stamp: np.ndarray,
    buckets: tuple[np.ndarray, np.ndarray],
    known: Dict,
    pool: np.ndarray,
    pool_length: int,
    origin: int,
    longest: int,
    goal: int,
    pw: int,
    size: int,
    counters: np.ndarray,
) -> tuple[int, np.ndarray, int, tuple[np.ndarray, np.ndarray]]:
    """A shortest path from ``origin`` to ``goal`` of at most ``longest`` moves, remembered.

    Returns the offset of its cells in ``pool`` (its length just before
    them), or -1 when there is none, and the pool and the A* buckets (grown,
    maybe).
    """
    key = origin * size + goal
    if key in known:
        remembered = known[key]
        if remembered >= 0:
            if pool[remembered] <= longest + 1:
                return remembered + 1, pool, pool_length, buckets
            return -1, pool, pool_length, buckets
        if -1 - remembered >= longest:
            return -1, pool, pool_length, buckets
    base = _next_base(stamp, counters, _BRIDGE_BASE, longest + 4)
    reached, expanded, current, later = _astar(
        passable, stamp, buckets[0], buckets[1], origin, longest, goal, base, pw
    )
    counters[_REACHED] += expanded
    buckets = (current, later)
    if not reached:
        known[key] = -1 - longest
        return -1, pool, pool_length, buckets
    bridge = _route(stamp, base, goal, pw)
    known[key] = pool_length
    pool = push(pool, pool_length, bridge.size)
    pool_length += 1
    for cell in bridge:
        pool = push(pool, pool_length, cell)
        pool_length += 1
    return known[key] + 1, pool, pool_length, buckets


@inner_kernel
def _make_moves(
    path: np.ndarray, gains: np.ndarray, places: np.ndarray, found: np.ndarray
) -> tuple[np.ndarray, np.ndarray, int]:
    """The moves that save most first, each where no move made touches the path.

    ``places`` as :func:`_improve_round` fills it.  Returns the new path and
    the cells round every move found, made or not (one not made may be worth
    making once its neighbour has been), and round every move made.
    """
    count = path.size
    last = count - 1
    order = np.argsort(-gains, kind="mergesort")
    changed = np.empty(64, dtype=np.int64)
    changes = 0
    for move in order:
        before, rejoin, detour_at, detour_length = (
            places[move, 0], places[move, 1], places[move, 5], places[move, 6]
        )  # fmt: skip
        changed = push(changed, changes, path[before])
        changes += 1
        changed = push(changed, changes, path[min(rejoin, last)])
        changes += 1
        for k in range(detour_at, detour_at + detour_length):
            changed = push(changed, changes, found[k])
            changes += 1
    locked = np.zeros(count + 2, dtype=np.bool_)
    # The moves made, each at two places of the path as one sort key
    # ``(index * 2 * moves + move) * 2 + kind``: kind 0 for a bridge from
    # the index, 1 for a detour after it.
    made_at = np.empty(2 * order.size, dtype=np.int64)
    made = 0
    grown = 0
    for move in order:
        before, rejoin, when = places[move, 0], places[move, 1], places[move, 2]
        span_start, span_stop = max(before - 1, 0), rejoin + 2
        if locked[span_start:span_stop].any() or locked[when - 1 : when + 2].any():
            continue
        if span_start <= when < span_stop:
            continue
        locked[span_start:span_stop] = True
        locked[when - 1 : when + 2] = True
        made_at[made] = ((before + 1) * 2 * order.size + move) * 2
        made_at[made + 1] = (when * 2 * order.size + move) * 2 + 1
        made += 2
        grown += places[move, 6] + places[move, 4] - (rejoin - before - 1)
        for k in range(when - 1, when + 2):
            changed = push(changed, changes, path[k])
            changes += 1
        for k in range(places[move, 3], places[move, 3] + places[move, 4]):
            changed = push(changed, changes, found[k])
            changes += 1
    # The path again, a stretch at a time between the places that change.
    improved = np.empty(count + grown, dtype=np.int64)
    length = 0
    index = 0
    for key in np.sort(made_at[:made]):
        at, move = divmod(key // 2, 2 * order.size)
        if key % 2 == 0:
            for k in range(index, at):
                improved[length] = path[k]
                length += 1
            index = places[move, 1]
            for k in range(places[move, 3], places[move, 3] + places[move, 4]):
                improved[length] = found[k]
                length += 1
        else:
            for k in range(index, at + 1):
                improved[length] = path[k]
                length += 1
            for k in range(places[move, 5], places[move, 5] + places[move, 6]):
                improved[length] = found[k]
                length += 1
            index = at + 1
    for k in range(index, count):
        improved[length] = path[k]
        length += 1
    return improved[:length], changed, changes
