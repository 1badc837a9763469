"""The exit codes of every ``testbed`` command; imports nothing heavy, so that the command line
can name them from its first moment."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["EXIT_CODE_MEANINGS", "ExitCode"]


class ExitCode(IntEnum):
    """Exit status of every ``testbed`` command."""

    OK = 0
    FAILURE = 1
    BAD_INPUT = 2
    NO_PATH = 3
    INTERRUPTED = 130


#: What each exit code means, for ``--help`` and the README.
EXIT_CODE_MEANINGS: dict[ExitCode, str] = {
    ExitCode.OK: "success",
    ExitCode.FAILURE: "failure: a run that did not arrive, a regression, an output not written",
    ExitCode.BAD_INPUT: "bad input: an invalid scenario, planner option or argument",
    ExitCode.NO_PATH: "no collision-free path reaches the goal",
    ExitCode.INTERRUPTED: "interrupted by Ctrl-C or SIGTERM; no file is left half-written",
}
