"""The testbed's one error taxonomy: every expected error derives from one of three bases.

`BadInputError` (an input the user can fix), `FailureError` (the work could not be done) and
`NoPathError` (no collision-free path exists). The command line maps each base to its exit
code in one table; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = [
    "BadInputError",
    "FailureError",
    "InputFileError",
    "LimitError",
    "NoPathError",
    "OutputError",
    "PlanRefusedError",
    "TestbedError",
]


class TestbedError(Exception):
    """Base of every error the testbed expects; ``str()`` is one line for the user."""

    __test__ = False  # not a pytest test class, despite its name


class BadInputError(TestbedError, ValueError):
    """An input that cannot be used: a scenario, a baseline, an option, an argument."""


class InputFileError(BadInputError):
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


class LimitError(BadInputError):
    """An input beyond one of the resource limits (`sim.core.resources.LIMITS`);
    ``str()`` is one line ``SOURCE: LIMIT: what is beyond it``.

    Attributes
    ----------
    source : str or None
        The input file, as the caller gave it; None for a command-line option.
    limit : str
        The scenario key or command-line flag that raises the limit.
    reason : str
        What asked for more than the limit allows.

    Examples
    --------
    >>> str(LimitError("w.toml", "sim.max_steps", "the run reached 1000000 steps"))
    'w.toml: sim.max_steps: the run reached 1000000 steps'
    """

    def __init__(self, source: str | None, limit: str, reason: str) -> None:
        super().__init__(f"{source}: {limit}: {reason}" if source else f"{limit}: {reason}")
        self.source = source
        self.limit = limit
        self.reason = reason


class PlanRefusedError(BadInputError):
    """A plan that may not be driven: it misses the start or the goal, enters an inflated
    obstacle, or has a corner its method did not declare."""


class FailureError(TestbedError):
    """The work could not be done for a reason the user can act on."""


class OutputError(FailureError):
    """An output file could not be written."""


class NoPathError(TestbedError):
    """No collision-free path reaches the goal."""
