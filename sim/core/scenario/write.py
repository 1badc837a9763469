"""Writing a scenario document: the TOML text that `sim.core.scenario.parse_scenario` reads back."""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Mapping
from typing import Any

from sim.core.output import FileKind
from sim.core.resources import FileTooLargeError, megabytes, read_bounded
from sim.core.scenario.schema import SECTIONS, fields_of
from sim.core.text import printable

__all__ = ["SCENARIO_FILE", "scenario_toml", "toml_string"]

# Scenario files are read whole to tell their kind; no scenario worth keeping is larger.
_SCENARIO_KIND_BYTES = megabytes(64)


def _is_scenario(path: os.PathLike[str]) -> bool:
    try:
        document = tomllib.loads(read_bounded(path, _SCENARIO_KIND_BYTES).decode("utf-8"))
    except (FileTooLargeError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        return False
    known = {field.key for field in fields_of("")} | {section.name for section in SECTIONS}
    return set(document) <= known


#: What ``import`` and ``world generate`` write: a TOML document of scenario keys.
SCENARIO_FILE = FileKind("a scenario file", _is_scenario)

# What a TOML basic string must escape: its quote, the backslash and every control character
# but tab. Everything else, emoji included, is written as it is, in UTF-8.
_TOML_ESCAPED = re.compile('["\\\\\x00-\x08\x0a-\x1f\x7f]')
_SHORT_ESCAPES = {'"': '\\"', "\\": "\\\\"}


def toml_string(text: str) -> str:
    r"""`text` as a TOML basic string, which `tomllib` reads back as `text`.

    Raises
    ------
    ValueError
        If `text` holds a lone surrogate, which no UTF-8 file can hold (see
        `sim.core.text.printable`, which turns one into an escape).

    Examples
    --------
    >>> print(toml_string('say "hi" \\ ring \x07 smile \U0001f600'))
    "say \"hi\" \\ ring \u0007 smile 😀"
    >>> tomllib.loads("k = " + toml_string("\x7f\n\t\U0001f600"))["k"] == "\x7f\n\t\U0001f600"
    True
    """
    if any(0xD800 <= ord(char) <= 0xDFFF for char in text):
        raise ValueError(f"cannot write {printable(text)!r} in a file: it holds a lone surrogate")

    def escape(match: re.Match[str]) -> str:
        return _SHORT_ESCAPES.get(match[0]) or f"\\u{ord(match[0]):04x}"

    return '"' + _TOML_ESCAPED.sub(escape, text) + '"'


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"TOML has no {value!r} in a scenario")
        return repr(value) if isinstance(value, int) else repr(number)
    if isinstance(value, str | os.PathLike):
        return toml_string(os.fspath(value))
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(item) for item in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")


def scenario_toml(data: Mapping[str, Any], comment: str = "") -> str:
    """A scenario document (the layout `parse_scenario` reads) as TOML text.

    Parameters
    ----------
    data : mapping
        Top-level keys, then tables (``robot``, ``goal``, ...) and arrays of tables
        (``obstacles``), in that order in the text.
    comment : str
        Lines written first, each as a ``#`` comment (such as where the world came from);
        characters a comment may not hold are escaped (see `sim.core.text.printable`).

    Examples
    --------
    >>> text = scenario_toml({"name": "w", "goal": {"position": [1.0, 2]},
    ...                       "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]})
    >>> tomllib.loads(text) == {"name": "w", "goal": {"position": [1.0, 2]},
    ...                         "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]}
    True
    """
    lines = [f"# {printable(line)}".rstrip() for line in comment.splitlines()]
    scalars = {k: v for k, v in data.items() if not isinstance(v, Mapping | list)}
    tables = {k: v for k, v in data.items() if isinstance(v, Mapping)}
    arrays = {k: v for k, v in data.items() if isinstance(v, list)}
    lines += [f"{key} = {_toml_value(value)}" for key, value in scalars.items()]
    for key, table in tables.items():
        lines += ["", f"[{key}]", *(f"{k} = {_toml_value(v)}" for k, v in table.items())]
    for key, items in arrays.items():
        for item in items:
            lines += ["", f"[[{key}]]", *(f"{k} = {_toml_value(v)}" for k, v in item.items())]
    return "\n".join(lines).lstrip("\n") + "\n"
