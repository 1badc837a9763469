"""Checks shared by the methods' option dataclasses."""

import math

from planner.errors import PlannerError


def positive_float(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise PlannerError(f"expected a number, got {value!r}", name) from err
    if not (math.isfinite(number) and number > 0):
        raise PlannerError(f"must be finite and > 0, got {value!r}", name)
    return number


def count_at_least(value, minimum: int, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise PlannerError(f"must be an integer >= {minimum}, got {value!r}", name)
    return value
