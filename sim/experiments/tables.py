"""Fixed-width text tables, as the experiments print them to a terminal."""

from __future__ import annotations

from collections.abc import Collection, Sequence

__all__ = ["text_table"]


def text_table(rows: Sequence[Sequence[str]], right_aligned: Collection[int] = ()) -> str:
    """`rows` (the first is the header) in columns two spaces apart, one line each.

    Columns listed in `right_aligned` are padded on the left, the others on the right;
    trailing blanks are dropped.

    Examples
    --------
    >>> print(text_table([("method", "runs"), ("exact", "12")], right_aligned={1}), end="")
    method  runs
    exact     12
    """
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]

    def line(row: Sequence[str]) -> str:
        cells = [
            cell.rjust(width) if k in right_aligned else cell.ljust(width)
            for k, (cell, width) in enumerate(zip(row, widths, strict=True))
        ]
        return "  ".join(cells).rstrip()

    return "".join(line(row) + "\n" for row in rows)
