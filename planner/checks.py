"""Checks of caller input, shared by the planner's value types and options, the scenario
reader, the experiments and the command line.

The predicates (`is_number`, `is_integer_at_least`) say whether a value is of a kind; the
converters raise the given `PlannerError` subclass with one line that names the field.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from planner.errors import PlannerError


def is_number(value: Any) -> bool:
    """True for an int or float; booleans are not numbers here.

    Examples
    --------
    >>> is_number(3), is_number(0.5), is_number(True), is_number("1")
    (True, True, False, False)
    """
    return isinstance(value, int | float) and not isinstance(value, bool)


def is_integer_at_least(value: Any, minimum: int) -> bool:
    """True for an int (not a bool) of at least `minimum`.

    Examples
    --------
    >>> is_integer_at_least(2, 1), is_integer_at_least(0, 1), is_integer_at_least(True, 0)
    (True, False, False)
    """
    return isinstance(value, int) and not isinstance(value, bool) and value >= minimum


def finite(value: Any, field: str, error: type[PlannerError] = PlannerError) -> float:
    """`value` as a finite float; booleans and strings are refused, not converted."""
    if isinstance(value, float):  # the common case, without the slower ABC check below
        if not math.isfinite(value):
            raise error(f"must be finite, got {value!r}", field)
        return float(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"expected a number, got {value!r}", field)
    number = float(value)
    if not math.isfinite(number):
        raise error(f"must be finite, got {value!r}", field)
    return number


def point(value: Any, field: str, error: type[PlannerError] = PlannerError) -> tuple[float, float]:
    """`value` as a point ``(x, y)`` of two finite floats."""
    if isinstance(value, str | bytes | dict) or not hasattr(value, "__len__") or len(value) != 2:
        raise error(f"expected a point [x, y], got {value!r}", field)
    return (finite(value[0], field, error), finite(value[1], field, error))


def positive_float(value: Any, field: str, error: type[PlannerError] = PlannerError) -> float:
    number = finite(value, field, error)
    if number <= 0:
        raise error(f"must be finite and > 0, got {value!r}", field)
    return number


def count_at_least(value: Any, minimum: int, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise PlannerError(f"must be an integer >= {minimum}, got {value!r}", field)
    return int(value)
