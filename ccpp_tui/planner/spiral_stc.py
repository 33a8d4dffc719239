"""Spiral Spanning Tree Coverage on 2x2 blocks, with the cells it cannot cover reported.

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

The spanning tree and the walk round it are compiled (:func:`spiral_tour`).
Time O(cells).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.maps.grid import Cell, Grid
from ccpp_tui.planner.flat import FlatMap
from ccpp_tui.planner.flat_kernel import distances
from ccpp_tui.planner.kernels import kernel, warm_up
from ccpp_tui.planner.stepping import PathPlanner

# Block neighbours counterclockwise: east, north, west, south, as (dx, dy).
_CCW_X = (1, 0, -1, 0)
_CCW_Y = (0, 1, 0, -1)

# Corners of a block, numbered x + 2 y for (x, y) inside it: south-west,
# south-east, north-west, north-east.  From each corner the counterclockwise
# side move, and the side whose crossing tree edge sends the robot into the
# neighbouring block instead (the index into _CCW of that neighbour).
_ALONG_X = (1, 0, 0, -1)
_ALONG_Y = (0, 1, -1, 0)
_ACROSS = (3, 0, 2, 1)
# The four ways to lay the blocks: shifted 0 or 1 cell in x and y.
_SHIFTS = ((0, 0), (1, 0), (0, 1), (1, 1))


class SpiralSTCPlanner(PathPlanner):
    """Spiral-STC round a spanning tree of free 2x2 blocks; other cells stay uncovered."""

    complete = False

    def compute_path(self, flat: FlatMap, origin: int) -> np.ndarray:
        free = ~self.grid.blocked
        layouts = [(shift, _free_blocks(free, shift)) for shift in _SHIFTS]
        tours = [
            spiral_tour(blocks, shift[0], shift[1], self.start[0], self.start[1], flat.pw)
            for shift, blocks in layouts
            if _in_free_block(blocks, shift, self.start)
        ]
        if tours:
            longest: np.ndarray = max(tours, key=len)
            return longest
        # The start is in no free block: drive to the nearest cell that is, in
        # each layout, and keep the layout whose tour then covers the most.
        distance = np.empty(flat.size, dtype=np.int64)
        distances(flat.initial_states(), origin, flat.pw, distance, np.empty_like(distance))
        steps = (flat.pw, -flat.pw, 1, -1)
        best = np.array([origin], dtype=np.int64)
        for shift, blocks in layouts:
            inside = np.flatnonzero(np.pad(_block_cells(blocks, shift, free.shape), 1).ravel())
            reached = inside[distance[inside] > 0]
            if not reached.size:
                continue
            entry = int(reached[np.argmin(distance[reached])])
            lead = [entry]
            while distance[lead[-1]] > 1:
                here = lead[-1]
                lower = distance[here] - 1
                lead.append(next(here - step for step in steps if distance[here - step] == lower))
            lead.reverse()
            x, y = flat.cell(entry)
            tour = spiral_tour(blocks, shift[0], shift[1], x, y, flat.pw)
            if len(lead) + len(tour) > len(best):  # origin, lead but its last, tour
                best = np.concatenate([np.array([origin, *lead[:-1]], dtype=np.int64), tour])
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


@kernel
def spiral_tour(
    blocks: np.ndarray, shift_x: int, shift_y: int, start_x: int, start_y: int, pw: int
) -> np.ndarray:
    """The Spiral-STC tour from the start round the spanning tree of its block's component.

    As flat indices of a map ``pw - 2`` cells wide.  The tree grows depth
    first, each block taking its neighbours counterclockwise from its
    parent's direction; ``edges`` keeps a block's tree edges as bits by
    direction.
    """
    rows, cols = blocks.shape
    sx, sy = start_x + shift_x, start_y + shift_y
    root_x, root_y = sx // 2, sy // 2
    edges = np.zeros((rows, cols), dtype=np.uint8)
    seen = np.zeros((rows, cols), dtype=np.bool_)
    seen[root_y, root_x] = True
    nodes = 1
    # Depth first; an entry is a block, the direction of its parent, the scan step to try next.
    stack_x = np.empty(rows * cols, dtype=np.int64)
    stack_y = np.empty(rows * cols, dtype=np.int64)
    stack_parent = np.empty(rows * cols, dtype=np.int64)
    stack_scan = np.empty(rows * cols, dtype=np.int64)
    stack_x[0], stack_y[0], stack_parent[0], stack_scan[0] = root_x, root_y, 3, 1
    top = 1
    while top:
        i = top - 1
        if stack_scan[i] == 4:
            top -= 1
            continue
        direction = (stack_parent[i] + stack_scan[i]) % 4
        stack_scan[i] += 1
        nx, ny = stack_x[i] + _CCW_X[direction], stack_y[i] + _CCW_Y[direction]
        if 0 <= nx < cols and 0 <= ny < rows and blocks[ny, nx] and not seen[ny, nx]:
            seen[ny, nx] = True
            nodes += 1
            back = (direction + 2) % 4
            edges[stack_y[i], stack_x[i]] |= 1 << direction
            edges[ny, nx] |= 1 << back
            stack_x[top], stack_y[top], stack_parent[top], stack_scan[top] = nx, ny, back, 1
            top += 1
    corner_x, corner_y = sx % 2, sy % 2
    bx, by = root_x, root_y
    tour = np.empty(4 * nodes, dtype=np.int64)
    tour[0] = (2 * by + corner_y - shift_y + 1) * pw + 2 * bx + corner_x - shift_x + 1
    for k in range(1, 4 * nodes):
        corner = corner_x + 2 * corner_y
        across = _ACROSS[corner]
        if edges[by, bx] & (1 << across):
            dx, dy = _CCW_X[across], _CCW_Y[across]
            bx += dx
            by += dy
            # Stepping into the next block mirrors the corner on that axis.
            if dx != 0:
                corner_x ^= 1
            if dy != 0:
                corner_y ^= 1
        else:
            corner_x += _ALONG_X[corner]
            corner_y += _ALONG_Y[corner]
        tour[k] = (2 * by + corner_y - shift_y + 1) * pw + 2 * bx + corner_x - shift_x + 1
    return tour


@warm_up
def _compile() -> np.ndarray:
    # From (1, 0) no 2x2 block is free: the planner drives to one first.
    grid = Grid.from_rows(["......", "......", "#.####"])
    return SpiralSTCPlanner(grid, (1, 0)).path_xy()
