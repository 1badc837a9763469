"""Exceptions for misuse of the planner; outcomes such as "no path" are statuses, not errors."""

__all__ = [
    "InvalidProblemError",
    "InvalidTrajectoryError",
    "PlannerError",
    "UnknownMethodError",
]


class PlannerError(ValueError):
    """Base of every planner error. `field` names the offending input, when one does."""

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(f"{field}: {message}" if field else message)
        self.field = field
        self.reason = message


class InvalidProblemError(PlannerError):
    """The problem is malformed: NaN, a negative radius, a start inside an obstacle, ..."""


class InvalidTrajectoryError(PlannerError):
    """A segment or trajectory was built from invalid values."""


class UnknownMethodError(PlannerError):
    """The planning method is not one of `planner.METHODS`."""
