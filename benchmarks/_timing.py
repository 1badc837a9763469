"""Planning timed as `timeit` times: garbage collected before each plan and not during it,
so that no plan pays for the garbage another left."""

from __future__ import annotations

import gc

from planner import Plan, Problem, plan


def timed_plan(problem: Problem, method: str, **options) -> Plan:
    """`planner.plan`, with garbage collected before it and none collected during it."""
    was_enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        return plan(problem, method, **options)
    finally:
        if was_enabled:
            gc.enable()
