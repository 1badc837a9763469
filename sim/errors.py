"""The error every unusable input file raises: one line ``FILE: FIELD: what is wrong``."""

from __future__ import annotations

__all__ = ["InputFileError"]


class InputFileError(ValueError):
    """An input file that cannot be used; ``str()`` is one line ``FILE: FIELD: what is wrong``.

    Attributes
    ----------
    file : str
        The path as the caller gave it.
    field : str or None
        The offending key, such as ``"obstacles[3].radius"``; None for the file as a whole.
    reason : str
        What is wrong.

    Examples
    --------
    >>> str(InputFileError("world.toml", "obstacles[3].radius", "must be > 0, got -0.2"))
    'world.toml: obstacles[3].radius: must be > 0, got -0.2'
    """

    def __init__(self, file: str, field: str | None, reason: str) -> None:
        where = f"{file}: {field}" if field else file
        super().__init__(f"{where}: {reason}")
        self.file = file
        self.field = field
        self.reason = reason
