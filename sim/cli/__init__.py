"""The ``testbed`` command line: one subcommand per module of this package.

Each command module exposes ``register(subparsers)``, which adds its parser with its
``handle(args)`` as the handler; heavy imports (pybullet, matplotlib) wait inside the handlers.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
from collections.abc import Sequence

from sim.cli.exit_codes import EXIT_CODE_MEANINGS, ExitCode
from sim.core.text import printable

__all__ = ["COMMANDS", "build_parser", "main"]

#: The commands, in the order ``--help`` lists them; each lives in the module of its name.
COMMANDS: tuple[str, ...] = (
    "plan",
    "plot",
    "run",
    "compare",
    "regress",
    "sweep",
    "barn",
    "import",
    "world",
    "report",
    "methods",
    "schema",
)

# A command whose name is a Python keyword lives in a module of another name.
_MODULE_OF = {"import": "import_worlds"}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr, with exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        line = printable(f"{self.prog}: {message} (see '{self.prog} --help')")
        self.exit(ExitCode.BAD_INPUT, line + "\n")


class _Version(argparse.Action):
    """``--version``: the versions of `sim.versions` on one line, looked up only when asked."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None) -> None:  # type: ignore[override]
        from sim.versions import describe, versions

        print(describe(versions()))
        parser.exit()


def _epilog() -> str:
    codes = "\n".join(f"  {int(code)}  {meaning}" for code, meaning in EXIT_CODE_MEANINGS.items())
    return f"exit codes:\n{codes}\n\n'testbed COMMAND --help' explains each command."


def build_parser() -> argparse.ArgumentParser:
    """The ``testbed`` parser with every command in `COMMANDS` registered."""
    parser = _Parser(
        prog="testbed",
        description="Plan line/arc paths among circular obstacles and drive a simulated "
        "differential-drive robot along them.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--version",
        action=_Version,
        help="print the versions of the testbed, pybullet, numpy and python, and exit",
    )
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"sim.cli.{_MODULE_OF.get(name, name)}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``testbed`` with `argv` (default: ``sys.argv[1:]``) and return its exit code.

    Expected errors (a bad scenario, no path, an output that cannot be written) print one
    line ``testbed: <message>`` on stderr; anything else is a bug and keeps its traceback.
    """
    # SIGTERM (a CI job cancelled, a container stopped) unwinds like Ctrl-C, so that worker
    # processes are shut down and temporary files removed on the way out. Both are caught from
    # the first moment: the commands' imports (numpy, scipy, pybullet) take a while.
    previous = {number: signal.getsignal(number) for number in _STOP_SIGNALS}
    # A name that is not UTF-8 (a file name's stray byte) is printed escaped, not refused.
    streams = {stream: stream.errors for stream in (sys.stdout, sys.stderr)}
    try:
        for number in _STOP_SIGNALS:
            signal.signal(number, _interrupt)
        for stream in streams:
            _set_errors(stream, "backslashreplace")
        return _run_command(argv)
    except KeyboardInterrupt as stop:
        detail = f"; {stop}" if str(stop) else ""
        print(f"testbed: interrupted{detail}", file=sys.stderr)
        return ExitCode.INTERRUPTED
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        for stream, errors in streams.items():
            _set_errors(stream, errors)


def _set_errors(stream, errors: str | None) -> None:
    reconfigure = getattr(stream, "reconfigure", None)
    if reconfigure is not None and errors is not None:
        with contextlib.suppress(ValueError, OSError):  # a closed stream
            reconfigure(errors=errors)


def _run_command(argv: Sequence[str] | None) -> int:
    from sim.cli._common import error_message, exit_code_for

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:
        return stop.code if isinstance(stop.code, int) else ExitCode.BAD_INPUT
    # What was typed, for the commands that record it (sweep, barn).
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return int(args.handler(args))
    except BrokenPipeError:
        # The reader went away (``testbed schema | head``); silence the flush at exit too.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return ExitCode.FAILURE
    except Exception as error:
        code = exit_code_for(error)
        if code is None:
            raise
        print(f"testbed: {error_message(error)}", file=sys.stderr)
        return code


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM. A subclass, not KeyboardInterrupt itself: Python marks a bare
    KeyboardInterrupt that ends code an extension module runs at import (as pybullet's does)
    as unhandled, and then kills itself with SIGINT at exit even after it was caught."""


def _interrupt(signum: int, frame: object) -> None:
    raise _Interrupted
