"""The checks of single values read from a scenario file, shared by its schema and its specs.

Each raises `sim.core.fields.FieldError` naming the key, for the reader to attach the file.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from fractions import Fraction
from typing import Any

import planner
from sim.core.fields import FieldError, is_number

__all__ = [
    "MAX_COORDINATE",
    "MAX_COORDINATE_TEXT",
    "Point",
    "as_method",
    "as_point",
    "coordinate",
    "finite_number",
    "non_empty_list",
    "show",
]

Point = tuple[float, float]

#: Largest magnitude [m] of a coordinate: a million kilometres, far beyond any world, and
#: far below where squared distances overflow.
MAX_COORDINATE = 1e9
#: `MAX_COORDINATE` as messages and the docs write it.
MAX_COORDINATE_TEXT = f"{MAX_COORDINATE:.0e}".replace("e+0", "e")


def show(value: Any) -> str:
    """A value as it would be written in TOML, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Fraction):
        return f"{value.numerator}/{value.denominator}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(show(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "a table"
    return str(value)


def finite_number(value: Any, where: str) -> float:
    if not is_number(value):
        raise FieldError(where, f"must be a number, got {show(value)}")
    try:
        number = float(value)
    except OverflowError:  # TOML integers have no size limit in tomllib
        number = math.inf
    if not math.isfinite(number):
        raise FieldError(where, f"must be finite, got {show(value)}")
    return number


def coordinate(value: Any, where: str) -> float:
    number = finite_number(value, where)
    if abs(number) > MAX_COORDINATE:
        raise FieldError(where, f"must be within ±{MAX_COORDINATE_TEXT} m, got {show(value)}")
    return number


def as_point(value: Any, where: str) -> Point:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise FieldError(where, f"must be a point [x, y] of 2 numbers, got {show(value)}")
    x, y = (coordinate(item, f"{where}[{index}]") for index, item in enumerate(value))
    return (x, y)


def non_empty_list(value: Any, where: str, what: str) -> list:
    if not isinstance(value, list) or not value:
        raise FieldError(where, f"must be a non-empty list of {what}, got {show(value)}")
    return value


def as_method(value: Any, where: str) -> str:
    names = planner.methods()
    if isinstance(value, str) and value in names:
        return value
    choices = ", ".join(show(m) for m in planner.METHODS)
    close = difflib.get_close_matches(value, names, n=1) if isinstance(value, str) else []
    hint = f" (did you mean {show(close[0])}?)" if close else ""
    raise FieldError(
        where,
        f"unknown method {show(value)}{hint}; choose one of {choices} or a method "
        "'testbed methods' lists",
    )
