"""Resource limits: what one input may make the testbed read, draw or simulate, each with its
default and the scenario key or command-line flag that raises it; and the bounded readers of
input files that keep to them.

A limit that is hit is refused in one line that names the file, the key or flag and the
limit (`sim.errors.LimitError`, exit code 2), never a MemoryError or an endless wait.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from xml.parsers import expat

__all__ = [
    "DEFAULT_MAX_DISKS",
    "DEFAULT_MAX_REFERENCE_POINTS",
    "DEFAULT_MAX_SDF_MB",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_MAX_URDF_MB",
    "LIMITS",
    "MAX_SCENARIO_MB",
    "TRACE_BYTES_PER_STEP",
    "FileTooLargeError",
    "ResourceLimit",
    "limits_markdown",
    "megabytes",
    "parse_xml",
    "read_bounded",
]

#: Physics steps one run may take (`sim.max_steps`): 69 min of simulated time at 240 Hz.
DEFAULT_MAX_STEPS = 1_000_000
#: Bytes the trace of a run keeps per physics step: 18 float64 (time, pose, velocity, wheel
#: angles and speeds, the reference, and the reference of the step).
TRACE_BYTES_PER_STEP = 18 * 8
#: DDA points of one run's reference (`planner.max_reference_points`): 5 km at 5 mm.
DEFAULT_MAX_REFERENCE_POINTS = 1_000_000
#: Size [MB] of a robot's URDF (`robot.max_urdf_mb`); the bundled ones are under 0.01 MB.
DEFAULT_MAX_URDF_MB = 10.0
#: Size [MB] of one Gazebo SDF world (`testbed import --max-sdf-mb`); BARN's are under 1 MB.
DEFAULT_MAX_SDF_MB = 32.0
#: Size [MB] of a scenario file, fixed: a million obstacles take 60 MB.
MAX_SCENARIO_MB = 64.0
#: Disks of one generated world (`--max-disks` of ``world generate``, ``sweep`` and
#: ``report``): ten times the largest worlds ``benchmarks/plan_scaling.py`` plans by default.
DEFAULT_MAX_DISKS = 10_000

_MB = 1_000_000


def megabytes(size: float) -> int:
    """`size` [MB] in bytes (1 MB = 10⁶ bytes).

    Examples
    --------
    >>> megabytes(10), megabytes(0.5)
    (10000000, 500000)
    """
    return int(size * _MB)


@dataclass(frozen=True, slots=True)
class ResourceLimit:
    """One limit, as the README's table of limits shows it.

    Attributes
    ----------
    what : str
        What is limited, in words.
    default : str
        The default, with its unit.
    raised_by : str
        The scenario key or the command-line flag that raises it.
    """

    what: str
    default: str
    raised_by: str


#: Every limit, in the order the README lists them.
LIMITS: tuple[ResourceLimit, ...] = (
    ResourceLimit(
        "physics steps of one run (its trace keeps 144 bytes a step)",
        f"{DEFAULT_MAX_STEPS:_}".replace("_", " "),
        "scenario key `sim.max_steps`",
    ),
    ResourceLimit(
        "DDA points of one run's reference",
        f"{DEFAULT_MAX_REFERENCE_POINTS:_}".replace("_", " "),
        "scenario key `planner.max_reference_points`",
    ),
    ResourceLimit(
        "size of a robot's URDF", f"{DEFAULT_MAX_URDF_MB:g} MB", "scenario key `robot.max_urdf_mb`"
    ),
    ResourceLimit(
        "size of a Gazebo SDF world", f"{DEFAULT_MAX_SDF_MB:g} MB", "`testbed import --max-sdf-mb`"
    ),
    ResourceLimit("size of a scenario file", f"{MAX_SCENARIO_MB:g} MB", "fixed"),
    ResourceLimit(
        "disks of one generated world (or grid cells of a `barn` one)",
        f"{DEFAULT_MAX_DISKS:_}".replace("_", " "),
        "`--max-disks` of `testbed world generate`, `sweep` and `report`",
    ),
)


def limits_markdown() -> str:
    """The limits as a Markdown table, as the README shows them."""
    rows = [f"| {limit.what} | {limit.default} | {limit.raised_by} |" for limit in LIMITS]
    return "\n".join(["| Limit | Default | Raised by |", "| --- | --- | --- |", *rows]) + "\n"


class FileTooLargeError(ValueError):
    """An input file larger than its limit; the reader names the key or flag that raises it.

    Attributes
    ----------
    size : int
        Bytes the file holds (at least; a growing file is not read to its end).
    limit : int
        The limit [bytes].
    """

    def __init__(self, size: int, limit: int) -> None:
        if size > 1.01 * limit:
            text = f"holds {size / _MB:.3g} MB, beyond the limit of {limit / _MB:g} MB"
        else:  # read up to the limit and found more
            text = f"holds more than the limit of {limit / _MB:g} MB"
        super().__init__(text)
        self.size = size
        self.limit = limit


def read_bounded(path: str | os.PathLike[str], limit: int) -> bytes:
    """The bytes of the file at `path`, if it holds at most `limit` of them.

    The size is checked before reading, and again while reading, so that neither a large
    file nor a file that keeps growing (a pipe, ``/dev/zero``) is read beyond the limit.

    Raises
    ------
    FileTooLargeError
        If the file holds more than `limit` bytes.
    OSError
        If it cannot be read.
    ValueError
        If `path` holds a NUL character.
    """
    with open(path, "rb") as handle:
        size = os.fstat(handle.fileno()).st_size
        if size > limit:
            raise FileTooLargeError(size, limit)
        # A regular file is read in one go; one more byte than its size shows it grew.
        chunks = [handle.read(size + 1)]
        total = len(chunks[0])
        while total > size and total <= limit:  # a device, a pipe or a growing file
            chunk = handle.read(min(_READ_CHUNK, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    if total > limit:
        raise FileTooLargeError(total, limit)
    return b"".join(chunks)


# What a file whose size is not known is read by.
_READ_CHUNK = 1 << 20

# The first chunk fed to the XML parser; each next one is twice as large.
_FIRST_CHUNK = 1 << 20


def parse_xml(data: bytes) -> ElementTree.Element:
    """The root element of the XML document `data`, in time linear in its size.

    The parser is fed chunks that double in size. Fed at once, one C call would hold off
    Ctrl-C and SIGTERM for the whole parse; fed in equal chunks, expat scans a token that
    spans many chunks (a long comment) again at each one, in time quadratic in its length.
    Doubling chunks do neither: the rescans add up to at most the document's size, and the
    signal handlers run between chunks. Entity declarations, which no URDF or SDF needs and
    which expand a small file into a large one, are refused.

    Raises
    ------
    xml.etree.ElementTree.ParseError
        If `data` is not well-formed XML or declares an entity (with the line and column in
        its ``position``).

    Examples
    --------
    >>> parse_xml(b"<robot name='r'><!-- a comment --><link name='base'/></robot>")[0].get("name")
    'base'
    """
    builder = ElementTree.TreeBuilder()
    parser = expat.ParserCreate()
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data

    def refuse_entity(name: str, *_: object) -> None:
        raise _parse_error(f"declares the entity {name!r}", parser)

    parser.EntityDeclHandler = refuse_entity
    view = memoryview(data)
    start, size = 0, _FIRST_CHUNK
    try:
        while start < len(data):
            parser.Parse(bytes(view[start : start + size]), False)
            start += size
            size *= 2
        parser.Parse(b"", True)
    except expat.ExpatError as err:
        raise _parse_error(expat.ErrorString(err.code), parser) from None
    return builder.close()


def _parse_error(reason: str, parser: expat.XMLParserType) -> ElementTree.ParseError:
    """`reason` as ElementTree reports a syntax error: ``reason: line L, column C``."""
    line, column = parser.ErrorLineNumber, parser.ErrorColumnNumber
    if reason.startswith("declares"):
        line, column = parser.CurrentLineNumber, parser.CurrentColumnNumber
    error = ElementTree.ParseError(f"{reason}: line {line}, column {column}")
    error.position = (line, column)
    return error
