"""A sweep's results file, read through one schema: every line a JSON object whose every known
field has its type and finite range, refused in one line that names the line and the field.

The same reader serves ``sweep --resume`` (which checks the whole file before it changes a
byte of it), ``report`` and ``world generate --from``. Keys it does not know are kept and
not used, so that a file a later version wrote can still be read.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, BinaryIO

from planner.checks import is_number
from sim.core.fields import FieldError
from sim.core.plan_check import CornerDriving
from sim.core.scenario.values import show
from sim.core.status import STATUSES
from sim.errors import BadInputError, InputFileError, LimitError, OutputError
from sim.experiments.worlds.generate import GenerateError, spec_from_params

__all__ = [
    "ERROR",
    "MAX_LINE",
    "MAX_TEXT",
    "RECORD_FIELDS",
    "ResultsError",
    "SourceError",
    "check_record",
    "read_results",
]

#: Status of a job that raised instead of returning a result.
ERROR = "error"

#: Longest string [characters] a field may hold.
MAX_TEXT = 100_000

# Numbers beyond this magnitude are no measure of a run: times, lengths and counts alike.
_LARGEST = 1e12

#: Longest line [bytes] of a results file: a record is a few kilobytes.
MAX_LINE = 16_000_000

# Every line a sweep writes starts so: what a sweep killed mid-line leaves begins with it.
_RECORD_START = b'{"id": '


class SourceError(BadInputError):
    """A source, method or results file that the sweep cannot use."""


class ResultsError(SourceError, InputFileError):
    """A results file that cannot be used: ``FILE: line N: FIELD: what is wrong``."""


def _text(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise FieldError(where, f"must be a string, got {show(value)}")
    if len(value) > MAX_TEXT:
        raise FieldError(where, f"must be at most {MAX_TEXT} characters, got {len(value)}")
    return value


def _name(value: Any, where: str) -> str:
    if not _text(value, where):
        raise FieldError(where, "must be a non-empty string")
    return value


def _number(low: float, high: float = _LARGEST) -> Callable[[Any, str], Any]:
    def check(value: Any, where: str) -> Any:
        if value is None:
            return None
        if not is_number(value) or not (low <= value <= high):
            raise FieldError(where, f"must be null or a number in [{low:g}, {high:g}], got "
                                    f"{_shown(value)}")  # fmt: skip
        return value

    return check


def _count(low: int) -> Callable[[Any, str], Any]:
    def check(value: Any, where: str) -> Any:
        if not (isinstance(value, int) and not isinstance(value, bool) and low <= value):
            raise FieldError(where, f"must be an integer >= {low}, got {_shown(value)}")
        if value > _LARGEST:
            raise FieldError(where, f"must be at most {_LARGEST:g}, got {_shown(value)}")
        return value

    return check


def _one_of(choices: tuple[str, ...]) -> Callable[[Any, str], Any]:
    def check(value: Any, where: str) -> Any:
        if value not in choices or not isinstance(value, str):
            raise FieldError(where, f"must be one of {', '.join(choices)}, got {_shown(value)}")
        return value

    return check


def _boolean(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise FieldError(where, f"must be true or false, got {_shown(value)}")
    return value


def _list_of(item: Callable[[Any, str], Any]) -> Callable[[Any, str], Any]:
    def check(value: Any, where: str) -> list:
        if not isinstance(value, list):
            raise FieldError(where, f"must be a list, got {_shown(value)}")
        return [item(entry, f"{where}[{index}]") for index, entry in enumerate(value)]

    return check


def _point(value: Any, where: str) -> list:
    if not (isinstance(value, list) and len(value) == 3):
        raise FieldError(where, f"must be a point [x, y, z], got {_shown(value)}")
    return [_number(-_LARGEST)(v, f"{where}[{k}]") for k, v in enumerate(value)]


_CONTACT_FIELDS: dict[str, Callable[[Any, str], Any]] = {
    "time": _number(0.0),
    "obstacle": _count(-4),
    "point": _point,
    "peak_penetration": _number(0.0),
    "impulse": _number(0.0),
}


def _contact(value: Any, where: str) -> dict:
    if not isinstance(value, dict):
        raise FieldError(where, f"must be an object, got {_shown(value)}")
    return _checked(value, _CONTACT_FIELDS, where + ".")


def _generator(value: Any, where: str) -> dict:
    if not isinstance(value, dict):
        raise FieldError(where, f"must be an object, got {_shown(value)}")
    _count(0)(value.get("index"), f"{where}.index")
    try:
        spec_from_params({k: v for k, v in value.items() if k != "index"})
    except GenerateError as err:
        raise FieldError(where, str(err)) from err
    return value


#: The fields a record may hold, each with its check; ``id`` is the only one required.
RECORD_FIELDS: dict[str, Callable[[Any, str], Any]] = {
    "id": _name,
    "world": _name,
    "method": _name,
    "scenario": _text,
    "status": _one_of((*STATUSES, ERROR)),
    "error": _text,
    "generator": _generator,
    "arrival_time": _number(0.0),
    "ideal_time": _number(0.0),
    "planned_length": _number(1e-12),
    "driven_length": _number(0.0),
    "contacts": _list_of(_contact),
    "min_clearance": _number(-_LARGEST),
    "max_cross_track_error": _number(0.0),
    "rms_cross_track_error": _number(0.0),
    "steps": _count(0),
    "wall_time": _number(0.0),
    "realtime_factor": _number(0.0, 1e15),
    "plan_time_s": _number(0.0),
    "max_lag": _number(-_LARGEST),
    "max_overspeed": _number(0.0),
    "wheel_slip": _number(0.0),
    "cruise_speed": _number(0.0),
    "warnings": _list_of(_text),
    "nav_metric": _number(0.0, 1.0),
    "corners": _one_of(tuple(c.value for c in CornerDriving)),
    "plan_checked": _boolean,
}


def _shown(value: Any) -> str:
    """A value for a message, cut short: a hostile line may hold a huge one."""
    text = json.dumps(value, ensure_ascii=True) if not isinstance(value, float) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _checked(
    record: Mapping[str, Any], fields: Mapping[str, Callable[[Any, str], Any]], prefix: str
) -> dict:
    for key, check in fields.items():
        if key in record:
            check(record[key], f"{prefix}{key}")
    return dict(record)


def check_record(
    record: Any,
    *,
    world_root: Path | None = None,
    max_disks: int | None = None,
) -> dict[str, Any]:
    """`record` if it is a result as a sweep writes it.

    Parameters
    ----------
    record : object
        One line of a results file, as JSON decodes it.
    world_root : pathlib.Path, optional
        If given, a world that is a file (one without a ``generator``) must lie under this
        folder once links are resolved, named from it or absolutely (as a sweep of an absolute
        folder names it): no ``..`` out of it.
    max_disks : int, optional
        If given, the most disks a generated world may hold (``--max-disks``).

    Raises
    ------
    sim.core.fields.FieldError
        Naming the first field that is missing, of the wrong type or out of range.
    sim.errors.LimitError
        If its generated world may hold more than `max_disks` disks.
    """
    if not isinstance(record, dict):
        raise FieldError("line", f"not a result: a JSON {type(record).__name__}, not an object")
    if "id" not in record:
        raise FieldError("line", "not a result: it has no id")
    checked = _checked(record, RECORD_FIELDS, "")
    generator = record.get("generator")
    if generator is not None and max_disks is not None:
        params = {k: v for k, v in generator.items() if k != "index"}
        spec_from_params(params).check_size(max_disks)
    if generator is None and world_root is not None:
        _check_under(record.get("world") or record["id"].rpartition("#")[0], world_root)
    return checked


def _check_under(name: str, root: Path) -> None:
    try:
        inside = (root / name).resolve().is_relative_to(root.resolve())
    except (OSError, ValueError, RuntimeError) as err:  # a NUL, a loop of links
        raise FieldError("world", f"not a file name: {err}") from err
    if not inside:
        raise FieldError(
            "world",
            f"{_shown(name)} is not under the results file's folder {os.fspath(root) or '.'}; "
            "pass --worlds-anywhere to read worlds from anywhere",
        )


class _NotANumber(ValueError):
    pass


def _refuse_constant(name: str) -> float:
    raise _NotANumber(f"{name} is not a number JSON holds")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _NotANumber(f"{text} is beyond the range of a float")
    return value


def _parse_line(line: bytes) -> Any:
    """One line as JSON: NaN and infinities refused, as strict JSON has none."""
    return json.loads(line, parse_constant=_refuse_constant, parse_float=_finite_float)


def _torn(tail: bytes) -> bool:
    """Whether `tail` (a last line without its newline) is what a sweep killed while writing
    leaves: the start of a record that is not yet JSON."""
    if not (tail.startswith(_RECORD_START) or _RECORD_START.startswith(tail)):
        return False
    try:
        _parse_line(tail)
    except (ValueError, RecursionError):
        return True
    return False


def read_results(
    path: str | os.PathLike[str],
    *,
    repair: bool = False,
    world_root: Path | None = None,
    max_disks: int | None = None,
) -> list[dict[str, Any]]:
    """The records of the JSON Lines results file at `path`, in file order.

    Every line is checked (see `check_record`) before anything is done with any. A last
    line without its newline is kept if it is a whole record, and dropped if it is what a
    sweep killed mid-line leaves (the start of a record that is not yet JSON); with
    `repair`, and only once the whole file has passed, the file is made ready to append to:
    a torn line is cut off, a whole one gets its newline. Blank lines are skipped.

    Parameters
    ----------
    path : str or path-like
        The results file.
    repair : bool
        Make the file end in a newline, as above (``sweep --resume``).
    world_root, max_disks
        See `check_record`.

    Raises
    ------
    ResultsError
        Naming the line and the field: a line that is not JSON (NaN and infinities
        included), not an object, without an ``id``, or with a field of the wrong type or
        out of range; a last line without its newline that is not a record; or a file
        that cannot be read.
    sim.errors.LimitError
        If a generated world may hold more than `max_disks` disks.
    """
    source = os.fspath(path)
    records: list[dict[str, Any]] = []
    complete = number = 0  # bytes of the whole lines read, and their count
    tail = b""
    try:
        handle = open(source, "rb")  # noqa: SIM115 (closed below)
    except OSError as error:
        raise ResultsError(source, None, f"cannot read: {error.strerror}") from error
    except ValueError as error:  # a NUL in the name
        raise ResultsError(source, None, f"not a file name: {error}") from error
    with handle:
        # Line by line, each at most MAX_LINE bytes: a file such as /dev/zero, which never
        # ends a line, is refused after that much.
        while line := _read_line(handle, source):
            number += 1
            if not line.endswith(b"\n"):
                if len(line) > MAX_LINE:
                    raise ResultsError(
                        source, f"line {number}",
                        f"longer than {MAX_LINE} bytes: not a line of results",
                    )  # fmt: skip
                tail = line
                break
            complete += len(line)
            if line.strip():
                records.append(_record(line, number, source, world_root, max_disks))
    torn = bool(tail.strip()) and _torn(tail)
    if tail.strip() and not torn:
        records.append(_record(tail, number, source, world_root, max_disks, unterminated=True))
    if repair and tail:
        try:
            with open(source, "r+b") as handle:
                if torn:
                    handle.truncate(complete)
                else:
                    handle.seek(0, os.SEEK_END)
                    handle.write(b"\n")
        except OSError as error:
            raise OutputError(f"cannot write {source}: {error.strerror}") from error
    return records


def _read_line(handle: BinaryIO, source: str) -> bytes:
    try:
        return handle.readline(MAX_LINE + 1)
    except OSError as error:
        raise ResultsError(source, None, f"cannot read: {error.strerror}") from error


def _record(
    line: bytes,
    number: int,
    source: str,
    world_root: Path | None,
    max_disks: int | None,
    unterminated: bool = False,
) -> dict[str, Any]:
    where = f"line {number}"
    end = " (the last line, which has no newline)" if unterminated else ""
    try:
        record = _parse_line(line)
    except _NotANumber as error:
        raise ResultsError(source, where, f"not JSON: {error}{end}") from error
    except RecursionError as error:
        raise ResultsError(source, where, f"not JSON: nested too deeply{end}") from error
    except ValueError as error:  # UnicodeDecodeError included
        raise ResultsError(source, where, f"not JSON ({error}){end}") from error
    try:
        return check_record(record, world_root=world_root, max_disks=max_disks)
    except FieldError as error:
        field = "" if error.field == "line" else f"{error.field}: "
        raise ResultsError(source, where, f"{field}{error.reason}{end}") from error
    except LimitError as error:
        raise LimitError(source, error.limit, f"{where}: {error.reason}") from error
