"""Every kind of error reaches the user as the one line and exit code of the README's table:
those of pathlib and the operating system, PyBullet, matplotlib and sqlite3, an interrupt in
the middle of a parse, and messages that hold what a terminal must not print."""

from __future__ import annotations

import os
import signal
import sqlite3
from typing import ClassVar
from xml.parsers import expat

import pytest

import sim.core.resources as resources
from benchmarks._hostile import commented_urdf, malformed_sdf, scenario
from sim.cli import ExitCode
from sim.cli._common import error_message, exit_code_for
from sim.core.resources import megabytes
from sim.errors import OutputError
from tests.hostile.harness import assert_refused, in_process, one_line, snapshot

WORLD = scenario()


@pytest.fixture
def world(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "w.toml").write_text(WORLD)
    return tmp_path


# (case, the command's arguments, exit code, what the one line says)
REFUSED = [
    ("pathlib-an-output-name-too-long", ["plan", "w.toml", "--out", "o" * 300 + ".json"],
     ExitCode.BAD_INPUT, r"testbed plan: argument --out: o+\.json: File name too long"),
    ("os-a-scenario-name-too-long", ["plan", "s" * 300 + ".toml"], ExitCode.BAD_INPUT,
     r"s+\.toml: cannot read: File name too long"),
    ("os-no-space-left-on-the-device", ["plan", "w.toml", "--out", "/dev/full"], ExitCode.FAILURE,
     r"testbed: cannot write /dev/full: No space left on device"),
    ("a-file-name-with-an-escape-sequence", ["plan", "\x1b[2J.toml"], ExitCode.BAD_INPUT,
     r"testbed: \\x1b\[2J\.toml: file not found"),
    ("a-file-name-that-is-not-utf-8", ["plan", os.fsdecode(b"\xff.toml")], ExitCode.BAD_INPUT,
     r"testbed: \\xff\.toml: file not found"),
    ("an-argument-with-a-line-break", ["plan", "w.toml", "--method", "x\ny"], ExitCode.BAD_INPUT,
     r"unknown method 'x\\ny'"),
]  # fmt: skip


@pytest.mark.parametrize(("argv", "code", "message"), [c[1:] for c in REFUSED],
                         ids=[c[0] for c in REFUSED])  # fmt: skip
def test_an_error_of_the_system_or_of_a_name_is_one_line(argv, code, message, world, capsys):
    before = snapshot(world)
    assert_refused(in_process(argv, capsys), code, message, before, world)


def test_a_name_that_is_not_utf_8_is_printed_escaped_not_refused(world, capsys):
    out = os.fsdecode(b"\xff world.toml")
    outcome = in_process(["world", "generate", "--out", out], capsys)
    assert outcome.code == ExitCode.OK, outcome.stderr
    assert outcome.stdout.endswith(" to \\udcff world.toml\n")
    assert (world / out).is_file()


def test_libraries_errors_that_no_reader_mapped_are_failures():
    import pybullet

    failures = (pybullet.error("cannot connect"), sqlite3.OperationalError("disk I/O error"),
                MemoryError(), BlockingIOError(11, "Resource temporarily unavailable"))  # fmt: skip
    for error in failures:
        assert exit_code_for(error) == ExitCode.FAILURE, error
    assert exit_code_for(KeyError("a bug")) is None  # a bug keeps its traceback
    assert error_message(sqlite3.OperationalError("disk\nI/O error")) == "disk I/O error"


def test_a_figure_matplotlib_cannot_draw_is_an_output_error():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sim.media.figures import png_bytes

    figure, axes = plt.subplots()
    axes.set_title(r"$\cmd{$")  # made outside literal_text: mathtext that does not parse
    with pytest.raises(OutputError, match=r"^cannot draw the figure: .*Unknown symbol: \\cmd"):
        png_bytes(figure)
    plt.close(figure)


class _InterruptedParser:
    """An expat parser that sends this process `number` as it is fed its first chunk; `fed`
    holds the size of each chunk it was fed and whether it was the last."""

    fed: ClassVar[list[tuple[int, bool]]] = []

    def __init__(self, number: int) -> None:
        object.__setattr__(self, "_parser", expat.ParserCreate())
        object.__setattr__(self, "_number", number)

    def __getattr__(self, name):
        return getattr(self._parser, name)

    def __setattr__(self, name, value):
        setattr(self._parser, name, value)

    def Parse(self, data, final):
        type(self).fed.append((len(data), final))
        if len(type(self).fed) == 1:
            os.kill(os.getpid(), self._number)
        return self._parser.Parse(data, final)


@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("what", ["urdf", "sdf"])
def test_a_signal_stops_a_parse_between_its_chunks(what, number, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    if what == "urdf":  # 9 MB: parsed in chunks of 1, 2, 4 and 2 MB
        (tmp_path / "long.urdf").write_bytes(commented_urdf(megabytes(9)))
        (tmp_path / "w.toml").write_text(scenario(robot={"urdf": "long.urdf"}))
        argv = ["plan", "w.toml", "--out", "plan.json"]
    else:
        (tmp_path / "w.world").write_text(malformed_sdf(3_000_000))
        argv = ["import", "w.world", "--out", "out", "--start", "0,0", "--goal", "5,0"]
    monkeypatch.setattr(_InterruptedParser, "fed", [])
    monkeypatch.setattr(resources, "expat", _Expat(number))
    before = snapshot(tmp_path)
    outcome = in_process(argv, capsys)
    assert outcome.code == ExitCode.INTERRUPTED
    assert one_line(outcome.stderr) == "testbed: interrupted"
    # Stopped after its first chunk, of several: the handler ran between two of them, not
    # once the whole file had been parsed in one call.
    assert _InterruptedParser.fed == [(1 << 20, False)]
    assert snapshot(tmp_path) == before


class _Expat:
    """`xml.parsers.expat` whose parsers are `_InterruptedParser`."""

    ExpatError = expat.ExpatError
    ErrorString = staticmethod(expat.ErrorString)
    XMLParserType = expat.XMLParserType

    def __init__(self, number: int) -> None:
        self._number = number

    def ParserCreate(self):
        return _InterruptedParser(self._number)
