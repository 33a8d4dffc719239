"""The C-cost planner's compiled loops: the greedy move, the cost updates and the searches.

These serve :class:`ccpp_tui.planner.ccost.CCostPlanner`, which keeps the
map as one flat array of entries ``cost + 16 * state`` padded with a wall
border (so a neighbour is ``index + offset`` with no bounds checks) and a
byte mirror of the states.  :func:`advance` is its whole move loop: section
IV's greedy move, equation 1's cost updates, and at a dead end section V's
breadth-first search to the nearest uncovered cell, fenced in when it goes
far (see :func:`_breadth_first`).  Everything works in place on arrays the
planner allocated once; the searches return their path in the planner's
backtrack queue, target first.

Entry values: free cells are below 16, covered ones from 16 to 31, blocked
ones from 32 to 47.  A search adds ``64 + 32 * d`` to each passable entry it
reaches (``d`` the index of the direction it arrived by, which replaces a
parent table) and 192 to its origin, and ``entry & 31`` takes the mark off
again; a fence adds 256.
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.flat_kernel import BLOCKED, COVERED, FREE
from ccpp_tui.planner.kernels import inner_kernel, kernel
from ccpp_tui.planner.plan import BACK_ARRIVE, BACK_REVISIT, GREEDY

__all__ = ["BLOCKED", "COVERED", "FREE", "advance", "initial_entries", "step", "step_back"]

COST_MASK = 15
COVER_TAG = 16
#: entries below this are free and uncovered; below PASSABLE_LIMIT, free or covered
FREE_LIMIT = 16
PASSABLE_LIMIT = 32
#: a search's mark for arriving by direction d is FIRST_MARK + MARK_STEP * d
FIRST_MARK = 64
MARK_STEP = 32
ORIGIN_MARK = 192
UNMARK = 31
FENCE = 256

# The planner's ``control`` array: what the kernels read and write besides the
# map, in one array so that a call from Python unboxes few arguments (each
# costs about 75 ns, a tenth of a step).  First the counters they update:
LENGTH = 0  # cells in the path
QUEUED = 1  # cells left in the backtrack queue
COVERED_CELLS = 2
SEARCHED = 3  # cells expanded by the searches
DONE = 4
COUNTERS = 5
# then what they only read: the free cells, the padded width,
FREE_COUNT = 5
PADDED_WIDTH = 6
# the search settings (see ccost.py for the values chosen), in this order,
SETTINGS = 7
NEAR_LEVELS = 0
BOUND_SLACK = 1
FRONTIER_RADIUS = 2
# the 4 move offsets in direction order and the 8 neighbours' offsets.
OFFSETS = 10
RING = 14
CONTROL_SIZE = 22

#: what :func:`step` returns when coverage is done, and when the path arrays are full
NO_MOVE = -1
PATH_FULL = -2


def scratch_size(cells: int, near_levels: int) -> int:
    """The length of the search's ``reached`` array for a map of ``cells`` padded cells.

    Every reached cell once, plus the level that a fence filters, which is
    copied once more; a level at distance k holds at most the 2k^2 + 2k + 1
    cells within L1 distance k.
    """
    return cells + 2 * near_levels * (near_levels + 1) + 1


@kernel
def advance(
    cells: np.ndarray,
    state: np.ndarray,
    path: np.ndarray,
    kinds: np.ndarray,
    queue: np.ndarray,
    reached: np.ndarray,
    found: np.ndarray,
    fence: np.ndarray,
    control: np.ndarray,
    limit: int,
) -> int:
    """Make up to ``limit`` moves (all, if negative); return how many were made.

    Stops early when ``path`` (and ``kinds``) are full, for the caller to
    grow them, or when coverage is done (``control[DONE]`` set).
    """
    counters = control
    offsets = control[OFFSETS : OFFSETS + 4]
    ring = control[RING : RING + 8]
    settings = control[SETTINGS : SETTINGS + 3]
    free_count = control[FREE_COUNT]
    pw = control[PADDED_WIDTH]
    length = counters[LENGTH]
    queued = counters[QUEUED]
    covered = counters[COVERED_CELLS]
    cur = path[length - 1]
    made = 0
    while made != limit and length < path.size:
        if queued:
            queued -= 1
            nxt = queue[queued]
            if queued:
                # Over covered ground: only the position changes.
                path[length] = nxt
                kinds[length] = BACK_REVISIT
                length += 1
                cur = nxt
                made += 1
                continue
            kinds[length] = BACK_ARRIVE
        else:
            # Section IV: the uncovered orthogonal neighbour of highest C-cost
            # (a free entry is its cost); strict ">" keeps the first in order.
            nxt = -1
            best = -1
            for d in range(4):
                c = cur + offsets[d]
                v = cells[c]
                if v < FREE_LIMIT and v > best:
                    nxt = c
                    best = v
            if nxt < 0:
                # A dead end; nothing left to cover needs no search.
                if covered == free_count:
                    counters[DONE] = 1
                    break
                queued = _search(cells, state, queue, reached, found, fence, offsets, settings,
                                 counters, cur, pw)  # fmt: skip
                if queued == 0:
                    counters[DONE] = 1
                    break
                continue
            kinds[length] = GREEDY
        path[length] = nxt
        length += 1
        # Equation 1: the new cell is covered, each neighbour's cost rises.
        cells[nxt] += COVER_TAG
        state[nxt] = COVERED
        for k in range(8):
            cells[nxt + ring[k]] += 1
        covered += 1
        cur = nxt
        made += 1
    counters[LENGTH] = length
    counters[QUEUED] = queued
    counters[COVERED_CELLS] = covered
    return made


@kernel
def step(
    cells: np.ndarray,
    state: np.ndarray,
    path: np.ndarray,
    kinds: np.ndarray,
    queue: np.ndarray,
    reached: np.ndarray,
    found: np.ndarray,
    fence: np.ndarray,
    control: np.ndarray,
) -> int:
    """One move of :func:`advance`, for the app's stepping, :func:`packed_move` of it.

    :data:`NO_MOVE` when coverage is done, :data:`PATH_FULL` when the path
    arrays must grow first.
    """
    if advance(cells, state, path, kinds, queue, reached, found, fence, control, 1) == 0:
        return NO_MOVE if control[DONE] else PATH_FULL
    return packed_move(path, kinds, cells.size, control[LENGTH] - 1)


@kernel
def step_back(
    cells: np.ndarray,
    state: np.ndarray,
    path: np.ndarray,
    kinds: np.ndarray,
    queue: np.ndarray,
    control: np.ndarray,
) -> int:
    """Undo the last move exactly: :func:`packed_move` of it, or :data:`NO_MOVE` at move 0.

    A first visit is uncovered again (its 8 neighbours' costs fall back); a
    move inside a backtrack path goes back in front of the queue, and the
    first move of a path (or a greedy one) empties the queue, so the path
    is chosen again when needed, as it was.
    """
    length = control[LENGTH]
    if length == 1:
        return NO_MOVE
    cell = path[length - 1]
    code = kinds[length - 1]
    control[LENGTH] = length - 1
    if code != GREEDY and kinds[length - 2] == BACK_REVISIT:
        queue[control[QUEUED]] = cell
        control[QUEUED] += 1
    else:
        control[QUEUED] = 0
    if code != BACK_REVISIT:
        cells[cell] -= COVER_TAG
        for k in range(8):
            cells[cell + control[RING + k]] -= 1
        state[cell] = FREE
        control[COVERED_CELLS] -= 1
    control[DONE] = 0
    return packed_move(path, kinds, cells.size, length - 1)


@inner_kernel
def packed_move(path: np.ndarray, kinds: np.ndarray, cells: int, step: int) -> int:
    """Move number ``step`` as one int, ``4 * (step * cells + cell) + kind``.

    One int for the stepping kernels to return, as boxing a tuple for Python
    would cost more than the move itself; ``cells`` is the padded map's
    size, so a path as long as the map's square still fits in 63 bits on
    any map that fits in memory.
    """
    packed: int = 4 * (step * cells + path[step]) + kinds[step]
    return packed


@inner_kernel
def _search(
    cells: np.ndarray,
    state: np.ndarray,
    queue: np.ndarray,
    reached: np.ndarray,
    found: np.ndarray,
    fence: np.ndarray,
    offsets: np.ndarray,
    settings: np.ndarray,
    counters: np.ndarray,
    origin: int,
    pw: int,
) -> int:
    """Section V: queue the shortest path to the nearest uncovered cell; return its length.

    0 when no uncovered cell is reachable.  A search that finds nothing in
    its first ``settings[NEAR_LEVELS]`` levels goes on inside a fence, and
    when the fence was too tight runs again with a wider one, then unfenced.
    """
    distance = _two_away(cells, queue, offsets, counters, origin)
    if distance:
        return distance
    fence_level = settings[NEAR_LEVELS]
    bound = 0
    while True:
        distance, fenced, fenced_bound = _breadth_first(
            cells, state, queue, reached, found, fence, offsets, settings, counters,
            origin, pw, fence_level, bound,
        )  # fmt: skip
        if not fenced or 0 < distance <= fenced_bound:
            return distance
        if distance:
            # A real path, longer than the bound: its length is an exact bound.
            fence_level, bound = 0, distance
        elif bound == 0:
            # The estimated bound was too tight.
            fence_level, bound = 0, 2 * fenced_bound
        else:
            fence_level, bound = -1, 0


@inner_kernel
def _two_away(
    cells: np.ndarray, queue: np.ndarray, offsets: np.ndarray, counters: np.ndarray, origin: int
) -> int:
    """The search's answer when an uncovered cell is two moves away: 2, or 0 for none.

    Four dead ends in five on cluttered maps are answered so (a dead end
    has no uncovered neighbour).  The two levels in the search's order,
    the first highest-cost cell kept; a cell met twice is met first from
    its search parent, so no marks are needed.
    """
    best = -1
    target = -1
    via = -1
    expanded = 1
    for i in range(4):
        step = origin + offsets[i]
        if cells[step] < PASSABLE_LIMIT:  # passable, so covered
            expanded += 1
            for j in range(4):
                cell = step + offsets[j]
                v = cells[cell]
                if v < FREE_LIMIT and v > best:
                    best = v
                    target = cell
                    via = step
    if target < 0:
        return 0
    counters[SEARCHED] += expanded
    queue[0] = target
    queue[1] = via
    return 2


@inner_kernel
def _breadth_first(
    cells: np.ndarray,
    state: np.ndarray,
    queue: np.ndarray,
    reached: np.ndarray,
    found: np.ndarray,
    fence: np.ndarray,
    offsets: np.ndarray,
    settings: np.ndarray,
    counters: np.ndarray,
    origin: int,
    pw: int,
    fence_level: int,
    bound: int,
) -> tuple[int, bool, int]:
    """The search of :func:`_search`, fenced in from level ``fence_level`` on (-1: never).

    Returns the length of the path it queued (0 for none), whether it was
    fenced, and the bound it fenced for.

    A plain search to distance D reaches every covered cell within D, about
    2 D^2 of them, but the path can only use cells on a shortest path to an
    uncovered cell u at distance D.  For any bound >= D such a cell lies in
    the bounding box of the origin and u grown by (bound - |origin - u|_1) /
    2 on each side (a path through x is at least |origin - x|_1 + |x - u|_1
    long), and u is beside a covered cell.  From ``fence_level`` on the
    search keeps to the box that holds those boxes (:func:`_fence`): the
    level drops its cells outside, and the passable ring around the box is
    fenced off.  Every shortest path from the origin to a cell it needs
    stays in the box, so those cells are reached at their true levels, in
    the same order and from the same parents as without the fence: a target
    found within the bound is the plain search's, by the same path.
    ``bound`` 0 takes the L1 distance to the nearest such u plus the slack.

    ``reached`` holds the levels one after the other (the filtered level is
    copied after the unfiltered one, which stays marked); ``found`` the
    uncovered cells of the last level.  Costs O(cells searched): each
    reached entry is marked once and unmarked once.
    """
    cells[origin] += ORIGIN_MARK
    reached[0] = origin
    begin = 0
    end = 1
    written = 1
    found_count = 0
    searched = 0
    target = -1
    level = 0
    fenced = False
    fence_count = 0
    while end > begin:
        if level == fence_level:
            fence_count, bound, y0, y1, x0, x1 = _fence(
                cells, state, fence, origin, pw, level, bound, settings
            )
            if fence_count < 0:
                break  # no uncovered cell is beside a covered one: none is reachable
            fenced = True
            low = y0 * pw
            high = (y1 + 1) * pw
            kept = end
            for i in range(begin, end):
                c = reached[i]
                if low <= c < high and x0 <= c % pw <= x1:
                    reached[kept] = c
                    kept += 1
            begin = end
            end = written = kept
            if begin == end:
                break
        level += 1
        searched += end - begin
        following = end
        for i in range(begin, end):
            cell = reached[i]
            for d in range(4):
                c = cell + offsets[d]
                v = cells[c]
                if v < PASSABLE_LIMIT:
                    cells[c] = v + FIRST_MARK + MARK_STEP * d
                    if v >= FREE_LIMIT:
                        reached[following] = c
                        following += 1
                    else:
                        found[found_count] = c
                        found_count += 1
        written = following
        if found_count:
            # The highest C-cost wins, the first found on a tie.
            best = -1
            for i in range(found_count):
                cost = cells[found[i]] & COST_MASK
                if cost > best:
                    best = cost
                    target = found[i]
            break
        begin = end
        end = following
    distance = 0
    if target >= 0:
        # Walk the marks back from the target; the queue is popped from the end.
        cell = target
        while cell != origin:
            queue[distance] = cell
            distance += 1
            cell -= offsets[(cells[cell] >> 5) - 2]
    for i in range(written):
        cells[reached[i]] &= UNMARK
    for i in range(found_count):
        cells[found[i]] &= UNMARK
    for i in range(fence_count):
        cells[fence[i]] -= FENCE
    counters[SEARCHED] += searched
    return distance, fenced, bound


@inner_kernel
def _fence(
    cells: np.ndarray,
    state: np.ndarray,
    fence: np.ndarray,
    origin: int,
    pw: int,
    level: int,
    bound: int,
    settings: np.ndarray,
) -> tuple[int, int, int, int, int, int]:
    """Fence in a search from ``origin`` that found nothing in ``level`` levels.

    See :func:`_breadth_first`: the box that holds, for each uncovered cell
    u beside a covered one within L1 distance ``bound``, the box of the
    origin and u grown by (bound - |origin - u|_1) / 2.  A ``bound`` of 0
    becomes the L1 distance to the nearest u plus the slack (at least
    ``level + 1``, which the search has shown).  The passable entries of the
    ring around the box get FENCE added and are listed in ``fence``.
    Returns how many (-1 when no uncovered cell is beside a covered one),
    the bound, and the box's rows ``y0`` to ``y1`` and columns ``x0`` to
    ``x1`` (inclusive).
    """
    rows = state.size // pw
    radius = max(bound, settings[FRONTIER_RADIUS])
    while True:
        nearest, whole_map = _nearest_frontier(state, pw, origin, radius)
        if nearest >= 0:
            if nearest <= radius or whole_map:
                break
        elif whole_map:
            return -1, bound, 0, 0, 0, 0
        radius *= 2
    if bound == 0:
        bound = max(nearest + settings[BOUND_SLACK], level + 1)
    y = origin // pw
    x = origin % pw
    top = bottom = left = right = 0
    # The square of radius ``bound`` holds every cell within L1 distance bound.
    for r in range(max(y - bound, 1), min(y + bound + 1, rows - 1)):
        for c in range(max(x - bound, 1), min(x + bound + 1, pw - 1)):
            distance = abs(r - y) + abs(c - x)
            if distance <= bound and _is_frontier(state, pw, r * pw + c):
                grow = (bound - distance) // 2
                top = min(top, r - y - grow, -grow)
                bottom = max(bottom, r - y + grow, grow)
                left = min(left, c - x - grow, -grow)
                right = max(right, c - x + grow, grow)
    # The box keeps off the map's wall border, so the ring stays on the map.
    y0 = max(y + top, 1)
    y1 = min(y + bottom, rows - 2)
    x0 = max(x + left, 1)
    x1 = min(x + right, pw - 2)
    count = 0
    for ring_row in (y0 - 1, y1 + 1):
        for c in range(ring_row * pw + x0 - 1, ring_row * pw + x1 + 2):
            if cells[c] < PASSABLE_LIMIT:
                cells[c] += FENCE
                fence[count] = c
                count += 1
    for ring_column in (x0 - 1, x1 + 1):
        for c in range(y0 * pw + ring_column, (y1 + 1) * pw, pw):
            if cells[c] < PASSABLE_LIMIT:
                cells[c] += FENCE
                fence[count] = c
                count += 1
    return count, bound, y0, y1, x0, x1


@inner_kernel
def _is_frontier(state: np.ndarray, pw: int, cell: int) -> bool:
    """Whether ``cell`` is uncovered and beside a covered cell."""
    return bool(
        state[cell] == FREE
        and (
            state[cell + pw] == COVERED
            or state[cell - pw] == COVERED
            or state[cell + 1] == COVERED
            or state[cell - 1] == COVERED
        )
    )


@inner_kernel
def _nearest_frontier(state: np.ndarray, pw: int, origin: int, radius: int) -> tuple[int, bool]:
    """The least L1 distance from ``origin`` to an uncovered cell beside a covered one.

    Over the square of ``radius`` around the origin; -1 when it holds none.
    Also returns whether that square holds the whole map.
    """
    rows = state.size // pw
    y = origin // pw
    x = origin % pw
    nearest = -1
    for r in range(max(y - radius, 1), min(y + radius + 1, rows - 1)):
        for c in range(max(x - radius, 1), min(x + radius + 1, pw - 1)):
            if _is_frontier(state, pw, r * pw + c):
                distance = abs(r - y) + abs(c - x)
                if nearest < 0 or distance < nearest:
                    nearest = distance
    whole_map = y - radius <= 1 and x - radius <= 1 and y + radius >= rows - 2
    return nearest, whole_map and x + radius >= pw - 2


@kernel
def initial_entries(state: np.ndarray, pw: int) -> np.ndarray:
    """The flat entries ``cost + 16 * state`` of a padded state array before any move.

    Section II and equation 1: an inner cell's cost counts its 8 neighbours
    that are not free (blocked, outside the map, or covered); the border's
    entries are blocked with cost 0.
    """
    entries = np.empty(state.size, dtype=np.int16)
    rows = state.size // pw
    for cell in range(state.size):
        entries[cell] = COVER_TAG * state[cell]
    for y in range(1, rows - 1):
        for x in range(1, pw - 1):
            cell = y * pw + x
            cost = 0
            for around in (-pw - 1, -pw, -pw + 1, -1, 1, pw - 1, pw, pw + 1):
                if state[cell + around] != FREE:
                    cost += 1
            entries[cell] += cost
    return entries
