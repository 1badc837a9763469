"""What a learning agent sees, does and is paid: the observation made from the run loop's
`sim.core.loop.Observation`, the action turned into wheel speeds, and the reward's terms.

Nothing here imports gymnasium: the environment (`sim.gym.env`) and the navigator that runs
a policy (`sim.gym.policy.PolicyNavigator`) share these, so a policy sees the same numbers in
either.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from sim.core.loop import Observation
from sim.core.robot import RobotGeometry
from sim.core.scenario import FIELDS, LidarSpec
from sim.core.sensors import LIDAR
from sim.errors import BadInputError

__all__ = [
    "ACTION_MODES",
    "DEFAULT_CONTROL_RATE",
    "DEFAULT_GOAL_RANGE",
    "GOAL_FRAMES",
    "ActionMap",
    "GymInputError",
    "ObservationMap",
    "RewardWeights",
    "control_period",
    "default_lidar",
]

#: Commands a second [Hz] an agent gives by default: each `step` is 1/10 s of simulated time.
DEFAULT_CONTROL_RATE = 10.0
#: Distance [m] beyond which the goal reads as this far (the observation's bound).
DEFAULT_GOAL_RANGE = 100.0
#: What the two action components are: body speed and yaw rate, or the two wheel speeds.
ACTION_MODES: tuple[str, ...] = ("unicycle", "wheels")
#: How the goal is given in the robot's frame: (distance, bearing) or (x, y).
GOAL_FRAMES: tuple[str, ...] = ("polar", "cartesian")
#: The velocity observation's bound, as a multiple of the action's full scale: a robot
#: pushed by a collision can move faster than its wheels drive it.
_VELOCITY_BOUND = 2.0


class GymInputError(BadInputError):
    """An option of the environment or of a policy navigator that cannot be used."""


def control_period(control_rate: float) -> float:
    """The time [s] between two commands at `control_rate` [Hz].

    Raises
    ------
    GymInputError
        If `control_rate` is not a finite number > 0.

    Examples
    --------
    >>> control_period(10.0)
    0.1
    """
    if isinstance(control_rate, bool) or not isinstance(control_rate, int | float):
        raise GymInputError(f"control_rate: must be a number of Hz, got {control_rate!r}")
    if not (math.isfinite(control_rate) and control_rate > 0):
        raise GymInputError(f"control_rate: must be finite and > 0 Hz, got {control_rate!r}")
    return 1.0 / float(control_rate)


def default_lidar() -> LidarSpec:
    """The lidar a world without ``[sensor.lidar]`` gets: the schema's defaults, the Hokuyo
    UST-10 of BARN's Jackal (720 beams over 270°, 0.1–30 m, 50 Hz, σ 1 mm).

    Examples
    --------
    >>> spec = default_lidar()
    >>> spec.beams, spec.range_max, spec.rate
    (720, 30.0, 50.0)
    """
    values = {f.key: f.default_value for f in FIELDS if f.section == "lidar"}
    return LidarSpec(**values)


@dataclass(frozen=True, slots=True)
class ActionMap:
    """Turns an action in [-1, 1]² into the wheel speeds [rad/s] the motors are asked for.

    In ``unicycle`` mode the action is (v, ω): body speed over `max_speed` [m/s], the rim
    speed of a wheel at its speed limit, and yaw rate over `max_yaw_rate` [rad/s], the yaw
    rate of the wheels at their limit turning opposite ways (``2 max_speed / track``, the
    track the rims turn the robot about, `RobotGeometry.turning_track`). A
    pair that asks one wheel for more than its limit is scaled down as a whole, so that the
    curvature asked for is kept. In ``wheels`` mode the action is the left and right wheel
    speed over their limit. Components outside [-1, 1] are clipped.

    Parameters
    ----------
    max_wheel_speed : float
        Wheel speed limit [rad/s].
    wheel_radius : float
        Radius [m] of the driven wheels.
    turning_track : float
        The track [m] the rims turn the robot about (`RobotGeometry.turning_track`): the
        distance between the wheels' contact points, times a skid-steer robot's
        `RobotGeometry.skid_factor`.
    mode : str
        One of `ACTION_MODES`.

    Examples
    --------
    >>> actions = ActionMap(10.0, 0.1, 0.5)
    >>> actions.max_speed, actions.max_yaw_rate
    (1.0, 4.0)
    >>> actions.wheel_speeds((1.0, 0.0)), actions.wheel_speeds((0.0, -1.0))
    ((10.0, 10.0), (10.0, -10.0))
    >>> actions.wheel_speeds((1.0, 1.0))  # (0, 20) rad/s asked for, scaled to the limit
    (0.0, 10.0)
    """

    max_wheel_speed: float
    wheel_radius: float
    turning_track: float
    mode: str = "unicycle"

    def __post_init__(self) -> None:
        if self.mode not in ACTION_MODES:
            raise GymInputError(
                f"action_mode: must be one of {', '.join(ACTION_MODES)}, got {self.mode!r}"
            )
        for name in ("max_wheel_speed", "wheel_radius", "turning_track"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise GymInputError(f"{name}: must be finite and > 0, got {value!r}")

    @classmethod
    def for_robot(cls, geometry: RobotGeometry, mode: str = "unicycle") -> ActionMap:
        """The action map of the robot `geometry` describes (its URDF's limits)."""
        return cls(geometry.max_wheel_speed, geometry.wheel_radius, geometry.turning_track, mode)

    @property
    def max_speed(self) -> float:
        """Body speed [m/s] of a full forward action: a wheel's rim speed at its limit."""
        return self.max_wheel_speed * self.wheel_radius

    @property
    def max_yaw_rate(self) -> float:
        """Yaw rate [rad/s] of a full turning action: the wheels at their limit, opposite."""
        return 2.0 * self.max_speed / self.turning_track

    def wheel_speeds(self, action) -> tuple[float, float]:
        """Left and right wheel speeds [rad/s] for `action`, a pair in [-1, 1].

        Raises
        ------
        GymInputError
            If `action` is not two finite numbers.
        """
        try:
            values = np.asarray(action, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            values = np.empty(0)
        if values.shape != (2,) or not np.isfinite(values).all():
            raise GymInputError(f"action: must be two finite numbers, got {action!r}")
        a, b = (float(v) for v in np.clip(values, -1.0, 1.0))
        limit = self.max_wheel_speed
        if self.mode == "wheels":
            return (a * limit, b * limit)
        v, omega = a * self.max_speed, b * self.max_yaw_rate
        half = 0.5 * omega * self.turning_track
        left, right = (v - half) / self.wheel_radius, (v + half) / self.wheel_radius
        largest = max(abs(left), abs(right))
        if largest > limit:
            scale = limit / largest
            left, right = left * scale, right * scale
        return (left, right)


@dataclass(frozen=True, slots=True)
class ObservationMap:
    """Makes an agent's observation from the run loop's `Observation`.

    The observation is a dict of float32 arrays:

    - ``scan`` (beams,): the lidar's latest ranges [m], a beam that saw nothing (``inf``,
      beyond `range_max` or nearer than the lidar's ``range_min``) read as `range_max`,
      clipped to [0, `range_max`];
    - ``goal`` (2,): the goal in the robot's frame, as distance [m] and bearing [rad]
      (counter-clockwise from the heading, in [-π, π]) in ``polar`` frame, or as x [m]
      ahead and y [m] to the left in ``cartesian`` frame; distances beyond `goal_range` are
      clipped to it;
    - ``velocity`` (2,): the robot's speed [m/s] along its heading and its yaw rate
      [rad/s], clipped to twice `max_speed` and `max_yaw_rate`.

    The goal and the velocity are the physics' ground truth, as a navigator sees them.

    Parameters
    ----------
    beams : int
        The lidar's beams.
    range_max : float
        The lidar's farthest range [m].
    goal : tuple of float
        The goal position (x, y) [m] in the world frame.
    max_speed, max_yaw_rate : float
        Full scale [m/s], [rad/s] of the action (`ActionMap`), which bounds the velocity.
    goal_frame : str
        One of `GOAL_FRAMES`.
    goal_range : float
        Distance [m] at which the goal's reading is clipped.

    Examples
    --------
    >>> from sim.core.loop import Observation, RobotState, SensorReading
    >>> from sim.core.sensors import LidarScan
    >>> state = RobotState(1.0, 0.0, math.pi / 2, 0.0, 0.5, 0.25, (0.0, 0.0), (0.0, 0.0))
    >>> scan = LidarScan((1.0, 0.0, 0.0), np.zeros(3), np.array([2.0, np.inf, 0.5]))
    >>> seen = Observation(0.0, 0, state, {"lidar": SensorReading(0.0, scan)})
    >>> features = ObservationMap(3, 30.0, (1.0, 2.0), max_speed=1.0, max_yaw_rate=4.0)
    >>> {key: value.round(3).tolist() for key, value in features(seen).items()}
    {'scan': [2.0, 30.0, 0.5], 'goal': [2.0, 0.0], 'velocity': [0.5, 0.25]}
    """

    beams: int
    range_max: float
    goal: tuple[float, float]
    max_speed: float
    max_yaw_rate: float
    goal_frame: str = "polar"
    goal_range: float = DEFAULT_GOAL_RANGE

    def __post_init__(self) -> None:
        if self.goal_frame not in GOAL_FRAMES:
            raise GymInputError(
                f"goal_frame: must be one of {', '.join(GOAL_FRAMES)}, got {self.goal_frame!r}"
            )
        if not (math.isfinite(self.goal_range) and self.goal_range > 0):
            raise GymInputError(f"goal_range: must be finite and > 0, got {self.goal_range!r}")

    def bounds(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(low, high) float32 arrays of each key, the observation space's."""
        reach = self.goal_range
        if self.goal_frame == "polar":
            goal = ([0.0, -math.pi], [reach, math.pi])
        else:
            goal = ([-reach, -reach], [reach, reach])
        fast = [_VELOCITY_BOUND * self.max_speed, _VELOCITY_BOUND * self.max_yaw_rate]
        pairs = {
            "scan": ([0.0] * self.beams, [self.range_max] * self.beams),
            "goal": goal,
            "velocity": ([-fast[0], -fast[1]], fast),
        }
        return {
            key: (np.array(low, dtype=np.float32), np.array(high, dtype=np.float32))
            for key, (low, high) in pairs.items()
        }

    def goal_distance(self, observation: Observation) -> float:
        """Distance [m] from the robot's base to the goal, unclipped."""
        state = observation.state
        return math.hypot(self.goal[0] - state.x, self.goal[1] - state.y)

    def __call__(self, observation: Observation) -> dict[str, np.ndarray]:
        """The observation of `observation`, new arrays each call.

        Raises
        ------
        GymInputError
            If `observation` holds no lidar reading of `beams` beams.
        """
        reading = observation.readings.get(LIDAR)
        if reading is None or len(reading.value.ranges) != self.beams:
            raise GymInputError(f"observation: needs a lidar reading of {self.beams} beams")
        ranges = np.nan_to_num(reading.value.ranges, posinf=self.range_max)
        scan = np.clip(ranges, 0.0, self.range_max).astype(np.float32)
        state = observation.state
        dx, dy = self.goal[0] - state.x, self.goal[1] - state.y
        cos_h, sin_h = math.cos(state.heading), math.sin(state.heading)
        ahead, left = cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy
        distance = math.hypot(ahead, left)
        reach = self.goal_range
        if self.goal_frame == "polar":
            goal = [min(distance, reach), math.atan2(left, ahead)]
        else:
            shrink = min(1.0, reach / distance) if distance > 0 else 1.0
            goal = [ahead * shrink, left * shrink]
        speed = cos_h * state.vx + sin_h * state.vy
        fast_v, fast_w = _VELOCITY_BOUND * self.max_speed, _VELOCITY_BOUND * self.max_yaw_rate
        velocity = [min(max(speed, -fast_v), fast_v), min(max(state.yaw_rate, -fast_w), fast_w)]
        return {
            "scan": scan,
            "goal": np.array(goal, dtype=np.float32),
            "velocity": np.array(velocity, dtype=np.float32),
        }


@dataclass(frozen=True, slots=True)
class RewardWeights:
    """The reward's weights: each step pays

    ``progress · (d_before − d_after) − time · Δt − collision · new_contacts
    + arrival · arrived``

    with d the distance [m] from the robot's base to the goal, Δt the simulated time [s] the
    step took, `new_contacts` the contact episodes that began in the step (any body contact
    with an obstacle or wall, read from the physics) and `arrived` 1 on the step at which the
    goal rule is met.

    Parameters
    ----------
    progress : float
        Reward [1/m] per metre closer to the goal.
    arrival : float
        Reward [-] on arrival.
    collision : float
        Penalty [-] per new contact episode.
    time : float
        Penalty [1/s] per second of simulated time.

    Examples
    --------
    >>> RewardWeights().terms(progress=0.2, elapsed=0.5, new_contacts=0, arrived=False)
    {'progress': 0.2, 'time': -0.05, 'collision': 0.0, 'arrival': 0.0}
    """

    progress: float = 1.0
    arrival: float = 10.0
    collision: float = 10.0
    time: float = 0.1

    def __post_init__(self) -> None:
        for name in ("progress", "arrival", "collision", "time"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise GymInputError(f"reward.{name}: must be a number, got {value!r}")
            if not math.isfinite(value):
                raise GymInputError(f"reward.{name}: must be finite, got {value!r}")

    @classmethod
    def of(cls, weights: RewardWeights | Mapping[str, float] | None) -> RewardWeights:
        """`weights` as `RewardWeights`: given, from a mapping of some of its fields (the
        rest default), or the defaults for None.

        Raises
        ------
        GymInputError
            On an unknown key or a value that is not a finite number.
        """
        if weights is None:
            return cls()
        if isinstance(weights, RewardWeights):
            return weights
        if not isinstance(weights, Mapping):
            raise GymInputError(f"reward: must be a mapping of weights, got {weights!r}")
        known = ("progress", "arrival", "collision", "time")
        unknown = [key for key in weights if key not in known]
        if unknown:
            raise GymInputError(
                f"reward: unknown weight {unknown[0]!r}; the weights are {', '.join(known)}"
            )
        return cls(**weights)

    def terms(
        self, *, progress: float, elapsed: float, new_contacts: int, arrived: bool
    ) -> dict[str, float]:
        """The step's reward terms, which sum to its reward.

        Parameters
        ----------
        progress : float
            How much closer [m] to the goal the step brought the robot.
        elapsed : float
            Simulated time [s] the step took.
        new_contacts : int
            Contact episodes that began in the step.
        arrived : bool
            Whether the step met the goal rule.
        """
        return {
            "progress": self.progress * progress,
            "time": -self.time * elapsed,
            "collision": -self.collision * new_contacts if new_contacts else 0.0,
            "arrival": self.arrival if arrived else 0.0,
        }
