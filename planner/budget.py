"""Hard bounds on a search, shared by every method: wall-clock time and the size of its tree.

A search asks its `Budget` before each unit of work and stops once it is spent; the reason
becomes the plan's `cut`. Building the field before the search has no partial result to
return, so its stages raise `TimeLimitReached` instead (`Budget.check_time`).
"""

from __future__ import annotations

import time
from typing import Any

from planner.checks import count_at_least, positive_float

__all__ = ["SEARCH_SHARE", "Budget", "TimeLimitReached", "checked_budget_options"]

#: Share of the time limit the search itself may use; the rest is left for building the
#: tree and the trajectory from what was found.
SEARCH_SHARE = 0.8


def checked_budget_options(options: Any) -> None:
    """Validate the `time_limit` [s] and `max_nodes` fields of a method's options."""
    if options.time_limit is not None:
        object.__setattr__(options, "time_limit", positive_float(options.time_limit, "time_limit"))
    count_at_least(options.max_nodes, 2, "max_nodes")


class TimeLimitReached(Exception):
    """The time limit ran out before the work that checked it had a result; the message is
    the plan's `cut`."""


class Budget:
    """What one search may still spend; `cut` says why it stopped early (None if it did not)."""

    __slots__ = ("_deadline", "_timed_out", "cut", "max_nodes", "time_limit")

    def __init__(self, time_limit: float | None, max_nodes: int) -> None:
        self.time_limit = time_limit
        self.max_nodes = max_nodes
        self._deadline = (
            time.perf_counter() + SEARCH_SHARE * time_limit if time_limit is not None else None
        )
        self.cut: str | None = None
        self._timed_out = False

    @classmethod
    def of(cls, options: Any) -> Budget:
        return cls(options.time_limit, options.max_nodes)

    def out_of_time(self) -> bool:
        """True once the time limit is reached (and from then on)."""
        deadline = self._deadline
        if not self._timed_out and deadline is not None and time.perf_counter() >= deadline:
            self._timed_out = True
            self.cut = f"time_limit {self.time_limit:g} s reached"
        return self._timed_out

    def check_time(self) -> None:
        """Raise `TimeLimitReached` once the time limit is reached."""
        if self.out_of_time():
            raise TimeLimitReached(self.cut)

    def full(self, nodes: int) -> bool:
        """True when a tree of `nodes` nodes may not grow; records the cut."""
        if nodes < self.max_nodes:
            return False
        if self.cut is None:
            self.cut = f"max_nodes {self.max_nodes} reached"
        return True
