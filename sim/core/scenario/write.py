"""Writing a scenario document: the TOML text that `sim.core.scenario.parse_scenario` reads back."""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping
from typing import Any

from sim.core.output import FileKind
from sim.core.resources import FileTooLargeError, megabytes, read_bounded
from sim.core.scenario.schema import SECTIONS, fields_of

__all__ = ["SCENARIO_FILE", "scenario_toml"]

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


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"TOML has no {value!r} in a scenario")
        return repr(value) if isinstance(value, int) else repr(number)
    if isinstance(value, str | os.PathLike):
        return json.dumps(os.fspath(value))  # a JSON string is a TOML basic string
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
        Lines written first, each as a ``#`` comment (such as where the world came from).

    Examples
    --------
    >>> text = scenario_toml({"name": "w", "goal": {"position": [1.0, 2]},
    ...                       "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]})
    >>> tomllib.loads(text) == {"name": "w", "goal": {"position": [1.0, 2]},
    ...                         "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]}
    True
    """
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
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
