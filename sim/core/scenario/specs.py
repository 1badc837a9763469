"""The value types a scenario is made of, and the `Scenario` they build.

Each is a frozen dataclass in SI units (metres, seconds, radians). `RobotSpec` resolves its
robot once, when it is made: everything downstream reads `RobotSpec.geometry`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import planner
from planner import Plan, Problem, Trajectory
from planner.dda import dda_point_count
from sim.core.fields import FieldError
from sim.core.resources import (
    DEFAULT_MAX_REFERENCE_POINTS,
    DEFAULT_MAX_STEPS,
    DEFAULT_MAX_URDF_MB,
    FileTooLargeError,
    megabytes,
)
from sim.core.robot import ROBOT_MODELS, RobotGeometry, load_robot_geometry
from sim.core.scenario.values import Point, as_point
from sim.core.status import RunStatus
from sim.errors import InputFileError, LimitError

__all__ = [
    "CompareSpec",
    "FieldSpec",
    "GoalSpec",
    "LidarSpec",
    "MetricSpec",
    "ObstacleSpec",
    "PlannerSpec",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "SimSpec",
]


class ScenarioError(InputFileError):
    """A scenario file that cannot be used (see `InputFileError`)."""


#: The lower clip of the BARN metric, a factor of ``t_opt``, by the challenge's version of
#: ``run.py``: 2 since 2024, 4 before (the maximum score is 1 / lower clip).
METRIC_LOWER_CLIP: dict[int, float] = {2024: 2.0, 2022: 4.0}
#: How a run's arrival is judged (`GoalSpec.rule`).
GOAL_RULES: tuple[str, ...] = ("settle", "barn")


# --- the value types a scenario is made of -----------------------------------------------


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """The robot: start pose [m, rad], cruise speed [m/s], acceleration limit [m/s²], the
    bundled model, its URDF (the model's unless given), an optional footprint radius [m]
    that overrides the URDF's, the clearance [m] within which it slows (0: never), and the
    largest URDF [MB] read.

    Making one reads its URDF, once: `geometry` is the robot's wheels, footprint, mass and
    motors, as every later stage uses them.

    Raises
    ------
    sim.core.fields.FieldError
        For ``robot.urdf``, if the URDF cannot be read or does not describe a robot with two
        driven wheels; for ``robot.max_urdf_mb``, if it is larger.
    """

    start: Point
    heading: float
    speed: float
    accel: float
    model: str
    urdf: Path | None
    radius: float | None
    regulate: float = 0.0
    max_urdf_mb: float = DEFAULT_MAX_URDF_MB
    geometry: RobotGeometry = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        urdf = ROBOT_MODELS[self.model] if self.urdf is None else self.urdf
        object.__setattr__(self, "urdf", urdf)
        try:
            geometry = load_robot_geometry(urdf, max_bytes=megabytes(self.max_urdf_mb))
        except FileTooLargeError as err:
            raise FieldError("robot.max_urdf_mb", f"the URDF {urdf} {err}") from err
        except OSError as err:
            raise FieldError("robot.urdf", f"cannot read {urdf}: {err.strerror or err}") from err
        except (ValueError, SyntaxError) as err:
            # xml.etree's ParseError is a SyntaxError.
            raise FieldError("robot.urdf", f"cannot read the robot: {err}") from err
        object.__setattr__(self, "geometry", geometry)

    @property
    def name(self) -> str:
        """The robot's name in results: its `model`, or its URDF's file name if the URDF is
        not the model's."""
        urdf = self.urdf
        if urdf is None or urdf == ROBOT_MODELS[self.model]:
            return self.model
        return urdf.name

    @property
    def footprint_radius(self) -> float:
        """Footprint radius [m] the planner plans for: `radius` if given, else the URDF's."""
        return self.geometry.footprint_radius if self.radius is None else self.radius


@dataclass(frozen=True, slots=True)
class GoalSpec:
    """The goal `position` [m], the distance [m] within which the robot may arrive, and the
    speed [m/s] and yaw rate [rad/s] it must stay below for `settle_time` [s] to have.

    `rule` says how arrival is judged: ``settle`` (within the tolerance and settled, the
    arrival time counted from the start of the run) or ``barn`` (as the BARN challenge's
    ``run.py`` judges it: the clock starts once the robot has moved 0.1 m, and the run
    succeeds on entering the tolerance, both read at the script's polling rate; see
    `sim.core.observers.BarnWatch`).
    """

    position: Point
    tolerance: float
    settle_speed: float = 0.01
    settle_yaw_rate: float = 0.05
    settle_time: float = 0.1
    rule: str = "settle"


@dataclass(frozen=True, slots=True)
class PlannerSpec:
    """Planning method, clearance [m], turning radius [m], DDA step [m] and the most DDA
    points of a reference, and the options of `method` that are not keys of the schema (a
    plugin's, such as OMPL's ``time_limit``), as ``(name, value)`` pairs."""

    method: str
    clearance: float
    turn_radius: float
    resolution: float
    max_reference_points: int = DEFAULT_MAX_REFERENCE_POINTS
    method_options: tuple[tuple[str, Any], ...] = ()

    @property
    def options(self) -> dict[str, Any]:
        """Keyword options for `planner.plan` with `method`."""
        return {"turn_radius": self.turn_radius, **dict(self.method_options)}

    def options_for(self, method: str) -> dict[str, Any]:
        """Keyword options for `planner.plan` with `method`, which may not be this table's:
        ``turn_radius`` (every method ignores it but the one that turns), and those of
        `method_options` that `method` takes too."""
        if method == self.method:
            return self.options
        takes = planner.method_options(method) if self.method_options else {}
        shared = {k: v for k, v in self.method_options if k in takes}
        return {"turn_radius": self.turn_radius, **shared}


@dataclass(frozen=True, slots=True)
class ObstacleSpec:
    """A fixed cylinder: `center` [m], `radius` [m] and `height` [m]."""

    center: Point
    radius: float
    height: float


@dataclass(frozen=True, slots=True)
class SimSpec:
    """Physics time step [s], the simulated time [s] after which a run times out, and the
    most physics steps a run may take."""

    timestep: float
    max_time: float
    max_steps: int = DEFAULT_MAX_STEPS


@dataclass(frozen=True, slots=True)
class FieldSpec:
    """The field's walls: `bounds` (xmin, ymin, xmax, ymax) [m] of the rectangle the robot
    stays inside, or None for an open field."""

    bounds: tuple[float, float, float, float] | None


@dataclass(frozen=True, slots=True)
class MetricSpec:
    """The BARN challenge's navigation metric: a reference path's length [m], the speed [m/s]
    that makes it the optimal time, the factor that caps the time it is scored against, and
    the challenge's `version` of the formula, which sets the lower clip (`lower_clip`):
    ``t_opt / clip(t, 2 t_opt, 8 t_opt)`` since 2024, ``clip(t, 4 t_opt, 8 t_opt)`` before.

    Examples
    --------
    >>> metric = MetricSpec(reference_length=10.0, reference_speed=2.0, clip_factor=8.0)
    >>> metric.optimal_time, metric.score(None), metric.score(5.0), metric.score(80.0)
    (5.0, 0.0, 0.5, 0.125)
    >>> MetricSpec(10.0, 2.0, 8.0, version=2022).score(5.0)
    0.25
    """

    reference_length: float
    reference_speed: float
    clip_factor: float
    version: int = 2024

    @property
    def lower_clip(self) -> float:
        """The factor of ``t_opt`` below which a time scores as that time: 2, or 4 in 2022."""
        return METRIC_LOWER_CLIP[self.version]

    @property
    def optimal_time(self) -> float:
        """``t_opt`` [s]: the reference length over the reference speed."""
        return self.reference_length / self.reference_speed

    def score(self, arrival_time: float | None) -> float:
        """``success · t_opt / clip(t, lower_clip · t_opt, clip_factor · t_opt)``; 0 without
        arrival.

        Parameters
        ----------
        arrival_time : float or None
            Arrival time [s] of a run that arrived; None for any other run.
        """
        if arrival_time is None:
            return 0.0
        optimal = self.optimal_time
        lowest = self.lower_clip * optimal
        return optimal / min(max(arrival_time, lowest), self.clip_factor * optimal)


@dataclass(frozen=True, slots=True)
class LidarSpec:
    """A planar lidar: `beams` over `fov` [rad] centred on `mount_yaw` [rad] at `mount`
    (x, y) [m] in the robot's frame, ranges from `range_min` to `range_max` [m], `rate`
    [Hz] scans a second with Gaussian noise of `noise` [m] seeded with `seed`, cast by
    `caster` (``exact`` or ``pybullet``, whose rays run at `height` [m]). The defaults are
    the Hokuyo UST-10 of BARN's Jackal."""

    beams: int
    fov: float
    range_min: float
    range_max: float
    rate: float
    noise: float
    seed: int
    mount: Point
    mount_yaw: float
    height: float
    caster: str

    def __post_init__(self) -> None:
        if not self.range_min < self.range_max:
            raise FieldError(
                "sensor.lidar.range_max",
                f"must be > range_min {self.range_min:g}, got {self.range_max:g}",
            )


@dataclass(frozen=True, slots=True)
class CompareSpec:
    """Target positions [m] and methods for the comparison of planners (the paper's Fig. 8)."""

    targets: tuple[Point, ...]
    methods: tuple[str, ...]


# --- the scenario --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Scenario:
    """A validated scenario file.

    Attributes
    ----------
    name : str
        Name used in reports.
    path : pathlib.Path
        The file it was read from.
    robot, goal, planner, sim : RobotSpec, GoalSpec, PlannerSpec, SimSpec
        Its tables.
    obstacles : tuple of ObstacleSpec
        Its ``[[obstacles]]``, in file order.
    field : FieldSpec
        Its ``[field]`` table: the walls, if it has any.
    metric : MetricSpec or None
        Its ``[metric]`` table, if it has one: runs then report the BARN metric.
    compare : CompareSpec or None
        Its ``[compare]`` table, if it has one.
    lidar : LidarSpec or None
        Its ``[sensor.lidar]`` table, if it has one.
    overrides : tuple of (str, object)
        The values given on the command line (``--set KEY=VALUE``) in place of the file's.
    """

    name: str
    path: Path
    robot: RobotSpec
    goal: GoalSpec
    planner: PlannerSpec
    obstacles: tuple[ObstacleSpec, ...]
    sim: SimSpec
    field: FieldSpec
    metric: MetricSpec | None
    compare: CompareSpec | None
    lidar: LidarSpec | None = None
    overrides: tuple[tuple[str, Any], ...] = ()

    def robot_radius(self) -> float:
        """Footprint radius [m] the planner plans for (`RobotSpec.footprint_radius`)."""
        return self.robot.footprint_radius

    def problem(self, robot_radius: float) -> Problem:
        """The planning problem for a robot of footprint `robot_radius` [m].

        Obstacles are inflated by ``robot_radius + planner.clearance``.

        Raises
        ------
        ScenarioError
            If the start or the goal lies inside an inflated obstacle.
        """
        return scenario_problem(self, robot_radius, str(self.path), "goal.position")

    def plan(self, method: str | None = None) -> Plan:
        """Plan this scenario with `method` (default: its own) and its planner options.

        Raises
        ------
        ScenarioError
            If the start or goal lies inside an obstacle.
        planner.PlannerError
            If `method` is unknown.
        """
        problem = self.problem(self.robot_radius())
        chosen = method or self.planner.method
        return planner.plan(problem, chosen, **self.planner.options_for(chosen))

    def check_reference_size(self, trajectory: Trajectory) -> int:
        """The DDA points of the reference along `trajectory` at ``planner.resolution``,
        counted before any is made.

        Raises
        ------
        sim.errors.LimitError
            If they are more than ``planner.max_reference_points``.
        """
        resolution = self.planner.resolution
        count = dda_point_count(trajectory, resolution)
        limit = self.planner.max_reference_points
        if count > limit:
            raise LimitError(
                str(self.path), "planner.max_reference_points",
                f"the path of {trajectory.length:.6g} m takes {count:.3g} DDA points of "
                f"planner.resolution {resolution:g} m, more than the limit of {limit}; raise "
                "planner.max_reference_points or planner.resolution",
            )  # fmt: skip
        return count

    def nav_metric(self, status: str, arrival_time: float | None) -> float | None:
        """The BARN navigation metric of a run that ended with `status` at `arrival_time` [s],
        or None if the scenario has no ``[metric]`` table (see `MetricSpec.score`)."""
        if self.metric is None:
            return None
        return self.metric.score(arrival_time if status == RunStatus.ARRIVED else None)

    def with_goal(self, position: Point) -> Scenario:
        """The same scenario with the goal moved to `position` [m], as a comparison does."""
        try:
            point = as_point(list(position), "goal.position")
        except FieldError as err:
            raise ScenarioError(str(self.path), err.field, err.reason) from None
        return dataclasses.replace(self, goal=dataclasses.replace(self.goal, position=point))


def scenario_problem(
    scenario: Scenario, robot_radius: float, source: str, goal_field: str
) -> Problem:
    """`scenario`'s planning problem; an invalid start or goal is refused as `goal_field`."""
    disks = tuple(planner.Disk(o.center, o.radius) for o in scenario.obstacles)
    try:
        return Problem(
            start=scenario.robot.start,
            goal=scenario.goal.position,
            obstacles=disks,
            inflation=robot_radius + scenario.planner.clearance,
            bounds=scenario.field.bounds,
        )
    except planner.InvalidProblemError as err:
        named = {"start": "robot.start", "goal": goal_field}
        field = named.get(err.field, err.field) if err.field is not None else None
        raise ScenarioError(source, field, err.reason) from err
