"""A policy as a navigator: any callable from an observation to an action drives the robot in
the run loop (`sim.core.loop.Navigator`), so that `sim.core.runner.drive`, sweeps and
``testbed barn --policy`` run it as they run a planner's navigator.

The policy sees what the environment's agent sees (`sim.gym.interface.ObservationMap`) and its
action means what an agent's does (`sim.gym.interface.ActionMap`), at the same control rate.
Nothing here needs gymnasium, nor any learning library.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.core.loop import Observation, RunObserver, WheelCommand
from sim.core.runner import RunResult, drive
from sim.gym.interface import (
    DEFAULT_CONTROL_RATE,
    DEFAULT_GOAL_RANGE,
    ActionMap,
    GymInputError,
    ObservationMap,
    control_period,
)
from sim.gym.record import navigator_result
from sim.gym.worlds import with_default_lidar

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = [
    "POLICY",
    "Policy",
    "PolicyNavigator",
    "PolicyRunner",
    "load_policy",
    "policy_name",
    "run_policy",
]

#: The navigator kind of a policy: a record names its navigator ``policy:<name>``.
POLICY = "policy"

#: A policy: the observation (a dict of float32 arrays, `ObservationMap`) to an action, two
#: numbers in [-1, 1] (`ActionMap`).
Policy = Callable[[Mapping[str, np.ndarray]], Any]


class PolicyNavigator:
    """Drives the robot of `scenario` with `policy`, at `control_rate`.

    Every ``1 / control_rate`` seconds the loop's observation becomes the policy's
    (`ObservationMap`: the lidar scan, the goal in the robot's frame, its velocity), and the
    policy's action becomes the wheel command (`ActionMap`); the command holds in between.

    Parameters
    ----------
    policy : callable
        ``policy(observation) -> action``.
    scenario : Scenario
        The scenario driven: its robot's limits scale the action, its goal and lidar make
        the observation. It must declare a lidar (see `sim.gym.worlds.with_default_lidar`).
    control_rate : float
        Commands per second [Hz].
    action_mode, goal_frame : str
        As `ActionMap` and `ObservationMap` take them.
    goal_range : float
        Distance [m] at which the goal's reading is clipped.

    Raises
    ------
    GymInputError
        If `policy` is not callable, an option is invalid, or `scenario` has no lidar.

    Examples
    --------
    >>> import sim
    >>> from sim.core.runner import drive
    >>> from sim.gym.worlds import with_default_lidar
    >>> paper = sim.scenarios / "paper"
    >>> scenario = with_default_lidar(sim.load_scenario(paper / "shortest_path.toml"))
    >>> ahead = PolicyNavigator(lambda observation: (0.5, 0.0), scenario)
    >>> driven = drive(scenario, ahead, max_time=1.0)
    >>> ahead.actions.max_speed  # [m/s]: the action (0.5, 0) asks for half of it
    0.99
    >>> driven.loop.steps, round(float(driven.trace.poses[-1, 0] - driven.trace.poses[0, 0]), 1)
    (240, 0.5)
    """

    __slots__ = ("_period", "actions", "features", "policy")

    def __init__(
        self,
        policy: Policy,
        scenario: Scenario,
        *,
        control_rate: float = DEFAULT_CONTROL_RATE,
        action_mode: str = "unicycle",
        goal_frame: str = "polar",
        goal_range: float = DEFAULT_GOAL_RANGE,
    ) -> None:
        if not callable(policy):
            raise GymInputError(f"policy: must be callable (observation -> action), got {policy!r}")
        lidar = scenario.lidar
        if lidar is None:
            raise GymInputError(
                f"{scenario.name}: a policy observes a lidar scan, and the scenario declares "
                "no [sensor.lidar]; give it one (sim.gym.worlds.with_default_lidar)"
            )
        self.policy = policy
        self._period = control_period(control_rate)
        self.actions = ActionMap.for_robot(scenario.robot.geometry, action_mode)
        self.features = ObservationMap(
            lidar.beams, lidar.range_max, scenario.goal.position, self.actions.max_speed,
            self.actions.max_yaw_rate, goal_frame, goal_range,
        )  # fmt: skip

    @property
    def period(self) -> float:
        """Time [s] between two commands."""
        return self._period

    def command(self, observation: Observation) -> WheelCommand:
        action = self.policy(self.features(observation))
        left, right = self.actions.wheel_speeds(action)
        return WheelCommand(left, right)


def policy_name(policy: Policy) -> str:
    """The name a record gives a navigator running `policy`: ``policy:<module>:<name>``.

    Examples
    --------
    >>> policy_name(math.hypot)
    'policy:math:hypot'
    """
    module = getattr(policy, "__module__", None) or type(policy).__module__
    name = getattr(policy, "__qualname__", None) or type(policy).__qualname__
    return f"{POLICY}:{module}:{name}"


def run_policy(
    scenario: Scenario,
    policy: Policy,
    *,
    name: str | None = None,
    control_rate: float = DEFAULT_CONTROL_RATE,
    action_mode: str = "unicycle",
    goal_frame: str = "polar",
    goal_range: float = DEFAULT_GOAL_RANGE,
    max_time: float | None = None,
    stop_on_contact: bool = True,
    observers: Sequence[RunObserver] = (),
) -> RunResult:
    """Drive `scenario` with `policy` (through `PolicyNavigator` and
    `sim.core.runner.drive`) and return the run's `RunResult`, as `sim.core.runner.run` does
    for a plan.

    Parameters
    ----------
    scenario : Scenario
        The scenario; one without ``[sensor.lidar]`` gets the default lidar
        (`sim.gym.interface.default_lidar`).
    policy : callable
        ``policy(observation) -> action``.
    name : str, optional
        The navigator's name in the record; default `policy_name`.
    control_rate, action_mode, goal_frame, goal_range
        As `PolicyNavigator` takes them.
    max_time : float, optional
        Simulated time [s] after which the run times out; default ``sim.max_time``.
    stop_on_contact : bool
        End the run at the first contact (the default); the status is ``collided`` either
        way.
    observers : sequence of RunObserver
        More watchers of the run; each one's `finish` is called with the result, or its
        `abort` if the run raises.

    Returns
    -------
    RunResult
        ``navigator`` and ``method`` are the policy's name.
    """
    scenario = with_default_lidar(scenario)
    navigator = PolicyNavigator(
        policy, scenario, control_rate=control_rate, action_mode=action_mode,
        goal_frame=goal_frame, goal_range=goal_range,
    )  # fmt: skip
    limit = float(scenario.sim.max_time if max_time is None else max_time)
    if not (math.isfinite(limit) and limit > 0):
        raise GymInputError(f"max_time: must be finite and > 0, got {max_time!r}")
    try:
        driven = drive(
            scenario, navigator, max_time=limit, observers=observers,
            stop_on_contact=stop_on_contact,
        )  # fmt: skip
        result = navigator_result(scenario, driven, name or policy_name(policy))
        for observer in observers:
            observer.finish(result)
    except BaseException:
        for observer in observers:
            observer.abort()
        raise
    return result


def load_policy(spec: str) -> Policy:
    """The policy that `spec`, ``module:name`` (``name`` may be dotted), names.

    Raises
    ------
    GymInputError
        If `spec` is not of that form, the module does not import, or the name is missing
        or not callable.

    Examples
    --------
    >>> load_policy("math:hypot")(3.0, 4.0)
    5.0
    """
    module_name, colon, attribute = str(spec).partition(":")
    if not colon or not module_name or not attribute:
        raise GymInputError(
            f"policy: must be MODULE:FUNCTION, such as gap_follow:policy; got {spec!r}"
        )
    try:
        target: Any = importlib.import_module(module_name)
    except ImportError as err:
        raise GymInputError(f"policy {spec}: cannot import {module_name}: {err}") from err
    for part in attribute.split("."):
        try:
            target = getattr(target, part)
        except AttributeError:
            raise GymInputError(f"policy {spec}: {module_name} has no {attribute}") from None
    if not callable(target):
        raise GymInputError(f"policy {spec}: {attribute} is not callable")
    return target


@dataclass(frozen=True, slots=True)
class PolicyRunner:
    """Runs the policy `spec` names (`load_policy`) on a scenario: the runner a sweep of a
    policy hands its jobs to (``sim.experiments.sweep.sweep(..., runner=...)``). It travels
    to the workers as its spec, and each worker imports the policy itself.

    Parameters
    ----------
    spec : str
        ``module:function`` of the policy.
    control_rate : float
        Commands per second [Hz].
    """

    spec: str
    control_rate: float = DEFAULT_CONTROL_RATE

    def __post_init__(self) -> None:
        control_period(self.control_rate)

    @property
    def name(self) -> str:
        """The navigator's name in the records: ``policy:<spec>``."""
        return f"{POLICY}:{self.spec}"

    def __call__(self, scenario: Scenario, method: str | None = None) -> RunResult:
        """The run of the policy on `scenario`; `method` (the job's) is not used."""
        policy = load_policy(self.spec)
        return run_policy(scenario, policy, name=self.name, control_rate=self.control_rate)
