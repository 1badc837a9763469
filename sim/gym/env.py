"""`NavigationEnv`: a gymnasium environment on the testbed's worlds, physics and records.

An episode is one run of the run loop (`sim.gym.episode.Episode`): the scenario's world in
PyBullet, the robot's state read from the physics, its lidar, and the observers that judge
arrival (the scenario's goal rule, or BARN's) and collisions. Each `NavigationEnv.step`
applies one command for one control period, ``round(period / timestep)`` physics steps, as a
navigator's command is held in the run loop. At the episode's end, ``info["record"]`` is the
run's `sim.core.runner.RunResult` as JSON, the line a sweep would write.

This module imports gymnasium; ``sim.gym`` itself does not need it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from sim.core.loop import StopReason, WheelCommand
from sim.core.scenario import Scenario
from sim.gym.episode import Episode
from sim.gym.interface import (
    DEFAULT_CONTROL_RATE,
    DEFAULT_GOAL_RANGE,
    ActionMap,
    GymInputError,
    ObservationMap,
    RewardWeights,
    control_period,
)
from sim.gym.policy import POLICY
from sim.gym.record import navigator_result
from sim.gym.worlds import WorldSource, episode_scenario, resolve_world

if TYPE_CHECKING:
    import gymnasium
    from gymnasium import spaces
else:  # without gymnasium, an ImportError that says what to install
    from sim.gym import require_gymnasium

    gymnasium = require_gymnasium()
    spaces = gymnasium.spaces

__all__ = ["DEFAULT_WORLD", "RENDER_MODES", "NavigationEnv"]

#: The world of an environment made without one: the first bundled BARN world.
DEFAULT_WORLD: Mapping[str, Any] = {"barn": 0}
#: The render modes: frames as arrays, drawn by the video's renderer and overlay.
RENDER_MODES: tuple[str, ...] = ("rgb_array",)


class NavigationEnv(gymnasium.Env[dict[str, np.ndarray], np.ndarray]):
    """Drive a differential-drive robot to its goal among a world's obstacles.

    Observation, a `gymnasium.spaces.Dict` of float32 arrays (`ObservationMap`):
    ``scan`` (beams,) the lidar's ranges [m], ``inf`` read as its ``range_max``;
    ``goal`` (2,) the goal in the robot's frame, (distance [m], bearing [rad]) or (x, y) [m];
    ``velocity`` (2,) the robot's speed [m/s] and yaw rate [rad/s].

    Action, a `gymnasium.spaces.Box` of two numbers in [-1, 1] (`ActionMap`): body speed
    and yaw rate as fractions of the robot's limits (``unicycle``), or the two wheel speeds
    as fractions of their limit (``wheels``).

    Reward (`RewardWeights`): progress towards the goal [1/m], minus a time cost [1/s],
    minus a penalty per new contact episode, plus a bonus on arrival; ``info["reward_terms"]``
    holds each term of the step.

    An episode is ``terminated`` when the goal rule is met (``goal.rule``: settled within the
    tolerance, or BARN's ``run.py`` verdict) or at a collision (any contact of the robot's
    body with an obstacle or wall, read from the physics; under BARN's rule, at the poll that
    sees it), and ``truncated`` at `max_time` (under BARN's rule, its clock's time limit).

    Parameters
    ----------
    world : object
        The world (see `sim.gym.worlds.resolve_world`): a `Scenario`, a scenario file,
        ``{"barn": N}`` (with ``"source"``, a folder of the challenge's worlds, and
        ``"metric"``, 2024 or 2022), or ``{"generator": PARAMS}`` (a new random world at
        each reset, or always ``"index"``); default `DEFAULT_WORLD`.
    robot : str, optional
        ``robot.model`` in place of the world's (``diffbot``, ``turtlebot3_burger``,
        ``jackal``).
    lidar : mapping, optional
        ``[sensor.lidar]`` keys in place of the world's, such as ``{"beams": 90}``; a world
        without a lidar gets the UST-10's defaults (`sim.gym.interface.default_lidar`).
    overrides : mapping, optional
        Other scenario values by dotted key, as ``--set`` (``{"sim.timestep": 0.005}``).
    control_rate : float
        Steps per second of simulated time [Hz]: each step holds its command for
        ``1 / control_rate`` s.
    action_mode : str
        ``unicycle`` or ``wheels``.
    goal_frame : str
        ``polar`` (distance, bearing) or ``cartesian`` (x ahead, y left).
    goal_range : float
        Distance [m] at which the goal's reading is clipped.
    reward : RewardWeights or mapping, optional
        The reward's weights; a mapping names some of them (``{"time": 0.0}``).
    max_time : float, optional
        Simulated time [s] after which an episode is truncated; default the world's
        ``sim.max_time`` (100 s for BARN's worlds).
    start_jitter : tuple of float
        Each episode's start moved by up to this distance [m] and turned by up to this
        angle [rad], drawn from the environment's generator.
    stop_on_contact : bool
        End an episode at its first contact (the default), or drive on, paying the penalty
        at each new contact episode.
    agent : str
        The navigator's name in the episodes' records.
    render_mode : str, optional
        ``rgb_array``: `render` returns the top view, as `testbed run --video` draws it.
    render_size : tuple of int, optional
        Frame width and height [px]; default the first world's top view, its longer side
        640 px.
    renderer : str
        ``auto``, ``egl`` or ``tiny``.

    Raises
    ------
    GymInputError
        If an option is invalid.
    sim.core.scenario.ScenarioError
        If the world's file or an override is invalid.

    Examples
    --------
    >>> from sim.gym.env import NavigationEnv
    >>> with NavigationEnv({"barn": 0}, lidar={"beams": 90}) as env:
    ...     observation, info = env.reset(seed=1)
    ...     observation, reward, terminated, truncated, info = env.step([0.5, 0.0])
    >>> observation["scan"].shape, round(info["time"], 3), terminated, truncated
    ((90,), 0.1, False, False)
    """

    # gymnasium's own annotation; each environment's copy has its control rate as render_fps.
    metadata: dict[str, Any] = {  # noqa: RUF012
        "render_modes": list(RENDER_MODES),
        "render_fps": DEFAULT_CONTROL_RATE,
    }

    def __init__(
        self,
        world: Any = None,
        *,
        robot: str | None = None,
        lidar: Mapping[str, Any] | None = None,
        overrides: Mapping[str, Any] | None = None,
        control_rate: float = DEFAULT_CONTROL_RATE,
        action_mode: str = "unicycle",
        goal_frame: str = "polar",
        goal_range: float = DEFAULT_GOAL_RANGE,
        reward: RewardWeights | Mapping[str, float] | None = None,
        max_time: float | None = None,
        start_jitter: tuple[float, float] = (0.0, 0.0),
        stop_on_contact: bool = True,
        agent: str = f"{POLICY}:agent",
        render_mode: str | None = None,
        render_size: tuple[int, int] | None = None,
        renderer: str = "auto",
    ) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise GymInputError(
                f"render_mode: must be one of {', '.join(RENDER_MODES)} or None, "
                f"got {render_mode!r}"
            )
        self._period = control_period(control_rate)
        rate = float(control_rate)
        self._jitter = _jitter(start_jitter)
        if max_time is not None and not (
            isinstance(max_time, int | float) and math.isfinite(max_time) and max_time > 0
        ):
            raise GymInputError(f"max_time: must be finite and > 0, got {max_time!r}")
        self._source: WorldSource = resolve_world(
            DEFAULT_WORLD if world is None else world, robot=robot, lidar=lidar,
            overrides=overrides,
        )  # fmt: skip
        first = self._source.first()
        assert first.lidar is not None
        self._weights = RewardWeights.of(reward)
        self._actions = ActionMap.for_robot(first.robot.geometry, action_mode)
        self._goal_frame, self._goal_range = goal_frame, float(goal_range)
        self._features = self._observation_map(first)
        self._max_time = None if max_time is None else float(max_time)
        self._stop_on_contact = bool(stop_on_contact)
        self._agent = str(agent)
        self.render_mode = render_mode
        self._render_size = render_size
        self._renderer = renderer
        self.metadata = {**self.metadata, "render_fps": rate}
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        boxes: dict[str, spaces.Space[Any]] = {
            key: spaces.Box(low, high, dtype=np.float32)
            for key, (low, high) in self._features.bounds().items()
        }
        self.observation_space = cast("spaces.Space[dict[str, np.ndarray]]", spaces.Dict(boxes))
        self._first = first
        self._episode: Episode | None = None
        self._scenario: Scenario | None = None
        self._view: Any = None
        self._distance = 0.0
        self._contacts_seen = 0
        self._trail: list[tuple[float, float]] = []
        self._result: dict[str, Any] | None = None

    def _observation_map(self, scenario: Scenario) -> ObservationMap:
        lidar = scenario.lidar
        assert lidar is not None
        return ObservationMap(
            lidar.beams, lidar.range_max, scenario.goal.position, self._actions.max_speed,
            self._actions.max_yaw_rate, self._goal_frame, self._goal_range,
        )  # fmt: skip

    # --- what the environment is ----------------------------------------------------------

    @property
    def scenario(self) -> Scenario:
        """The scenario of the current episode (its start jitter and lidar seed drawn), or of
        the first world before the first reset."""
        return self._scenario if self._scenario is not None else self._first

    @property
    def actions(self) -> ActionMap:
        """How actions become wheel speeds."""
        return self._actions

    @property
    def period(self) -> float:
        """Simulated time [s] a step takes."""
        return self._period

    @property
    def client(self) -> int | None:
        """The PyBullet client of the current episode's world; None when there is none."""
        episode = self._episode
        return None if episode is None or episode.world.closed else episode.world.client

    @property
    def episode(self) -> Episode | None:
        """The current episode's run loop, None before the first reset and after `close`."""
        return self._episode

    # --- the API --------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode: build its world and put the robot at its start.

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator, from which the episode draws its world (a
            generator's), its start jitter and its lidar's noise seed.
        options : dict, optional
            ``{"world_index": N}``: world N of a generator, instead of a drawn one.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        index = options.pop("world_index", None)
        if options:
            raise GymInputError(f"reset options: unknown {sorted(options)}; takes world_index")
        self._end_episode()
        base = self._source.scenario(self.np_random, index)
        scenario = episode_scenario(base, self.np_random, self._jitter)
        limit = self._max_time if self._max_time is not None else float(scenario.sim.max_time)
        self._episode = Episode(scenario, max_time=limit, stop_on_contact=self._stop_on_contact)
        self._scenario = scenario
        self._features = self._observation_map(scenario)
        self._command_every = max(1, round(self._period / self._episode.timestep))
        seen = self._episode.observation
        self._distance = self._features.goal_distance(seen)
        self._contacts_seen = 0
        self._trail = [seen.state.position]
        self._result = None
        return self._features(seen), self._step_info(self._distance, {})

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Apply `action` for one control period and observe the result.

        Raises
        ------
        gymnasium.error.ResetNeeded
            Before the first `reset`, and after the episode has ended.
        GymInputError
            If `action` is not two finite numbers.
        """
        episode = self._episode
        if episode is None or self._result is not None:
            raise gymnasium.error.ResetNeeded(
                "call reset() first: " + ("the episode is over" if episode else "no episode")
            )
        left, right = self._actions.wheel_speeds(action)
        before = episode.observation.time
        if not episode.done:
            episode.advance(WheelCommand(left, right), self._command_every)
        seen = episode.observation
        distance = self._features.goal_distance(seen)
        contacts = len(episode.contacts.episodes.episodes())
        ending = episode.ending
        arrived = ending is not None and ending.reason is StopReason.ARRIVED
        terms = self._weights.terms(
            progress=self._distance - distance, elapsed=seen.time - before,
            new_contacts=contacts - self._contacts_seen, arrived=arrived,
        )  # fmt: skip
        self._distance, self._contacts_seen = distance, contacts
        self._trail.append(seen.state.position)
        terminated = ending is not None and ending.reason is not StopReason.STEP_LIMIT
        truncated = ending is not None and ending.reason is StopReason.STEP_LIMIT
        info = self._step_info(distance, terms)
        if ending is not None:
            result = navigator_result(self.scenario, episode.record(), self._agent)
            self._result = result.to_json()
            info |= {
                "status": result.status.value,
                "arrived": result.arrived,
                "nav_metric": result.nav_metric,
                "record": dict(self._result),
            }
        return self._features(seen), float(sum(terms.values())), terminated, truncated, info

    def _step_info(self, distance: float, terms: dict[str, float]) -> dict[str, Any]:
        episode = self._episode
        assert episode is not None
        return {
            "time": episode.observation.time,
            "steps": episode.steps,
            "goal_distance": distance,
            "contacts": self._contacts_seen,
            "reward_terms": dict(terms),
        }

    def render(self) -> np.ndarray | None:
        """The top view (height, width, 3) uint8 of the current episode with its trace,
        contacts and outcome, if ``render_mode="rgb_array"``; else None.

        Raises
        ------
        gymnasium.error.ResetNeeded
            Before the first `reset`.
        """
        if self.render_mode is None:
            return None
        episode = self._episode
        if episode is None:
            raise gymnasium.error.ResetNeeded("call reset() before render()")
        from sim.gym.render import TopView, default_size
        from sim.media.overlay import FrameState

        if self._view is None:
            size = self._render_size or default_size(self._first)
            self._view = TopView(episode.world, self.scenario, size, self._renderer,
                                 self.metadata["render_fps"])  # fmt: skip
        seen = episode.observation
        state = seen.state
        result = self._result
        frame = FrameState(
            time=seen.time, pose=(state.x, state.y, state.heading),
            trace=np.array(self._trail, dtype=float).reshape(-1, 2),
            contacts=episode.contacts.episodes.episodes(), number=len(self._trail) - 1,
            status=None if result is None else result["status"],
            status_time=None if result is None else result["arrival_time"],
        )  # fmt: skip
        return self._view.frame(frame)

    def _end_episode(self) -> None:
        episode, self._episode, self._view = self._episode, None, None
        if episode is not None:
            episode.close()

    def close(self) -> None:
        """Release the episode's PyBullet client. Idempotent."""
        self._end_episode()
        super().close()

    def __repr__(self) -> str:
        return f"<NavigationEnv {self._source.label}>"


def _jitter(value: Any) -> tuple[float, float]:
    try:
        distance, angle = (float(v) for v in value)
    except (TypeError, ValueError):
        raise GymInputError(f"start_jitter: must be (distance, angle), got {value!r}") from None
    for name, number in (("distance", distance), ("angle", angle)):
        if not (math.isfinite(number) and number >= 0):
            raise GymInputError(f"start_jitter: {name} must be finite and >= 0, got {number}")
    return (distance, angle)
