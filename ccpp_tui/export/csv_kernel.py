"""The plan CSV's rows, written by a compiled loop.

A 4096x4096 plan has 16.8 million path rows; :mod:`csv`'s writer took some
50 s for them, from a list of 16.8 million ``(x, y)`` tuples and another of
kinds (``Plan.path`` and ``Plan.kinds``, a gigabyte of Python objects).
:func:`csv_rows` writes a chunk of rows' ASCII straight from the plan's
arrays, the same bytes as the writer (``\\r\\n`` line ends, no quoting: the
fields are numbers and plain words).
"""

from __future__ import annotations

import numpy as np

from ccpp_tui.planner.kernels import inner_kernel, kernel

_ZERO = ord("0")
_COMMA = ord(",")


def row_room(columns: int, names: np.ndarray) -> int:
    """Bytes one row can take: every column a 20-digit number and its comma, a name, ``\\r\\n``."""
    return columns * 21 + int(names.shape[1]) + 2


@kernel
def csv_rows(numbers: np.ndarray, codes: np.ndarray, names: np.ndarray, out: np.ndarray) -> int:
    """Rows of ``numbers`` (non-negative, a row each), then ``names[codes[i]]`` when given.

    ``names`` holds each code's ASCII name NUL-padded (empty ``codes``: no
    name column).  Writes into ``out`` (room for :func:`row_room` bytes a
    row) and returns the bytes written.
    """
    at = 0
    rows, columns = numbers.shape
    named = codes.size > 0
    for row in range(rows):
        for column in range(columns):
            at = _decimal(out, at, numbers[row, column])
            if column < columns - 1 or named:
                out[at] = _COMMA
                at += 1
        if named:
            name = names[codes[row]]
            for letter in name:
                if letter == 0:
                    break
                out[at] = letter
                at += 1
        out[at] = 13
        out[at + 1] = 10
        at += 2
    return at


@inner_kernel
def _decimal(out: np.ndarray, at: int, value: int) -> int:
    """``value``'s decimal digits written at ``out[at]``; returns where they end."""
    digits = 1
    rest = value // 10
    while rest > 0:
        rest //= 10
        digits += 1
    for place in range(digits - 1, -1, -1):
        out[at + place] = _ZERO + value % 10
        value //= 10
    return at + digits
