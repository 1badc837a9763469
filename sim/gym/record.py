"""The `sim.core.runner.RunResult` of a run driven by a navigator without a plan (a policy):
the record every command writes, so that sweeps, reports and BARN's tables read it as any
other run's.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from sim.core.runner import Drive, RunResult
from sim.core.status import RunStatus

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["navigator_result"]

# BARN's verdicts as run statuses, as `sim.core.runner.run` maps them.
_BARN_STATUS = {
    "succeeded": RunStatus.ARRIVED,
    "collided": RunStatus.COLLIDED,
    "timeout": RunStatus.TIMEOUT,
}


def navigator_result(scenario: Scenario, driven: Drive, navigator: str) -> RunResult:
    """The result of `driven`, a drive of `scenario` by the navigator called `navigator`.

    Status, arrival time, contacts, clearance, driven length, steps and the BARN metric are
    read from the drive as `sim.core.runner.run` reads them. What measures a plan or its
    reference (planned length, ideal time, cross-track error, lag, overspeed, cruise speed)
    is None: there is none. `method` is the navigator's name, so that a sweep's summary and
    report list the navigator as a row of its own.

    Parameters
    ----------
    scenario : Scenario
        The scenario driven.
    driven : Drive
        What `sim.core.runner.drive` (or `sim.gym.episode.Episode.record`) recorded.
    navigator : str
        The navigator's name, such as ``policy:gap_follow``.

    Returns
    -------
    RunResult
    """
    positions = driven.trace.poses[:, :2]
    driven_length = (
        float(np.hypot(*np.diff(positions, axis=0).T).sum()) if len(positions) > 1 else 0.0
    )
    arrival_time = driven.arrival_time
    if driven.barn is not None:
        status = _BARN_STATUS[driven.barn.status]
        arrival_time = driven.barn.time if status is RunStatus.ARRIVED else None
    elif driven.contacts:
        status = RunStatus.COLLIDED
    elif arrival_time is not None:
        status = RunStatus.ARRIVED
    else:
        status = RunStatus.TIMEOUT
    arrival_time = arrival_time if status is RunStatus.ARRIVED else None
    steps = driven.loop.steps
    wall_time = driven.loop.wall_time
    timestep = float(scenario.sim.timestep)
    has_surfaces = bool(scenario.obstacles) or scenario.field.bounds is not None
    clearance = float(driven.clearance.min()) if has_surfaces and len(driven.clearance) else None
    return RunResult(
        scenario=scenario.name,
        method=navigator,
        status=status,
        arrival_time=arrival_time,
        ideal_time=None,
        planned_length=None,
        driven_length=driven_length,
        contacts=driven.contacts,
        min_clearance=clearance if clearance is None or math.isfinite(clearance) else None,
        max_cross_track_error=None,
        rms_cross_track_error=None,
        steps=steps,
        wall_time=wall_time,
        realtime_factor=steps * timestep / wall_time if wall_time > 0 else None,
        clock_start=driven.barn.clock_start if driven.barn is not None else None,
        nav_metric=scenario.nav_metric(status, arrival_time),
        robot=scenario.robot.name,
        speed=scenario.robot.speed,
        navigator=navigator,
        overrides=scenario.overrides,
        metric_version=scenario.metric.version if scenario.metric is not None else None,
    )
