"""Helpers the planner tests share."""

from __future__ import annotations

from ccpp_tui.maps.grid import Cell, Grid

ORTHOGONAL = {"N": (0, 1), "S": (0, -1), "E": (1, 0), "W": (-1, 0)}


def reachable_from(grid: Grid, start: Cell) -> set[Cell]:
    seen = {start}
    todo = [start]
    while todo:
        x, y = todo.pop()
        for dx, dy in ORTHOGONAL.values():
            cell = (x + dx, y + dy)
            if cell not in seen and grid.is_free(*cell):
                seen.add(cell)
                todo.append(cell)
    return seen
