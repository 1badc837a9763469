"""Text for people: counts with their nouns, fixed-width tables for a terminal that fit its
width, and any text made safe to print on one line."""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass

__all__ = ["TABLE_WIDTH", "Column", "column_table", "plural", "printable", "text_table"]

# Control characters but tab (C0, DEL, C1), the Unicode line separators, and lone surrogates,
# which a file name holds for each byte that is not UTF-8 and which no file can be written in.
_UNPRINTABLE = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff]")


def _escape(match: re.Match[str]) -> str:
    code = ord(match[0])
    if 0xDC80 <= code <= 0xDCFF:  # os.fsdecode's stand-in for the byte code - 0xDC00
        return f"\\x{code - 0xDC00:02x}"
    return match[0].encode("unicode_escape").decode("ascii")


def printable(text: str) -> str:
    """`text` as one line of valid text: control characters (but tab), line separators and
    lone surrogates as Python escapes; a byte of a file name that is not UTF-8 as ``\\xNN``.

    Examples
    --------
    >>> print(printable("two\\nlines"), printable("bell\\x07"), printable("w\\udcff.world"))
    two\\nlines bell\\x07 w\\xff.world
    >>> printable("caf\\u00e9 \\U0001f600") == "caf\\u00e9 \\U0001f600"
    True
    """
    return _UNPRINTABLE.sub(_escape, text)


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


#: The width [characters] a table fits by default: a terminal, a CI log, a pull request.
TABLE_WIDTH = 100


@dataclass(frozen=True, slots=True)
class Column:
    """One column of `column_table`.

    Attributes
    ----------
    head : str
        Its heading.
    cells : tuple of str
        Its cells, one per row.
    group : str
        A heading written over this column and the next ones of the same group, such as
        ``arrival [s]`` over ``mean``, ``median`` and ``p95``; empty for none.
    right : bool
        Right-aligned (numbers), or left-aligned.
    """

    head: str
    cells: tuple[str, ...]
    group: str = ""
    right: bool = True


def _widths(columns: Sequence[Column]) -> list[int]:
    widths = [max(len(c.head), *(len(cell) for cell in c.cells)) for c in columns]
    start = 0
    while start < len(columns):
        end = start + 1
        group = columns[start].group
        while end < len(columns) and group and columns[end].group == group:
            end += 1
        span = sum(widths[start:end]) + 2 * (end - start - 1)
        widths[end - 1] += max(0, len(group) - span)  # a group's heading fits over it
        start = end
    return widths


def _render(columns: Sequence[Column]) -> str:
    widths = _widths(columns)
    lines = []
    if any(c.group for c in columns):
        cells, k = [], 0
        while k < len(columns):
            end = k + 1
            while (
                end < len(columns) and columns[k].group and columns[end].group == columns[k].group
            ):
                end += 1
            span = sum(widths[k:end]) + 2 * (end - k - 1)
            cells.append(columns[k].group.ljust(span))
            k = end
        lines.append("  ".join(cells).rstrip())

    def line(texts: Sequence[str]) -> str:
        cells = [
            text.rjust(width) if column.right else text.ljust(width)
            for column, text, width in zip(columns, texts, widths, strict=True)
        ]
        return "  ".join(cells).rstrip()

    lines.append(line([c.head for c in columns]))
    lines += [line(row) for row in zip(*(c.cells for c in columns), strict=True)]
    return "".join(text + "\n" for text in lines)


def column_table(
    columns: Sequence[Column],
    *,
    width: int | None = TABLE_WIDTH,
    priority: Sequence[int] | None = None,
    keep: int = 1,
) -> tuple[str, tuple[Column, ...]]:
    """`columns` as a fixed-width table, two spaces between columns, with group headings
    over their columns when any column has one; and the columns left out to fit.

    Parameters
    ----------
    columns : sequence of Column
        The columns, in the order they are shown; all with as many cells.
    width : int or None
        The widest a line may be; None for no limit (every column is shown).
    priority : sequence of int, optional
        Column indices, most important first; the last ones are left out first until the
        table fits. Default: the order shown. Columns not listed go first.
    keep : int
        How many of the most important columns stay even if the table is still too wide.

    Returns
    -------
    tuple of (str, tuple of Column)
        The table's text, and the columns left out.

    Examples
    --------
    >>> table, left_out = column_table(
    ...     [Column("method", ("exact",), right=False), Column("mean", ("1.500",), "time [s]"),
    ...      Column("p95", ("2.250",), "time [s]")], width=16)
    >>> print(table, end="")
            time [s]
    method      mean
    exact      1.500
    >>> [c.head for c in left_out]
    ['p95']
    """
    order = list(priority) if priority is not None else list(range(len(columns)))
    order += [k for k in range(len(columns)) if k not in order]
    kept = sorted(order)
    if width is not None:
        removable = [k for k in order[keep:] if k in kept]
        while removable and max(map(len, _render([columns[k] for k in kept]).splitlines())) > width:
            kept.remove(removable.pop())
    left_out = tuple(columns[k] for k in range(len(columns)) if k not in kept)
    return _render([columns[k] for k in kept]), left_out
