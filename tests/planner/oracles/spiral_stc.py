"""The spiral-STC planner before it was compiled (the tests' oracle).

Spiral Spanning Tree Coverage on 2x2 blocks, with the cells it cannot cover reported.

Y. Gabriely and E. Rimon, "Spanning-tree based coverage of continuous areas
by a mobile robot", Annals of Mathematics and Artificial Intelligence 31
(2001), section 4 (Spiral-STC).  The map is cut into blocks of 2x2 cells; a
block whose four cells are free is a node.  A depth-first spanning tree
grows from the start's block, each block taking its new neighbours in
counterclockwise order from the direction of its parent (the spiral rule).
The robot then drives round the tree, keeping it on its left, through the
four cells of every block: each move either follows the block's side
counterclockwise or, where a tree edge crosses that side, steps into the
neighbouring block.  The tour covers every cell of every tree block exactly
once, with no revisits.

Cells of blocks that are partly blocked, and blocks not connected to the
start's block through free blocks, cannot be covered; they are not hidden:
the plan lists them with the unreachable cells and its coverage is below
100% (the published STC has the same limit).  Of the four ways to lay the
2x2 blocks over the map, the one whose tree covers the most cells is used.
When the start is in no free block of any layout, the robot first drives
the shortest path to the nearest cell that is.

Time O(cells).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Cell
from ccpp_tui.planner import flat as compiled_flat
from ccpp_tui.planner.stepping import PathPlanner
from tests.planner.oracles.flat import COVERED, FlatMap

# Block neighbours counterclockwise: east, north, west, south, as (dx, dy).
_CCW = ((1, 0), (0, 1), (-1, 0), (0, -1))

# Corners of a block as (x, y) inside it; from each corner the counterclockwise
# side move, and the side whose crossing tree edge sends the robot into the
# neighbouring block instead (the index into _CCW of that neighbour).
_SW, _SE, _NE, _NW = (0, 0), (1, 0), (1, 1), (0, 1)
# The four ways to lay the blocks: shifted 0 or 1 cell in x and y.
_SHIFTS = ((0, 0), (1, 0), (0, 1), (1, 1))
_ALONG = {_SW: (1, 0), _SE: (0, 1), _NE: (-1, 0), _NW: (0, -1)}
_ACROSS = {_SW: 3, _SE: 0, _NE: 1, _NW: 2}


class PythonSpiralSTCPlanner(PathPlanner):
    """Spiral-STC round a spanning tree of free 2x2 blocks; other cells stay uncovered."""

    complete = False

    def compute_path(self, product: compiled_flat.FlatMap, origin: int) -> list[int]:
        flat = FlatMap(product.grid, (product.initial == COVERED)[1:-1, 1:-1])
        free = ~self.grid.blocked
        layouts = [(shift, _free_blocks(free, shift)) for shift in _SHIFTS]
        tours = [
            _tour(blocks, shift, self.start)
            for shift, blocks in layouts
            if _in_free_block(blocks, shift, self.start)
        ]
        if tours:
            return [flat.index(cell) for cell in max(tours, key=len)]
        # The start is in no free block: drive to the nearest cell that is, in
        # each layout, and keep the layout whose tour then covers the most.
        distance = flat.distances(origin)
        steps = (flat.pw, -flat.pw, 1, -1)
        best: list[int] = [origin]
        for shift, blocks in layouts:
            inside = np.flatnonzero(np.pad(_block_cells(blocks, shift, free.shape), 1).ravel())
            reached = [index for index in inside.tolist() if distance[index] > 0]
            if not reached:
                continue
            entry = min(reached, key=distance.__getitem__)
            lead = [entry]
            while distance[lead[-1]] > 1:
                here = lead[-1]
                lower = distance[here] - 1
                lead.append(next(here - step for step in steps if distance[here - step] == lower))
            lead.reverse()
            tour = _tour(blocks, shift, flat.cell(entry))
            path = [origin, *lead[:-1], *(flat.index(cell) for cell in tour)]
            if len(path) > len(best):
                best = path
        return best


def _in_free_block(blocks: np.ndarray, shift: tuple[int, int], cell: Cell) -> bool:
    bx, by = (cell[0] + shift[0]) // 2, (cell[1] + shift[1]) // 2
    return bool(blocks[by, bx])


def _free_blocks(free: np.ndarray, shift: tuple[int, int]) -> np.ndarray:
    """Blocks whose four cells are free, laid ``shift`` cells left of and below (0, 0)."""
    height, width = free.shape
    sx, sy = shift
    rows, cols = (height + sy + 1) // 2, (width + sx + 1) // 2
    padded = np.zeros((2 * rows, 2 * cols), dtype=bool)
    padded[sy : sy + height, sx : sx + width] = free
    return np.asarray(padded.reshape(rows, 2, cols, 2).all(axis=(1, 3)))


def _block_cells(blocks: np.ndarray, shift: tuple[int, int], shape: tuple[int, int]) -> np.ndarray:
    """The map cells inside the free ``blocks``."""
    sx, sy = shift
    height, width = shape
    grown = np.repeat(np.repeat(blocks, 2, axis=0), 2, axis=1)
    result: np.ndarray = grown[sy : sy + height, sx : sx + width]
    return result


def _tour(blocks: np.ndarray, shift: tuple[int, int], start: Cell) -> list[Cell]:
    """The Spiral-STC tour from ``start`` round the spanning tree of its block's component."""
    sx, sy = start[0] + shift[0], start[1] + shift[1]
    root = (sx // 2, sy // 2)
    rows, cols = blocks.shape
    # The spanning tree as a set of (block x, block y, direction index) edges, both ways.
    edges: set[tuple[int, int, int]] = set()
    seen = {root}
    # Depth first; an entry is (block, direction of its parent, scan step to try next).
    stack: list[tuple[tuple[int, int], int, int]] = [(root, 3, 1)]
    while stack:
        block, parent, scan = stack[-1]
        if scan == 4:
            stack.pop()
            continue
        stack[-1] = (block, parent, scan + 1)
        direction = (parent + scan) % 4
        dx, dy = _CCW[direction]
        nx, ny = block[0] + dx, block[1] + dy
        if 0 <= nx < cols and 0 <= ny < rows and blocks[ny, nx] and (nx, ny) not in seen:
            seen.add((nx, ny))
            back = (direction + 2) % 4
            edges.add((block[0], block[1], direction))
            edges.add((nx, ny, back))
            stack.append(((nx, ny), back, 1))
    corner = (sx % 2, sy % 2)
    bx, by = root
    tour = [(2 * bx + corner[0] - shift[0], 2 * by + corner[1] - shift[1])]
    for _ in range(4 * len(seen) - 1):
        across = _ACROSS[corner]
        if (bx, by, across) in edges:
            dx, dy = _CCW[across]
            bx, by = bx + dx, by + dy
            # Stepping into the next block mirrors the corner on that axis.
            corner = (corner[0] ^ (dx != 0), corner[1] ^ (dy != 0))
        else:
            dx, dy = _ALONG[corner]
            corner = (corner[0] + dx, corner[1] + dy)
        tour.append((2 * bx + corner[0] - shift[0], 2 * by + corner[1] - shift[1]))
    return tour
