"""Text for people: counts with their nouns, fixed-width tables for a terminal, and any text
made safe to print on one line."""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence

__all__ = ["plural", "printable", "text_table"]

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
