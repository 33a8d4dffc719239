"""Dividing a map's reachable cells into K connected territories, one per robot.

The division has two steps, both on the map padded with a one-cell wall
border and flattened (a cell's neighbours are ``index + offset``):

* **Growth by travel distance** (:func:`grow`, :func:`grow_to`).  A
  multi-source Dijkstra search from the K starts: every reachable cell goes
  to the start it is fewest moves from, the graph Voronoi diagram of Erwig
  ("The graph Voronoi diagram with applications", Networks 36(3), 2000),
  grown a level at a time.  Starts may begin late, by delays set so that the
  territories come near their target sizes, and steps along one axis may
  cost more, for tall or wide territories.  Each cell is claimed from a
  neighbour of the same territory nearer its start, so every territory is a
  tree rooted at its start: connected, and holding its start.
* **Boundary moves** (:func:`balance`).  Territories are then evened out to
  target sizes by moving cells across their boundaries, from a territory above
  its target to a neighbouring one below: a cell moves only if it touches the
  receiver (which stays connected) and is a *simple point* of the donor (its
  donor neighbours within its 3x3 block are joined around it, so the donor
  stays connected without it: the local test of digital topology, Rosenfeld,
  "Connectivity in digital pictures", JACM 17(1), 1970).  Cells go along
  chains of neighbours, so territories in between keep their size; cells
  at least two apart move in one batch, since neither changes the other's
  test.

The targets come from the fleet planner (:mod:`ccpp_tui.fleet.planning`):
first the same share for every robot, then shares that even out the planned
drive times (a territory whose robot took longer per cell gets fewer cells).
DARP (Kapoutsis, Chatzichristofis and Kosmatopoulos, J. Intelligent & Robotic
Systems 2017) balances cell counts by scaling Euclidean distance matrices
until the counts match, repairing connectivity as it goes; here distances are
travel distances, connectivity holds by construction at every step, and the
balance is of drive time.

Costs: growth O(cells) in numpy, a level at a time, for each of
:data:`DELAY_ROUNDS` rounds at most; balancing O(cells) a batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid

#: a territory entry of a cell that belongs to no territory (an obstacle, the
#: border, a cell another component holds)
NO_TERRITORY = -1

#: the most batches of boundary moves :func:`balance` makes
MAX_BATCHES = 400


class PaddedMap:
    """``grid`` padded with a wall border and flattened, with its reachable cells."""

    def __init__(self, grid: Grid) -> None:
        self.grid = grid
        self.pw = grid.width + 2
        padded = np.zeros((grid.height + 2, self.pw), dtype=bool)
        padded[1:-1, 1:-1] = ~grid.blocked
        #: free cells, flat (the border is never free)
        self.free = padded.ravel()
        self.steps = np.array([self.pw, -self.pw, 1, -1], dtype=np.intp)
        # The 8 cells around a cell, clockwise from north: N NE E SE S SW W NW.
        pw = self.pw
        self.ring = np.array([pw, pw + 1, 1, 1 - pw, -pw, -pw - 1, -1, pw - 1], dtype=np.intp)

    def index(self, cell: Cell) -> int:
        return (cell[1] + 1) * self.pw + cell[0] + 1

    def cells(self, indices: np.ndarray) -> np.ndarray:
        """Flat indices as an ``(n, 2)`` array of ``(x, y)``."""
        y, x = np.divmod(np.asarray(indices, dtype=np.intp), self.pw)
        return np.stack([x - 1, y - 1], axis=1)

    def unpadded(self, flat: np.ndarray) -> np.ndarray:
        """A flat padded array as the ``(height, width)`` array of the map's cells."""
        return flat.reshape(self.grid.height + 2, self.pw)[1:-1, 1:-1]

    def distances(self, origins: Sequence[int], limit: np.ndarray | None = None) -> np.ndarray:
        """Fewest moves from the nearest of ``origins`` to each free cell; -1 where unreached.

        With ``limit``, a cell is entered only if its distance would be below
        ``limit`` there (the distances from the other starts so far, for
        :func:`choose_starts`).
        """
        distance = np.full(self.free.size, -1, dtype=np.int64)
        front = np.unique(np.asarray(origins, dtype=np.intp))
        distance[front] = 0
        level = 0
        while front.size:
            level += 1
            around = (front[:, None] + self.steps).ravel()
            keep = self.free[around] & (distance[around] < 0)
            if limit is not None:
                keep &= level < limit[around]
            front = np.unique(around[keep])
            distance[front] = level
        return distance


def reachable(grid: Grid, start: Cell) -> np.ndarray:
    """The ``(height, width)`` mask of free cells 4-connected to ``start``."""
    padded = PaddedMap(grid)
    mask: np.ndarray = padded.unpadded(padded.distances([padded.index(start)]) >= 0)
    return mask


def choose_starts(grid: Grid, first: Cell, robots: int, given: Sequence[Cell] = ()) -> list[Cell]:
    """``robots`` starts: ``given`` (``first`` when none is), then the farthest cells.

    Each start after those is the reachable cell the most moves away from the
    starts so far, the lowest row, then the leftmost column, on a tie
    (farthest-point sampling, Gonzalez, "Clustering to minimize the maximum
    intercluster distance", Theoretical Computer Science 38, 1985): the
    starts spread over the map, so the territories grown from them are about
    even before any balancing.  At most as many robots as reachable cells.
    """
    padded = PaddedMap(grid)
    starts = list(given) or [first]
    nearest = padded.distances([padded.index(cell) for cell in starts])
    while len(starts) < robots:
        farthest = int(np.argmax(nearest))
        if nearest[farthest] <= 0:
            raise ValueError(f"{robots} robots, but only {len(starts)} reachable cells")
        x, y = padded.cells(np.array([farthest]))[0].tolist()
        starts.append((x, y))
        # Only cells nearer the new start than the others change.
        limit = np.where(nearest < 0, 0, nearest)
        update = padded.distances([farthest], limit)
        closer = update >= 0
        nearest[closer] = update[closer]
    return starts


def grow(
    padded: PaddedMap,
    starts: Sequence[int],
    delays: np.ndarray | None = None,
    costs: tuple[int, int] = (1, 1),
) -> tuple[np.ndarray, np.ndarray]:
    """Each free cell's territory (a start's number) and its distance from that start.

    A multi-source Dijkstra search with whole-number step costs, a level at a
    time (Dial's buckets), in which start ``k`` begins to grow at level
    ``delays[k]`` (default 0 for all): a cell goes to the start it is the
    cheapest to reach from, plus that start's delay, the additively weighted
    graph Voronoi diagram.  A step north or south costs ``costs[0]``, east or
    west ``costs[1]``: ``(1, 1)`` is travel distance, ``(1, 3)`` grows tall
    territories (which lanes running north-south cover with few turns).  Each
    start holds its own cell from the beginning.  A cell two starts reach on
    one level goes to the first claim of the level, so the result is the same
    on every run.  Cells no start reaches keep :data:`NO_TERRITORY` and
    distance -1.
    """
    count = len(starts)
    late = np.zeros(count, dtype=np.int64) if delays is None else np.asarray(delays, np.int64)
    seeds = np.asarray(starts, dtype=np.intp)
    territory = np.full(padded.free.size, NO_TERRITORY, dtype=np.int32)
    distance = np.full(padded.free.size, -1, dtype=np.int64)
    territory[seeds] = np.arange(count, dtype=np.int32)
    distance[seeds] = 0
    step_costs = (costs[0], costs[0], costs[1], costs[1])  # padded.steps: N S E W
    # Claims waiting by level: (cells, their claimants); the starts join at their delays.
    pending: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    for delay in np.unique(late).tolist():
        joining = np.flatnonzero(late == delay).astype(np.int32)
        pending.setdefault(delay, []).append((seeds[joining], joining))
    joined = np.zeros(territory.size, dtype=bool)
    while pending:
        level = min(pending)
        parts = pending.pop(level)
        cells = np.concatenate([part[0] for part in parts])
        owners = np.concatenate([part[1] for part in parts])
        # A start's own cell is held from the beginning: it is claimed, but grows only now.
        starting = (territory[cells] == owners) & (distance[cells] == 0) & ~joined[cells]
        joined[cells[starting]] = True
        keep = (territory[cells] == NO_TERRITORY) | starting
        cells, first = np.unique(cells[keep], return_index=True)
        owners = owners[keep][first]
        fresh = territory[cells] == NO_TERRITORY
        territory[cells[fresh]] = owners[fresh]
        distance[cells[fresh]] = level - late[owners[fresh]]
        for step, cost in zip(padded.steps, step_costs, strict=True):
            around = cells + step
            open_ = padded.free[around] & (territory[around] == NO_TERRITORY)
            if open_.any():
                pending.setdefault(level + cost, []).append((around[open_], owners[open_]))
    return territory, distance


def grow_to(
    padded: PaddedMap, starts: Sequence[int], targets: np.ndarray, costs: tuple[int, int] = (1, 1)
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`grow` with the delays that bring the territories nearest ``targets`` in size.

    A territory above its target starts later, by its excess over its
    boundary (a level more of delay gives up about one cell a boundary
    cell), halved so as not to overshoot; :data:`DELAY_ROUNDS` rounds, the
    best kept.
    """
    count = len(starts)
    delays = np.zeros(count, dtype=np.int64)
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for _ in range(DELAY_ROUNDS):
        territory, distance = grow(padded, starts, delays, costs)
        sizes = np.bincount(territory[territory >= 0], minlength=count).astype(np.float64)
        excess = sizes - targets
        worst = float(np.abs(excess).max())
        if best is None or worst < best[0]:
            best = (worst, territory, distance)
        if worst <= 1.0:
            break
        boundary = np.bincount(territory[boundary_cells(padded, territory)], minlength=count)
        change = np.round(0.5 * excess / np.maximum(boundary, 1)).astype(np.int64)
        if not change.any():
            break
        delays = np.maximum(delays + change, 0)
        delays -= delays.min()
    assert best is not None
    return best[1], best[2]


#: rounds of :func:`grow_to`
DELAY_ROUNDS = 16


def _simple_table() -> np.ndarray:
    """For each pattern of the 8 cells around a cell (bit i: ring cell i is in the
    territory, ring clockwise from north), whether removing the cell keeps the
    territory connected by the local test (see the module)."""
    table = np.zeros(256, dtype=bool)
    sides = (0, 2, 4, 6)  # N, E, S, W: the ring cells 4-adjacent to the centre
    for pattern in range(256):
        inside = [bool(pattern >> i & 1) for i in range(8)]
        touching = [i for i in sides if inside[i]]
        if not touching:
            continue
        # Ring cells i and i + 1 are 4-adjacent (N-NE, NE-E, ...): walk the runs.
        run = [0] * 8
        label = 0
        for i in range(8):
            if inside[i]:
                if i == 0 or not inside[i - 1]:
                    label += 1
                run[i] = label
        if inside[0] and inside[7]:  # the cycle closes: the last run joins the first
            last = run[7]
            run = [run[0] if label_ == last else label_ for label_ in run]
        table[pattern] = len({run[i] for i in touching}) == 1
    return table


#: :func:`_simple_table`, once
SIMPLE = _simple_table()


def balance(
    padded: PaddedMap,
    territory: np.ndarray,
    distance: np.ndarray,
    starts: Sequence[int],
    targets: np.ndarray,
) -> np.ndarray:
    """Move boundary cells until each territory is within a cell of its target size.

    ``territory`` (changed in place and returned) holds each cell's territory
    number; ``distance`` each cell's distance from its first territory's
    start, so that the cells farthest from a donor's start move first, and
    among them those with the most sides on the receiver (a straighter
    boundary).  Cells go along a chain of neighbouring territories, from one
    above its target to the one furthest below it that the chain reaches, so
    that territories in between keep their size.  A territory never gives up
    its start, nor a cell that would split it; when no cell can move, it
    stays as it is.
    """
    robots = len(starts)
    is_start = np.zeros(territory.size, dtype=bool)
    is_start[np.asarray(starts, dtype=np.intp)] = True
    sizes = np.bincount(territory[territory >= 0], minlength=robots).astype(np.float64)
    for _ in range(MAX_BATCHES):
        excess = sizes - targets
        if excess.max() - excess.min() <= 1.0:
            break
        # Only cells on a boundary can move: a batch costs O(boundary), not O(cells).
        edge = boundary_cells(padded, territory)
        edges = _movable(padded, territory, edge, distance, is_start, robots)
        moves = _chain_moves(padded, edges, excess)
        if not moves:
            break
        for cell, to in moves:
            sizes[territory[cell]] -= 1
            sizes[to] += 1
            territory[cell] = to
    return territory


def boundary_cells(padded: PaddedMap, territory: np.ndarray) -> np.ndarray:
    """The cells, in order, with a 4-neighbour in another territory (whole-array comparisons)."""
    edge = np.zeros(territory.size, dtype=bool)
    for step in (1, padded.pw):
        before, after = territory[:-step], territory[step:]
        differ = (before != after) & (before >= 0) & (after >= 0)
        edge[:-step] |= differ
        edge[step:] |= differ
    return np.flatnonzero(edge)


def _movable(
    padded: PaddedMap,
    territory: np.ndarray,
    cells: np.ndarray,
    distance: np.ndarray,
    is_start: np.ndarray,
    robots: int,
) -> dict[tuple[int, int], list[int]]:
    """The cells each territory can give each neighbour, ``(donor, receiver) -> cells``.

    In order of preference (see :func:`balance`): each is a simple point of
    its donor, next to the receiver, and not the donor's start.
    """
    owner = territory[cells]
    movers: list[np.ndarray] = []
    receivers: list[np.ndarray] = []
    for step in padded.steps:
        other = territory[cells + step]
        across = (other >= 0) & (other != owner)
        movers.append(cells[across])
        receivers.append(other[across])
    mover = np.concatenate(movers)
    receiver = np.concatenate(receivers)
    donor = territory[mover]
    pattern = np.zeros(mover.size, dtype=np.intp)
    for bit, offset in enumerate(padded.ring):
        pattern |= (territory[mover + offset] == donor).astype(np.intp) << bit
    movable = SIMPLE[pattern] & ~is_start[mover]
    mover, receiver, donor = mover[movable], receiver[movable], donor[movable]
    # Sides on the receiver: each (cell, receiver) pair appears once per side.
    _, first, sides = np.unique(mover * robots + receiver, return_index=True, return_counts=True)
    mover, receiver, donor = mover[first], receiver[first], donor[first]
    order = np.lexsort((-sides[:], -distance[mover], receiver, donor))
    mover, receiver, donor = mover[order], receiver[order], donor[order]
    pair = donor.astype(np.int64) * robots + receiver
    bounds = np.flatnonzero(np.diff(pair)) + 1
    edges: dict[tuple[int, int], list[int]] = {}
    for part in np.split(np.arange(mover.size), bounds):
        if part.size:
            edges[(int(donor[part[0]]), int(receiver[part[0]]))] = mover[part].tolist()
    return edges


def movable_cells(
    grid: Grid, territories: np.ndarray, starts: Sequence[Cell], donor: int
) -> dict[int, list[Cell]]:
    """The cells territory ``donor`` can give each neighbour and stay connected, by neighbour.

    ``territories`` is the ``(height, width)`` array :func:`divide` returns.
    The cells farthest from the starts come first (see :func:`balance`).
    """
    padded = PaddedMap(grid)
    flat = np.full(padded.free.size, NO_TERRITORY, dtype=np.int32)
    padded.unpadded(flat)[:] = territories
    origins = [padded.index(cell) for cell in starts]
    is_start = np.zeros(flat.size, dtype=bool)
    is_start[origins] = True
    own = np.flatnonzero(flat == donor)
    edges = _movable(padded, flat, own, padded.distances(origins), is_start, len(starts))
    return {
        receiver: [(x, y) for x, y in padded.cells(np.array(cells)).tolist()]
        for (_, receiver), cells in edges.items()
    }


def _chain_moves(
    padded: PaddedMap, edges: dict[tuple[int, int], list[int]], excess: np.ndarray
) -> list[tuple[int, int]]:
    """One batch of moves along chains of territories, each from one above its target down.

    Each donor, the furthest above its target first, finds the territory
    furthest below that a chain of movable cells reaches (the shortest such
    chain), and half their gap moves along it, as far as the chain's cells
    allow.  Moved cells are two or more apart (Chebyshev): neither is in the
    other's 3x3 block, so each one's test still holds after the others move.
    """
    pw = padded.pw
    block = [dy * pw + dx for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
    taken: set[int] = set()
    moves: list[tuple[int, int]] = []
    following: dict[int, list[int]] = {}
    for donor, receiver in edges:
        following.setdefault(donor, []).append(receiver)
    for donor in np.argsort(-excess, kind="stable").tolist():
        chain = _deepest_chain(donor, following, excess)
        if chain is None:
            continue
        amount = int((excess[donor] - excess[chain[-1]]) // 2) or 1
        for giver, taker in pairwise(chain):
            amount = min(amount, len(edges[(giver, taker)]))
        chosen: list[list[int]] = []
        for giver, taker in pairwise(chain):
            picks: list[int] = []
            for cell in edges[(giver, taker)]:
                if len(picks) == amount:
                    break
                if cell not in taken:
                    picks.append(cell)
                    taken.update(cell + offset for offset in block)
            chosen.append(picks)
        amount = min(len(picks) for picks in chosen)
        if amount == 0:
            continue
        for (_, taker), picks in zip(pairwise(chain), chosen, strict=True):
            moves += [(cell, taker) for cell in picks[:amount]]
        excess[donor] -= amount
        excess[chain[-1]] += amount
    return moves


def _deepest_chain(
    donor: int, following: dict[int, list[int]], excess: np.ndarray
) -> list[int] | None:
    """The shortest chain from ``donor`` to the reachable territory furthest below its target.

    ``None`` when every territory it reaches is within a cell of its excess.
    """
    parent = {donor: donor}
    queue = [donor]
    for here in queue:
        for there in following.get(here, ()):
            if there not in parent:
                parent[there] = here
                queue.append(there)
    deepest = min(queue, key=lambda number: (excess[number], queue.index(number)))
    if excess[donor] - excess[deepest] <= 1.0:
        return None
    chain = [deepest]
    while chain[-1] != donor:
        chain.append(parent[chain[-1]])
    chain.reverse()
    return chain


def divide(
    grid: Grid,
    starts: Sequence[Cell],
    targets: Sequence[float] | None = None,
    costs: tuple[int, int] = (1, 1),
) -> np.ndarray:
    """The ``(height, width)`` territory of each cell: a robot's number from 0, or -1.

    ``starts`` must be distinct free cells of one component; ``targets``
    (cells per territory, default an even share) are met within a cell where
    the map allows.  Every territory is connected and holds its start; their
    union is the component of the starts.
    """
    padded = PaddedMap(grid)
    origins = [padded.index(cell) for cell in starts]
    if targets is None:
        total = int(np.count_nonzero(padded.distances(origins[:1]) >= 0))
        targets = [total / len(starts)] * len(starts)
    goal = np.asarray(targets, dtype=np.float64)
    territory, distance = grow_to(padded, origins, goal, costs)
    balance(padded, territory, distance, origins, goal)
    result: np.ndarray = padded.unpadded(territory).copy()
    return result
