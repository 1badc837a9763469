"""What the readers of input files share: the number test, and the error raised before the
file's name is attached."""

from __future__ import annotations

from typing import Any

__all__ = ["FieldError", "is_number"]


def is_number(value: Any) -> bool:
    """True for an int or float read from a file; booleans are not numbers here.

    Examples
    --------
    >>> is_number(3), is_number(0.5), is_number(True), is_number("1")
    (True, True, False, False)
    """
    return isinstance(value, int | float) and not isinstance(value, bool)


class FieldError(Exception):
    """A value of a file that cannot be used, raised while parsing, before the file is known.

    The reader catches it and raises its own `sim.errors.InputFileError` with the file's
    name, `field` (such as ``"obstacles[3].radius"``) and `reason`.
    """

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(field, reason)
        self.field = field
        self.reason = reason
