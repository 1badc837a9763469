"""What the readers of input files share: the number test, and the error raised before the
file's name is attached."""

from __future__ import annotations

from planner.checks import is_number

__all__ = ["FieldError", "is_number"]


class FieldError(Exception):
    """A value of a file that cannot be used, raised while parsing, before the file is known.

    The reader catches it and raises its own `sim.errors.InputFileError` with the file's
    name, `field` (such as ``"obstacles[3].radius"``) and `reason`.
    """

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(field, reason)
        self.field = field
        self.reason = reason
