"""Planning timed as `timeit` times: garbage collected before each plan and not during it,
so that no plan pays for the garbage another left; and the machine's speed at the time, for
the reader of a table taken on a shared machine."""

from __future__ import annotations

import gc
import math
import time

import numpy as np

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


def machine_reference() -> str:
    """How fast this machine runs right now, as the least of three runs of a fixed
    pure-Python loop (a million additions) and of a fixed loop of numpy calls on arrays of
    a few hundred (what a search spends its time on): on a shared machine both change
    within minutes, and plan times with them."""
    python = numpy = math.inf
    values = np.linspace(0.0, 1.0, 300)
    for _ in range(3):
        began = time.process_time()
        total = 0
        for i in range(1_000_000):
            total += i
        python = min(python, time.process_time() - began)
        began = time.process_time()
        for _ in range(10_000):
            np.hypot(values, values + 1.0).any()
        numpy = min(numpy, time.process_time() - began)
    return f"machine reference: Python loop {python:.3f} s, numpy loop {numpy:.3f} s"
