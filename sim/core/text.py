"""Text for people: counts with their nouns, and fixed-width tables for a terminal."""

from __future__ import annotations

from collections.abc import Collection, Sequence

__all__ = ["plural", "text_table"]


def plural(count: int, noun: str, many: str | None = None) -> str:
    """`count` and `noun`, in the plural unless `count` is 1 (`many`, or `noun` + "s").

    Examples
    --------
    >>> plural(1, "run"), plural(3, "run"), plural(0, "path"), plural(2, "search", "searches")
    ('1 run', '3 runs', '0 paths', '2 searches')
    """
    return f"{count} {noun if count == 1 else (many or noun + 's')}"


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
