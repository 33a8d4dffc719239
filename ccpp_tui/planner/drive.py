"""The project's turn-aware coverage planner: lanes, pockets first, orientation by drive time.

A robot that stops to turn pays for every heading change (``RobotModel``:
``cell_size / speed`` per move plus ``turn_seconds`` per 90 degree turn).
The C-cost rule of Gajjar et al. (IEEE RTEICT 2017) keeps revisits low by
covering the cells that close off area first, but turns at almost every
move; a boustrophedon sweep (Choset, "Coverage of known spaces: the
boustrophedon cellular decomposition", Autonomous Robots 9, 2000; on grids,
BA* of Viet et al., 2013) turns only at the ends of its lanes but leaves
pockets behind that cost a backtrack each.  This planner takes from both:

* **Lanes.** Keep the heading while the lane goes on; at its end take the
  lane axis again (the first of its two directions that is open), and move
  across only when neither is, to the side with the higher C-cost (section
  IV's rule: the side closer to walls and covered ground), or straight on
  when the costs tie.
* **Pockets first.** A neighbour whose four neighbours are all walls or
  covered is a pocket: passing it by means a backtrack to it later, so it is
  taken at once (the C-cost rule's cost-8 cell), for two moves and a reversal.
* **Backtracking** (section V): breadth-first over covered cells to the
  nearest uncovered cell, first found on the nearest level; the path back is
  walked from the target preferring to keep the direction, so of all the
  shortest paths it takes one with few turns.
* **Sweep direction.** The lanes run north-south in one plan and east-west in
  another; the robot model decides which one is returned, so a robot that
  turns fast and one that turns slowly get the plan that suits each.

Time O(cells + cells searched) per orientation, both in one flat Python list.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from functools import partial
from itertools import pairwise

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ccpp_tui.planner.flat import BLOCKED, COVERED, FREE, FlatMap
from ccpp_tui.planner.metrics import RobotModel, count_turns
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT
from ccpp_tui.planner.stepping import PathPlanner, move_codes


class DrivePlanner(PathPlanner):
    """Lane sweeps that take pockets first; the orientation with the least drive time."""

    def compute_path(self, flat: FlatMap, origin: int) -> list[int]:
        best: list[int] = []
        best_seconds = float("inf")
        for sweep in SWEEPS:
            flat.restore()
            path = lane_sweep(flat, origin, sweep)
            seconds = self.robot.drive_seconds(len(path) - 1, count_turns(flat.path_xy(path)))
            if seconds < best_seconds:
                best, best_seconds = path, seconds
        return improve(flat, best, self.robot)


#: the sweeps tried, as (lane directions, crossing directions, lanes per
#: corridor): the directions in order of preference; a sweep with lanes per
#: corridor turns its lanes, at each lane's end, along the longer of the two
#: uncovered runs through the cell
SWEEPS = (
    ("NS", "EW", False),
    ("SN", "WE", False),
    ("EW", "NS", False),
    ("WE", "SN", False),
    ("NS", "EW", True),
)


def lane_sweep(flat: FlatMap, origin: int, sweep: tuple[str, str, bool]) -> list[int]:
    """One complete coverage path from ``origin`` with the lanes of ``sweep`` (see the module)."""
    state = flat.state
    mirror = flat.mirror
    pw = flat.pw
    ring = tuple(dy * pw + dx for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy)
    lanes, crossing, per_corridor = sweep
    a0, a1, p0, p1 = flat.offsets(lanes + crossing)
    turned = flat.offsets(crossing + lanes)
    n, s, e, w = pw, -pw, 1, -1
    state[origin] = COVERED
    mirror[origin] = COVERED
    path = [origin]
    add = path.append
    cur = origin
    heading = 0
    while True:
        # Pockets first: a free neighbour walled in on all four sides (states
        # other than FREE are truthy).  Unrolled: this runs once per move.
        c = cur + a0
        if (
            state[c] == FREE
            and a0 != heading
            and state[c + n]
            and state[c + s]
            and state[c + e]
            and state[c + w]
        ):
            nxt = a0
        else:
            c = cur + a1
            if (
                state[c] == FREE
                and a1 != heading
                and state[c + n]
                and state[c + s]
                and state[c + e]
                and state[c + w]
            ):
                nxt = a1
            else:
                c = cur + p0
                if (
                    state[c] == FREE
                    and p0 != heading
                    and state[c + n]
                    and state[c + s]
                    and state[c + e]
                    and state[c + w]
                ):
                    nxt = p0
                else:
                    c = cur + p1
                    if (
                        state[c] == FREE
                        and p1 != heading
                        and state[c + n]
                        and state[c + s]
                        and state[c + e]
                        and state[c + w]
                    ):
                        nxt = p1
                    elif heading in (a0, a1) and state[cur + heading] == FREE:
                        nxt = heading
                    elif per_corridor and _run(state, cur, p0) + _run(state, cur, p1) > _run(
                        state, cur, a0
                    ) + _run(state, cur, a1):
                        # A lane ends where the corridor turns: turn the lanes with it.
                        (a0, a1, p0, p1), turned = turned, (a0, a1, p0, p1)
                        nxt = a0 if state[cur + a0] == FREE else a1
                    elif state[cur + a0] == FREE:
                        nxt = a0
                    elif state[cur + a1] == FREE:
                        nxt = a1
                    else:
                        open0 = state[cur + p0] == FREE
                        open1 = state[cur + p1] == FREE
                        if open0 and open1:
                            # Across to the side that closes off more (section IV).
                            cost0 = _closed(state, cur + p0, ring)
                            cost1 = _closed(state, cur + p1, ring)
                            if cost0 == cost1 and heading in (p0, p1):
                                nxt = heading
                            else:
                                nxt = p0 if cost0 >= cost1 else p1
                        elif open0:
                            nxt = p0
                        elif open1:
                            nxt = p1
                        else:
                            back = flat.nearest_uncovered(cur)
                            if not back:
                                return path
                            path.extend(back[:-1])
                            target = back[-1]
                            cur = back[-2] if len(back) > 1 else cur
                            nxt = target - cur
        heading = nxt
        cur += nxt
        state[cur] = COVERED
        mirror[cur] = COVERED
        add(cur)


def _run(state: list[int], cell: int, step: int) -> int:
    """Uncovered cells in a row from ``cell`` (not counted) in the direction ``step``."""
    count = 0
    cell += step
    while state[cell] == FREE:
        count += 1
        cell += step
    return count


def _closed(state: list[int], cell: int, ring: tuple[int, ...]) -> int:
    """Section II's C-cost of ``cell``: its 8 neighbours that are walls or covered."""
    return sum(1 for offset in ring if state[cell + offset])


class _Bridges:
    """Shortest paths between two cells over every passable cell, one search at a time.

    A* (Hart, Nilsson and Raphael, 1968) with the grid distance to the goal as
    its estimate: every move changes the estimated length ``f`` (moves so far
    plus grid distance left) by 0 or 2, so the open cells sit in two buckets,
    ``f`` and ``f + 2``, and no heap is needed.  The search finishes the
    bucket of the goal's distance, so that every cell on a shortest path holds
    its exact distance from the origin and :meth:`route` walks back the same
    path as after a breadth-first search, in O(cells within the bounding
    region of the shortest paths) instead of O(distance squared).  A reached
    cell's stamp is the search's base plus 1 plus its distance so far, so one
    list serves every search without clearing.
    """

    def __init__(self, passable: bytearray, pw: int) -> None:
        self.passable = passable
        self.pw = pw
        self.stamp = [0] * len(passable)
        self.next_base = 0
        #: cells expanded by the searches so far (the improvement pass's work)
        self.reached = 0

    def search(self, origin: int, longest: int, goal: int) -> int:
        """Search from ``origin`` to ``goal`` for a path of at most ``longest`` moves.

        Returns the search's base (for :meth:`route`), or -1 when there is no such path.
        """
        base = self.next_base
        self.next_base = base + longest + 4
        stamp = self.stamp
        passable = self.passable
        pw = self.pw
        goal_row, goal_col = divmod(goal, pw)
        row, col = divmod(origin, pw)
        estimate = abs(row - goal_row) + abs(col - goal_col)
        stamp[origin] = base + 1
        current = [origin]
        later: list[int] = []
        expanded = 0
        while current and estimate <= longest:
            while current:
                cell = current.pop()
                moves = stamp[cell] - base
                row, col = divmod(cell, pw)
                if moves + abs(row - goal_row) + abs(col - goal_col) - 1 != estimate:
                    continue  # reached again by a shorter way, and expanded then
                expanded += 1
                mark = base + moves + 1
                # Unrolled by direction; a move towards the goal keeps the estimate.
                c = cell + pw
                if passable[c] and (stamp[c] <= base or stamp[c] > mark):
                    stamp[c] = mark
                    (current if row < goal_row else later).append(c)
                c = cell - pw
                if passable[c] and (stamp[c] <= base or stamp[c] > mark):
                    stamp[c] = mark
                    (current if row > goal_row else later).append(c)
                c = cell + 1
                if passable[c] and (stamp[c] <= base or stamp[c] > mark):
                    stamp[c] = mark
                    (current if col < goal_col else later).append(c)
                c = cell - 1
                if passable[c] and (stamp[c] <= base or stamp[c] > mark):
                    stamp[c] = mark
                    (current if col > goal_col else later).append(c)
            if base < stamp[goal] <= base + 1 + estimate:
                self.reached += expanded
                return base
            estimate += 2
            current, later = later, []
        self.reached += expanded
        return -1

    def route(self, base: int, cell: int) -> list[int]:
        """A shortest path from the search's origin to ``cell``, both included, few turns."""
        stamp = self.stamp
        pw = self.pw
        path = [cell]
        step = 0
        for down in range(stamp[cell] - 1, base, -1):
            if step and stamp[cell - step] == down:
                cell -= step
            else:
                for step in (pw, -pw, 1, -1):
                    if stamp[cell - step] == down:
                        cell -= step
                        break
            path.append(cell)
        path.reverse()
        return path


#: improvement rounds over a finished path; later rounds find little
IMPROVE_ROUNDS = 3

#: cells the improvement pass's bridge searches may reach per move of the path, each round
IMPROVE_WORK = 20

#: how far (in moves) from a sweep's ends an earlier pass of the path is looked for
INSERT_RADIUS = 10

#: earlier passes, nearest first, tried as insertion points per sweep
INSERT_TRIES = 4

#: sweeps whose neighbourhoods are searched in one go (bounds the arrays to a few MB)
NEAR_CHUNK = 1024

#: a window cell no search reached
_UNREACHED = 255


class _NearPasses:
    """Breadth-first distances within :data:`INSERT_RADIUS` of many cells at once, in numpy.

    A cell within ``R`` moves of an origin lies in the square of side ``2R + 1``
    round it, so each search runs on its own window of the map, and all the
    windows of a round's sweeps run level by level as one array: ``R`` levels of
    four shifted ORs instead of a Python loop per reached cell.  The windows
    have one more ring that no search reaches, so a walk back through a window
    never steps off it.
    """

    def __init__(self, passable: np.ndarray, pw: int) -> None:
        """``passable``: the padded map as a (rows, pw) bool array."""
        self.pw = pw
        self.half = INSERT_RADIUS + 1
        self.side = 2 * self.half + 1
        self._open = sliding_window_view(
            np.pad(passable, self.half, constant_values=False), (self.side, self.side)
        )

    def distances(self, origins: np.ndarray) -> np.ndarray:
        """(len(origins), side, side) moves from each origin (window centre); 255 beyond ``R``."""
        rows, cols = np.divmod(origins, self.pw)
        passable = self._open[rows, cols]
        h = self.half
        distance = np.full(passable.shape, _UNREACHED, dtype=np.uint8)
        distance[:, h, h] = 0
        reached = np.zeros_like(passable)
        reached[:, h, h] = True
        grow = np.empty_like(passable)
        for level in range(1, INSERT_RADIUS + 1):
            grow[:] = False
            grow[:, 1:] |= reached[:, :-1]
            grow[:, :-1] |= reached[:, 1:]
            grow[:, :, 1:] |= reached[:, :, :-1]
            grow[:, :, :-1] |= reached[:, :, 1:]
            grow &= passable
            grow &= ~reached
            distance[grow] = level
            reached |= grow
        return distance

    def passes(
        self,
        starts: np.ndarray,
        ends: np.ndarray,
        reaches: np.ndarray,
        latest: np.ndarray,
        first_pass: np.ndarray,
    ) -> Iterator[tuple[list[int], Callable[[int], list[int]], Callable[[int], list[int]]]]:
        """Per sweep (first cell ``starts[k]``, last ``ends[k]``): its insertion points.

        The earlier passes of the path (indices below ``latest[k]``, from
        ``first_pass``) within ``reaches[k]`` moves of both ends, fewest moves
        out and back first, then earliest; at most :data:`INSERT_TRIES`.  With
        them come two functions that give a shortest path with few turns from
        the sweep's first cell, and from its last, to a cell of the map.
        """
        h = self.half
        side = self.side
        padded_pass = np.pad(first_pass.reshape(-1, self.pw), h, constant_values=-1)
        passed_windows = sliding_window_view(padded_pass, (side, side))
        order = int(first_pass.max()) + 1  # above every path index: keys sort by moves first
        no_option = np.iinfo(np.int64).max
        span = np.arange(side)
        for chunk in range(0, len(starts), NEAR_CHUNK):
            part = slice(chunk, chunk + NEAR_CHUNK)
            chunk_starts = starts[part]
            chunk_ends = ends[part]
            from_start = self.distances(chunk_starts)
            from_end = self.distances(chunk_ends)
            start_rows, start_cols = np.divmod(chunk_starts, self.pw)
            end_rows, end_cols = np.divmod(chunk_ends, self.pw)
            # The end's distances on the start's window.
            rows = span[None, :, None] + (start_rows - end_rows)[:, None, None]
            cols = span[None, None, :] + (start_cols - end_cols)[:, None, None]
            inside = (rows >= 0) & (rows < side) & (cols >= 0) & (cols < side)
            back = from_end[
                np.arange(len(chunk_starts))[:, None, None],
                np.clip(rows, 0, side - 1),
                np.clip(cols, 0, side - 1),
            ]
            back[~inside] = _UNREACHED
            passed = passed_windows[start_rows, start_cols]
            reach = reaches[part][:, None, None]
            usable = (
                (from_start <= reach)
                & (back <= reach)
                & (passed > 0)
                & (passed < latest[part][:, None, None])
            )
            key = (from_start.astype(np.int64) + back) * order + passed
            key[~usable] = no_option
            key = key.reshape(len(chunk_starts), -1)
            best = np.sort(np.partition(key, INSERT_TRIES - 1, axis=1)[:, :INSERT_TRIES], axis=1)
            for number, keys in enumerate(best.tolist()):
                whens = [key % order for key in keys if key != no_option]
                yield (
                    whens,
                    partial(self.route, from_start[number], int(chunk_starts[number])),
                    partial(self.route, from_end[number], int(chunk_ends[number])),
                )

    def route(self, distance: np.ndarray, origin: int, cell: int) -> list[int]:
        """A shortest path from ``origin`` to ``cell``, both included, few turns.

        Walked back from ``cell`` a level lower at each step, straight on where
        it can be, then in the order south, north, west, east (as
        :meth:`FlatMap.nearest_uncovered`).
        """
        levels = distance.ravel().tolist()
        pw = self.pw
        side = self.side
        origin_row, origin_col = divmod(origin, pw)
        row, col = divmod(cell, pw)
        at = (row - origin_row + self.half) * side + col - origin_col + self.half
        path = [cell]
        step = 0
        move = 0
        for down in range(levels[at] - 1, -1, -1):
            if step and levels[at - step] == down:
                at -= step
                cell -= move
            else:
                for step, move in ((side, pw), (-side, -pw), (1, 1), (-1, -1)):
                    if levels[at - step] == down:
                        at -= step
                        cell -= move
                        break
            path.append(cell)
        path.reverse()
        return path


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
    """
    move_seconds = robot.cell_size / robot.speed
    turn_seconds = robot.turn_seconds
    passable = flat.initial != BLOCKED
    precovered = (flat.initial == COVERED).ravel()
    near = _NearPasses(passable, flat.pw)
    bridges = _Bridges(bytearray(passable.tobytes()), flat.pw)
    for _ in range(IMPROVE_ROUNDS):
        improved = _improve_once(path, precovered, near, bridges, move_seconds, turn_seconds)
        if improved is None:
            break
        path = improved
    return path


def _improve_once(
    path: list[int],
    precovered: np.ndarray,
    near: _NearPasses,
    bridges: _Bridges,
    move_seconds: float,
    turn_seconds: float,
) -> list[int] | None:
    """One round of :func:`improve`; ``None`` when nothing was worth moving."""
    cost = partial(drive_cost, move_seconds=move_seconds, turn_seconds=turn_seconds)
    pw = bridges.pw
    flat_path = np.asarray(path, dtype=np.intp)
    codes = np.frombuffer(move_codes(flat_path, precovered), dtype=np.uint8)
    revisit = codes == BACK_REVISIT
    trip_starts = np.flatnonzero(revisit & ~np.r_[False, revisit[:-1]]).tolist()
    arrivals = np.flatnonzero(codes == BACK_ARRIVE).tolist()
    first_pass = np.full(len(precovered), -1, dtype=np.intp)
    first_pass[flat_path[::-1]] = np.arange(len(path) - 1, -1, -1)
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
    # First the trips whose sweep could gain by moving, from the path alone:
    # (before, arrive, end, rejoin, outer, old cost, bridge floor, reach).
    trips = []
    for number, (begin, arrive) in enumerate(zip(trip_starts, arrivals, strict=True)):
        before = begin - 1  # where the sweep before the trip ends
        has_next = number + 1 < len(trip_starts)
        end = trip_starts[number + 1] - 1 if has_next else last  # the sweep is path[arrive..end]
        rejoin = arrivals[number + 1] if has_next else last + 1
        outer = max(before - 1, 0)
        old_cost = stretch(outer, min(rejoin + 1, last))
        # A bridge is at least as long as the grid distance: the most the move can save.
        bridge_floor = 0
        if has_next:
            y0, x0 = divmod(path[before], pw)
            y1, x1 = divmod(path[rejoin], pw)
            bridge_floor = abs(x1 - x0) + abs(y1 - y0)
        reach = int((old_cost - bridge_floor * move_seconds - stretch(arrive, end)) / move_seconds)
        if reach > 0:
            trips.append(
                (before, arrive, end, rejoin, outer, old_cost, bridge_floor, min(reach, INSERT_RADIUS))
            )
    if not trips:
        return None
    starts = np.array([path[trip[1]] for trip in trips], dtype=np.intp)
    ends = np.array([path[trip[2]] for trip in trips], dtype=np.intp)
    reaches = np.array([trip[7] for trip in trips], dtype=np.intp)
    latest = np.array([trip[0] - 1 for trip in trips], dtype=np.intp)
    moves = []
    # The bridges' searches may reach IMPROVE_WORK cells per move of the path in a
    # round; on a cluttered map with a trip every few moves that bounds the round's time.
    budget = bridges.reached + IMPROVE_WORK * len(path)
    for number, (passes, start_routes, end_routes) in enumerate(
        near.passes(starts, ends, reaches, latest, first_pass)
    ):
        if bridges.reached > budget:
            break
        if not passes:
            continue
        before, arrive, end, rejoin, outer, old_cost, bridge_floor, _ = trips[number]
        has_next = rejoin <= last
        sweep = path[arrive : end + 1]
        best = None
        for when in passes:
            cell = path[when]
            out_to_start = start_routes(cell)[::-1]
            end_to_back = end_routes(cell)
            for detour in (
                out_to_start[1:] + sweep[1:] + end_to_back[1:],
                end_to_back[::-1][1:] + sweep[::-1][1:] + out_to_start[::-1][1:],
            ):
                extra = cost([path[when - 1], cell, *detour, path[when + 1]]) - stretch(
                    when - 1, when + 1
                )
                if best is None or extra < best[0]:
                    best = (extra, when, detour)
        assert best is not None
        extra, when, detour = best
        if has_next:
            # The bridge may be no longer than what leaves the move a saving.
            longest = int((old_cost - extra) / move_seconds)
            if longest < bridge_floor:
                continue
            base = bridges.search(path[before], longest, path[rejoin])
            if base < 0:
                continue
            bridge = bridges.route(base, path[rejoin])
            tail = path[rejoin + 1 : rejoin + 2]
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
    for _, before, rejoin, bridge, when, detour in moves:
        span = slice(max(before - 1, 0), rejoin + 2)
        around = slice(when - 1, when + 2)
        if locked[span].count(1) or locked[around].count(1) or span.start <= when < span.stop:
            continue
        locked[span] = b"\x01" * len(locked[span])
        locked[around] = b"\x01\x01\x01"
        insert_at.setdefault(when, []).append(detour)
        replace_at[before + 1] = (rejoin, bridge)
    improved: list[int] = []
    index = 0
    while index <= last:
        if index in replace_at:
            index, bridge = replace_at[index]
            improved += bridge
            continue
        improved.append(path[index])
        for detour in insert_at.get(index, ()):
            improved += detour
        index += 1
    return improved
