"""Tables that fit the width they are printed at, cutting no number.

Rich shrinks a table that is too wide by cutting its cells (``2,…``); a
number cut short is worse than no number.  :func:`fitted_table` measures
every cell instead and, while the table is too wide, first folds the
headers onto lines of one word each, then leaves out whole columns, the
least important first (as btop and lazygit drop panes on a small terminal),
and says in the caption which columns it left out and that ``--json`` gives
them all.  A cell is never cut.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from rich import box
from rich.cells import cell_len
from rich.console import Console
from rich.table import Table
from rich.text import Text

#: the width of a table printed into a file or a pipe with no ``COLUMNS`` set
FILE_WIDTH = 120

#: the box every table is drawn with: no vertical lines, one rule under the header
BOX = box.SIMPLE_HEAD


@dataclass(frozen=True)
class Column:
    """One column: its header, how it aligns, and how long it is kept when room is short.

    ``keep`` 0 is never left out; among the others the lowest goes first.
    """

    header: str
    keep: int = 0
    justify: Literal["left", "right"] = "right"


#: one row: a cell per column, as console markup (``[bold green]1,052[/]``)
Row = Sequence[str]


def table_console() -> Console:
    """A console for tables on stdout: the terminal's width, else ``COLUMNS``, else 120."""
    console = Console()
    if not console.is_terminal and "COLUMNS" not in os.environ:
        console = Console(width=FILE_WIDTH)
    return console


def _cell_width(markup: str) -> int:
    return cell_len(Text.from_markup(markup).plain)


def _width(widths: Sequence[int]) -> int:
    # Each cell has one space of padding either side, the box a column between two cells
    # and one at each edge.
    return sum(widths) + 3 * len(widths) + 1


def fitted_table(
    title: str,
    columns: Sequence[Column],
    rows: Sequence[Row],
    width: int,
    *,
    caption: str | None = None,
    sections: Sequence[int] = (),
    every_column: str = "--json gives every column",
) -> Table:
    """A table of ``rows`` no wider than ``width`` whose cells are never cut.

    ``sections``: the indices of rows after which a rule ends a section.
    ``every_column`` ends the caption's note when columns were left out.
    """
    folded = False
    shown = list(range(len(columns)))

    def widths(folded: bool) -> list[int]:
        result = []
        for index in shown:
            header = columns[index].header
            words = header.split() if folded else [header]
            cells = [_cell_width(row[index]) for row in rows]
            result.append(max([*cells, *(cell_len(word) for word in words)]))
        return result

    droppable = sorted(
        (index for index, column in enumerate(columns) if column.keep),
        key=lambda index: (columns[index].keep, -index),
    )
    while _width(widths(folded)) > width:
        if not folded:
            folded = True
        elif droppable:
            shown.remove(droppable.pop(0))
        else:
            break  # the columns that are always kept: as narrow as they can be
    left_out = [columns[index].header for index in range(len(columns)) if index not in shown]
    if left_out:
        note = f"Left out at {width} columns: {', '.join(left_out)} ({every_column})."
        caption = f"{caption.rstrip('.')}. {note}" if caption else note
    table = Table(title=title, caption=caption, box=BOX, padding=(0, 1))
    for index in shown:
        column = columns[index]
        header = "\n".join(column.header.split()) if folded else column.header
        table.add_column(header, justify=column.justify, no_wrap=True)
    ends = set(sections)
    for number, row in enumerate(rows):
        table.add_row(*(row[index] for index in shown), end_section=number in ends)
    return table
