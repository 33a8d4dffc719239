"""The drive planner before it was compiled (the tests' oracle).

The project's turn-aware coverage planner: lanes, pockets first, orientation by drive time.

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
* **Sweep direction.** The lanes run south-north in one plan, east-west in
  another, and turn with the corridor in a third.
* **The other planners in the running.** The boustrophedon, wavefront and
  C-cost paths (with the same direction order) are planned too: on a robot
  that turns quickly, or a narrow cluttered map, a path with fewer moves
  beats lanes.  The robot model picks the best sweep and the best of those
  three; the improvement pass works on the better of the two (on both when
  the other leads, as the pass gains more on lanes), so the plan never
  takes longer to drive than any other complete planner's.
* **Stretches driven backwards** where that saves turns (a 2-opt move on the
  walk, :func:`reverse_for_turns`), after the improvement pass.

Time O(cells + cells searched) per path tried, all on one flat Python list.
"""

from __future__ import annotations

import math
from functools import partial
from itertools import pairwise

import numpy as np

from ccpp_tui.planner import flat as compiled_flat
from ccpp_tui.planner.metrics import RobotModel
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT
from ccpp_tui.planner.stepping import PathPlanner, move_codes
from tests.planner.oracles.boustrophedon import boustrophedon_path
from tests.planner.oracles.ccost import PythonCCostPlanner as CCostPlanner
from tests.planner.oracles.flat import BLOCKED, COVERED, FREE, FlatMap
from tests.planner.oracles.wavefront import wavefront_path


class PythonDrivePlanner(PathPlanner):
    """Lane sweeps with pockets first, or another planner's path: the least drive time, improved."""

    def compute_path(self, product: compiled_flat.FlatMap, origin: int) -> list[int]:
        flat = FlatMap(product.grid, (product.initial == COVERED)[1:-1, 1:-1])
        path = self._compute_path(flat, origin)
        product.searched += flat.searched
        return path

    def _compute_path(self, flat: FlatMap, origin: int) -> list[int]:
        robot = self.robot
        # The first sweep learns how many cells there are to cover; the others
        # stop when they have, without a last search through the whole map.
        # The first stops so too when every free cell is reachable (most maps).
        free = flat.initial == FREE
        to_cover = int(np.count_nonzero(free)) - int(free.flat[origin])
        sweeps = []
        for sweep in SWEEPS:
            flat.restore()
            path, to_cover = lane_sweep(flat, origin, sweep, to_cover)
            sweeps.append(path)
        # The other complete planners' paths: on a robot that turns quickly
        # (or a map where lanes do not pay) a path with fewer moves wins.
        others = []
        for baseline in (boustrophedon_path, wavefront_path, paper_path):
            flat.restore()
            others.append(baseline(flat, origin, self.order))
        seconds = partial(path_seconds, robot=robot)
        best_sweep = min(sweeps, key=seconds)
        best_other = min(others, key=seconds)
        # The improvement pass gains more on lanes than on the others: when
        # another path is ahead before it, both are improved.
        finalists = [best_sweep]
        if seconds(best_other) < seconds(best_sweep):
            finalists.append(best_other)
        return min((polish(flat, path, robot) for path in finalists), key=seconds)


def paper_path(flat: FlatMap, origin: int, order: str) -> list[int]:
    """The paper's planner's path (``ccost``) from ``origin`` in ``order``, as flat indices."""
    covered = (flat.initial == COVERED)[1:-1, 1:-1]
    planner = CCostPlanner(flat.grid, flat.cell(origin), order, covered if covered.any() else None)
    planner.run()
    xy = planner.path_xy()
    flat_path: list[int] = ((xy[:, 1] + 1) * flat.pw + xy[:, 0] + 1).tolist()
    return flat_path


def polish(flat: FlatMap, path: list[int], robot: RobotModel) -> list[int]:
    """``path`` through the improvement pass, then stretches reversed where that saves turns."""
    path = improve(flat, path, robot)
    for _ in range(REVERSE_ROUNDS):
        reversed_path = reverse_for_turns(path, flat.pw, flat.size)
        if reversed_path is path:
            break
        path = reversed_path
    return path


#: the most (i, j) pairs :func:`reverse_for_turns` weighs in one set of array operations
REVERSE_BLOCK = 1 << 20

#: rounds of :func:`reverse_for_turns`; each takes the reversals that do not overlap
REVERSE_ROUNDS = 2


def path_seconds(path: list[int], robot: RobotModel) -> float:
    """Seconds ``robot`` takes along ``path`` (flat indices), turns counted as count_turns does."""
    step = np.diff(np.asarray(path, dtype=np.intp))
    turns = np.count_nonzero(step[1:] != step[:-1]) + np.count_nonzero(step[1:] == -step[:-1])
    return robot.drive_seconds(len(path) - 1, int(turns))


#: the sweeps tried, as (lane directions, crossing directions, lanes per
#: corridor): the directions in order of preference; a sweep with lanes per
#: corridor turns its lanes, at each lane's end, along the longer of the two
#: uncovered runs through the cell
SWEEPS = (
    ("SN", "WE", False),
    ("EW", "NS", False),
    ("NS", "EW", True),
)


def lane_sweep(
    flat: FlatMap, origin: int, sweep: tuple[str, str, bool], to_cover: int
) -> tuple[list[int], int]:
    """One complete coverage path from ``origin`` with the lanes of ``sweep`` (see the module).

    ``to_cover``: the cells the path will have covered beside the origin once
    it is complete if known, or more (the free cells: then the sweep searches
    for one more when it has covered all it can reach); returns the path and
    the cells it covered beside the origin.
    """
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
    covered = 0
    heading = 0
    while True:
        if heading in (a0, a1):
            # Along a lane, straight on while no side cell is a pocket, as the
            # rules below would (the cell ahead is the heading, the one behind
            # covered, so neither is a pocket; a side cell's fourth neighbour
            # is the current cell).  Most moves are made here.
            ahead = cur + heading
            while state[ahead] == FREE:
                c = cur + p0
                if state[c] == FREE and state[c + p0] and state[c + a0] and state[c + a1]:
                    break
                c = cur + p1
                if state[c] == FREE and state[c + p1] and state[c + a0] and state[c + a1]:
                    break
                cur = ahead
                state[cur] = COVERED
                mirror[cur] = COVERED
                add(cur)
                covered += 1
                ahead = cur + heading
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
                            if covered == to_cover:
                                return path, covered
                            back = flat.nearest_uncovered(cur)
                            if not back:
                                return path, covered
                            path.extend(back[:-1])
                            target = back[-1]
                            cur = back[-2] if len(back) > 1 else cur
                            nxt = target - cur
        heading = nxt
        cur += nxt
        state[cur] = COVERED
        mirror[cur] = COVERED
        add(cur)
        covered += 1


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


class _Stamps:
    """Searches over every passable cell, one origin at a time, and the paths back.

    A reached cell's stamp is the search's base plus 1 plus its distance from
    the origin, so one list serves every search without clearing (as in
    :meth:`FlatMap.nearest_uncovered`).
    """

    def __init__(self, passable: bytearray, pw: int) -> None:
        self.passable = passable
        self.pw = pw
        self.stamp = [0] * len(passable)
        self.next_base = 0
        #: cells reached by the searches so far (the improvement pass's work)
        self.reached = 0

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


class _Distances(_Stamps):
    """Breadth-first distances from one origin at a time, within a radius."""

    def search(self, origin: int, radius: int) -> tuple[int, list[int]]:
        """Reach every cell within ``radius`` moves.

        Returns this search's base and the cells reached, nearest first.
        """
        base = self.next_base
        self.next_base = base + radius + 3
        stamp = self.stamp
        passable = self.passable
        n, s, e, w = self.pw, -self.pw, 1, -1
        stamp[origin] = base + 1
        frontier = [origin]
        reached = [origin]
        mark = base + 1
        limit = base + radius + 1
        while frontier and mark < limit:
            mark += 1
            following: list[int] = []
            push = following.append
            # Unrolled by direction, as in FlatMap.nearest_uncovered.
            for cell in frontier:
                c = cell + n
                if passable[c] and stamp[c] <= base:
                    stamp[c] = mark
                    push(c)
                c = cell + s
                if passable[c] and stamp[c] <= base:
                    stamp[c] = mark
                    push(c)
                c = cell + e
                if passable[c] and stamp[c] <= base:
                    stamp[c] = mark
                    push(c)
                c = cell + w
                if passable[c] and stamp[c] <= base:
                    stamp[c] = mark
                    push(c)
            reached += following
            self.reached += len(following)
            frontier = following
        return base, reached


class _Bridges(_Stamps):
    """Shortest paths between two cells over every passable cell, one search at a time.

    A* (Hart, Nilsson and Raphael, 1968) with the grid distance to the goal as
    its estimate: every move changes the estimated length ``f`` (moves so far
    plus grid distance left) by 0 or 2, so the open cells sit in two buckets,
    ``f`` and ``f + 2``, and no heap is needed.  The search finishes the
    bucket of the goal's distance, so that every cell on a shortest path holds
    its exact distance from the origin and :meth:`route` walks back the same
    path as after a breadth-first search, in O(cells within the bounding
    region of the shortest paths) instead of O(distance squared).

    The passable cells never change, so :meth:`connect` remembers each
    answer: a later round of the improvement pass asks for many of the same
    bridges again.
    """

    def __init__(self, passable: bytearray, pw: int) -> None:
        super().__init__(passable, pw)
        #: (origin, goal) -> the bridge found, or the longest length searched in vain
        self.known: dict[tuple[int, int], list[int] | int] = {}

    def connect(self, origin: int, longest: int, goal: int) -> list[int] | None:
        """A shortest path from ``origin`` to ``goal`` (both included) of at most ``longest`` moves.

        ``None`` when there is none.
        """
        known = self.known.get((origin, goal))
        if isinstance(known, list):
            return known if len(known) <= longest + 1 else None
        if known is not None and known >= longest:
            return None
        base = self.search(origin, longest, goal)
        if base < 0:
            self.known[origin, goal] = longest
            return None
        bridge = self.route(base, goal)
        self.known[origin, goal] = bridge
        return bridge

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
    passable = bytearray((flat.initial.ravel() != BLOCKED).tobytes())
    precovered = (flat.initial == COVERED).ravel()
    near_start = _Distances(passable, flat.pw)
    near_end = _Distances(passable, flat.pw)
    bridges = _Bridges(passable, flat.pw)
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
    searches: tuple[_Distances, _Distances, _Bridges],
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
            nearest = near_start.stamp[passes[0]] - start_base - 1
            back_radius = min(radius, math.ceil(legs) - 1 - nearest)
            if back_radius <= 0:
                continue
            end_base = near_end.search(sweep[-1], back_radius)[0]
        start_stamp = near_start.stamp
        end_stamp = end_search.stamp
        options = []
        for cell in passes:
            back = end_stamp[cell] - end_base - 1
            if back >= 0:
                options.append((start_stamp[cell] - start_base - 1 + back, passed_at[cell]))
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


def _quarter_turns(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Quarter turns between steps, element by element (flat offsets; 0: no step)."""
    turned = np.asarray((before != after) & (before != 0) & (after != 0))
    quarters: np.ndarray = turned.astype(np.int8) + (turned & (after == -before))
    return quarters


def reverse_for_turns(path: list[int], pw: int, size: int) -> list[int]:
    """``path`` with stretches driven backwards where that saves turns (2-opt on the walk).

    Driving ``path[i+1..j]`` backwards keeps every move and every turn
    inside the stretch, and is possible when ``path[j]`` is next to
    ``path[i]`` and ``path[i+1]`` next to ``path[j+1]`` (or ``j`` ends the
    path): only the turns at the four cells round its ends change.  One
    round, in numpy, over every ``i`` with ``j`` the first and the last pass
    of each neighbour of ``path[i]`` (``size``: the flat map's cells); of
    the reversals that save turns, the shortest are taken first, where they
    do not overlap.  Returns ``path`` itself when none saves a turn.
    """
    count = len(path)
    last = count - 1
    if count < 5:
        return path
    # int32 (a flat map holds under 2**31 cells): the arrays below are a few
    # times the path's length, and half the bytes make them quicker.
    cells = np.asarray(path, dtype=np.int32)
    # step[k]: the move onto path[k]; 0 before the start and after the end,
    # so that the turns round a stretch that ends the path count none there.
    step = np.zeros(count + 2, dtype=np.int32)
    step[1:count] = np.diff(cells)
    # Where the path first and last passes each cell (-1: never).
    first_pass = np.full(size, -1, dtype=np.int32)
    first_pass[cells[::-1]] = np.arange(last, -1, -1, dtype=np.int32)
    last_pass = np.full(size, -1, dtype=np.int32)
    last_pass[cells] = np.arange(count, dtype=np.int32)
    # Every (i, j): j the first or the last pass of a neighbour of path[i],
    # as many of the eight (neighbour, pass) cases at once as keep the arrays
    # within REVERSE_BLOCK entries (numpy's cost per call rules short paths).
    cases = [(offset, passes) for offset in (pw, -pw, 1, -1) for passes in (first_pass, last_pass)]
    everywhere = np.arange(last - 2, dtype=np.int32)
    together = max(1, REVERSE_BLOCK // len(everywhere))
    found: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for first in range(0, len(cases), together):
        group = cases[first : first + together]
        j = np.concatenate([passes[cells[:-3] + offset] for offset, passes in group])
        i = np.tile(everywhere, len(group))
        offsets = np.array([offset for offset, _ in group], dtype=np.int32)
        into_j = np.repeat(offsets, len(everywhere))
        ok = j > i + 2
        i, j, into_j = i[ok], j[ok], into_j[ok]
        b = cells[i + 1]
        after = cells[np.minimum(j + 1, last)]
        ends = j == last
        distance = np.abs(after - b)
        ok = ends | (distance == 1) | (distance == pw)
        i, j, into_j, b, after, ends = i[ok], j[ok], into_j[ok], b[ok], after[ok], ends[ok]
        out_b = np.where(ends, 0, after - b)
        old = (
            _quarter_turns(step[i], step[i + 1])
            + _quarter_turns(step[i + 1], step[i + 2])
            + _quarter_turns(step[j], step[j + 1])
            + _quarter_turns(step[j + 1], step[j + 2])
        )
        new = (
            _quarter_turns(step[i], into_j)
            + _quarter_turns(into_j, -step[j])
            + _quarter_turns(-step[i + 2], out_b)
            + _quarter_turns(out_b, step[j + 2])
        )
        keep = old > new
        found.append((i[keep], j[keep], (old - new)[keep]))
    starts = np.concatenate([starts for starts, _, _ in found])
    if not starts.size:
        return path
    ends_at = np.concatenate([ends for _, ends, _ in found])
    saved = np.concatenate([gains for _, _, gains in found])
    shortest = np.lexsort((-saved, ends_at - starts))
    locked = bytearray(count + 1)
    reversed_path = path[:]
    for before, end in zip(starts[shortest].tolist(), ends_at[shortest].tolist(), strict=True):
        if locked[before : end + 2].count(1):
            continue
        locked[before : end + 2] = b"\x01" * (end + 2 - before)
        reversed_path[before + 1 : end + 1] = path[before + 1 : end + 1][::-1]
    return reversed_path
