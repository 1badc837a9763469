"""``dwa`` and ``dwa-fast``: the dynamic window approach on the lidar's points, configured as the
BARN challenge's baselines are (ROS ``move_base`` with ``navfn`` and ``base_local_planner``'s
``TrajectoryPlannerROS``, ``dwa: true``).

What it does, as ``base_local_planner`` does it:

- **Costmap.** Lidar points within ``obstacle_range`` mark cells of a grid (``resolution``);
  every cell's cost is costmap_2d's inflation of its distance d to the nearest marked cell:
  254 (lethal) on a marked cell, 253 within the footprint's inscribed radius, then
  ``252 exp(-cost_scaling_factor (d - inscribed))`` out to ``inflation_radius``, 0 beyond.
  Unseen cells are free. The world is static, so marks are never cleared.
- **Global plan** (``navfn``'s role). A shortest path on the grid from the robot to the
  goal, 8-connected, each cell costing ``50 + 0.8 cost`` and cells of cost >= 253 blocked,
  replanned every ``global_period`` [s] (see Notes).
- **Local maps.** In a ``local_size`` window around the robot, the distance of every free
  cell to the plan (path map) and to the local goal, the last plan point in the window
  (goal map), through cells of cost < 253, 4-connected, in metres (``meter_scoring``).
- **Samples.** Within the dynamic window ``v ± acc_lim · (1 / controller_frequency)``,
  ``vx_samples`` × ``vtheta_samples`` velocity pairs (``min_vel_x`` to ``max_vel_x``,
  ``min_vel_theta`` to ``max_vel_theta``, straight ones included), then ``vtheta_samples``
  in-place rotations of at least ``min_in_place_vel_theta``.
- **Scoring.** Each sample is rolled out at constant velocity for ``sim_time`` in steps of
  ``sim_granularity`` [m] (``angular_sim_granularity`` [rad]); it is invalid if the
  footprint's outline (padded by ``footprint_padding``) touches a lethal cell at any step,
  or a point has no path or goal distance. Otherwise its cost is
  ``pdist_scale · path_dist + gdist_scale · goal_dist + occdist_scale · resolution ·
  occ_cost``, the distances [m] at its last point and ``occ_cost`` the largest cell cost
  under the outline or the centre along it (``meter_scoring`` multiplies each scale by the
  resolution, and the distances are then in metres).
  The cheapest forward sample wins; an in-place rotation wins if no forward sample is valid
  or it is at least as cheap and its end, ``heading_lookahead`` ahead, is nearer the goal.
- **Goal.** Within ``xy_goal_tolerance`` of the goal the robot stops (the goal has no
  heading to turn to).
- **Escape.** With no valid sample, the robot backs up at ``escape_vel`` until it has moved
  ``escape_reset_dist`` or turned ``escape_reset_theta``, trying rotations meanwhile.

Notes
-----
Departures from the ROS stack, for speed or because they do not apply: the global plan is
Dijkstra on the grid rather than navfn's wavefront interpolation, and is replanned every
``global_period`` (0.5 s) and whenever a new mark lands on it, not at ``planner_frequency``
(20 Hz); the costmaps are one grid over the start-goal box (with ``global_margin``), not a
40 m static map and a rolling window; move_base's recovery behaviours (costmap clearing,
rotate recovery) and the oscillation flags are left out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from sim.core.loop import Observation, WheelCommand
from sim.core.odometry import POSE_SOURCES, PoseSource
from sim.core.sensors import LIDAR

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["DWA", "DWA_FAST", "DWAConfig", "DWANavigator", "footprint_cost", "inflation_cost"]

LETHAL = 254
INSCRIBED = 253
#: navfn's cost of a free cell and the factor on the costmap's cost.
_NEUTRAL = 50.0
_FACTOR = 0.8

#: The BARN challenge's Jackal footprint (costmap_common_params.yaml) [m].
JACKAL_FOOTPRINT: tuple[tuple[float, float], ...] = (
    (-0.21, -0.165), (-0.21, 0.165), (0.21, 0.165), (0.21, -0.165),
)  # fmt: skip


@dataclass(frozen=True, slots=True)
class DWAConfig:
    """The parameters of the challenge's DWA stack, with its values as defaults
    (``base_local_planner_params.yaml``, ``costmap_common_params.yaml``,
    ``move_base_params.yaml``).

    Velocities are in m/s and rad/s, accelerations in m/s² and rad/s², lengths in m,
    frequencies in Hz, periods in s. `footprint` is a polygon in the robot's frame, None for
    the robot's footprint circle; `pose` is ``physics`` or ``odometry``.
    """

    max_vel_x: float = 0.5
    min_vel_x: float = 0.1
    max_vel_theta: float = 1.57
    min_vel_theta: float = -1.57
    min_in_place_vel_theta: float = 0.314
    acc_lim_x: float = 10.0
    acc_lim_theta: float = 20.0
    escape_vel: float = -0.5
    escape_reset_dist: float = 0.1
    escape_reset_theta: float = 0.1
    oscillation_reset_dist: float = 0.05
    sim_time: float = 2.0
    sim_granularity: float = 0.02
    angular_sim_granularity: float = 0.02
    vx_samples: int = 6
    vtheta_samples: int = 20
    controller_frequency: float = 20.0
    pdist_scale: float = 0.75
    gdist_scale: float = 1.0
    occdist_scale: float = 0.1
    heading_lookahead: float = 0.325
    xy_goal_tolerance: float = 0.25
    footprint: tuple[tuple[float, float], ...] | None = JACKAL_FOOTPRINT
    footprint_padding: float = 0.1
    inflation_radius: float = 0.30
    cost_scaling_factor: float = 10.0
    obstacle_range: float = 2.5
    resolution: float = 0.05
    local_size: float = 10.0
    global_period: float = 0.5
    global_margin: float = 3.0
    pose: str = "physics"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ("footprint", "pose"):
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{f.name}: must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"{f.name}: must be finite, got {value}")
        for name in ("vx_samples", "vtheta_samples"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 2:
                raise ValueError(f"{name}: must be an integer >= 2, got {value!r}")
        positive = (
            "max_vel_x", "max_vel_theta", "sim_time", "sim_granularity", "controller_frequency",
            "angular_sim_granularity", "resolution", "local_size", "global_period",
            "inflation_radius", "obstacle_range",
        )  # fmt: skip
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        if not 0 <= self.min_vel_x <= self.max_vel_x:
            raise ValueError(
                f"min_vel_x: must be in [0, max_vel_x {self.max_vel_x:g}], got {self.min_vel_x}"
            )
        if not self.min_vel_theta < self.max_vel_theta:
            raise ValueError("min_vel_theta: must be < max_vel_theta")
        if self.pose not in POSE_SOURCES:
            raise ValueError(f"pose: must be one of {', '.join(POSE_SOURCES)}, got {self.pose!r}")
        if self.footprint is not None and len(self.footprint) < 3:
            raise ValueError("footprint: a polygon needs at least 3 corners")


#: The challenge's DWA baseline, and its Fast-DWA (twice the speed, twice the speed samples).
DWA = DWAConfig()
DWA_FAST = dataclasses.replace(DWA, max_vel_x=1.0, vx_samples=12)


def inflation_cost(distance: np.ndarray, inscribed: float, config: DWAConfig) -> np.ndarray:
    """costmap_2d's cost [0, 254] of cells at `distance` [m] from the nearest obstacle cell.

    Examples
    --------
    >>> inflation_cost(np.array([0.0, 0.1, 0.265, 0.28, 0.4]), 0.265, DWA).tolist()
    [254, 253, 253, 216, 0]
    """
    distance = np.asarray(distance, dtype=float)
    factor = np.exp(-config.cost_scaling_factor * (distance - inscribed))
    cost = np.where(distance <= config.inflation_radius, np.floor((INSCRIBED - 1) * factor), 0)
    cost = np.where(distance <= inscribed, INSCRIBED, cost)
    return np.where(distance <= 0, LETHAL, cost).astype(np.int64)


def _padded(polygon: np.ndarray, padding: float) -> np.ndarray:
    """Each corner moved `padding` [m] outwards, as costmap_2d's padFootprint does."""
    return polygon + np.sign(polygon) * padding


def _outline(polygon: np.ndarray, spacing: float) -> np.ndarray:
    """Points along the polygon's edges at most `spacing` [m] apart, corners included."""
    points = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        count = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        t = np.arange(count)[:, None] / count
        points.append(a + t * (b - a))
    return np.vstack(points)


def _inscribed(polygon: np.ndarray) -> float:
    """Distance [m] from the origin to the polygon's nearest edge."""
    best = math.inf
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        edge = b - a
        t = np.clip(-(a @ edge) / (edge @ edge), 0.0, 1.0)
        best = min(best, float(np.hypot(*(a + t * edge))))
    return best


def footprint_cost(costs: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The cost of each footprint placement: -1 if one of its cells (..., k, 2: row and
    column into `costs`, -1 off the grid) is lethal or off the grid, else the largest cost.

    Examples
    --------
    >>> costs = np.array([[0, 10], [254, 0]])
    >>> footprint_cost(costs, np.array([[[0, 0], [0, 1]], [[0, 0], [1, 0]]])).tolist()
    [10, -1]
    """
    rows, columns = cells[..., 0], cells[..., 1]
    inside = (rows >= 0) & (rows < costs.shape[0]) & (columns >= 0) & (columns < costs.shape[1])
    values = np.where(inside, costs[np.clip(rows, 0, costs.shape[0] - 1),
                                    np.clip(columns, 0, costs.shape[1] - 1)], LETHAL)  # fmt: skip
    worst = values.max(axis=-1)
    return np.where(worst >= LETHAL, -1, worst)


class _Grid:
    """The costmap: marks of lidar points on a grid over a box, and their inflation."""

    def __init__(self, box: tuple[float, float, float, float], resolution: float) -> None:
        xmin, ymin, xmax, ymax = box
        self.origin = np.array([xmin, ymin])
        self.resolution = resolution
        self.shape = (
            max(1, math.ceil((ymax - ymin) / resolution)),
            max(1, math.ceil((xmax - xmin) / resolution)),
        )
        self.marks = np.zeros(self.shape, dtype=bool)

    def cell(self, points: np.ndarray) -> np.ndarray:
        """Row and column (..., 2) of world points (..., 2) [m]; -1 off the grid."""
        index = np.floor((points - self.origin) / self.resolution).astype(np.int64)[..., ::-1]
        off = (index < 0) | (index >= np.array(self.shape))
        return np.where(off.any(axis=-1, keepdims=True), -1, index)

    def centre(self, cells: np.ndarray) -> np.ndarray:
        """World points [m] of cell centres (..., 2: row, column)."""
        return self.origin + (cells[..., ::-1] + 0.5) * self.resolution

    def mark(self, points: np.ndarray) -> int:
        """Mark the cells of `points`; returns how many were new (a cell counted once, however
        many of the points fall in it)."""
        cells = self.cell(points)
        cells = cells[cells[:, 0] >= 0]
        fresh = cells[~self.marks[cells[:, 0], cells[:, 1]]]
        self.marks[cells[:, 0], cells[:, 1]] = True
        return len(np.unique(fresh, axis=0))

    def costs(self, window: tuple[slice, slice], inscribed: float, config: DWAConfig) -> np.ndarray:
        """Inflated costs of the cells of `window`, from the marks within reach of it."""
        pad = math.ceil(config.inflation_radius / self.resolution) + 1
        rows, columns = window
        r0, r1 = max(rows.start - pad, 0), min(rows.stop + pad, self.shape[0])
        c0, c1 = max(columns.start - pad, 0), min(columns.stop + pad, self.shape[1])
        marks = self.marks[r0:r1, c0:c1]
        if marks.any():
            distance = ndimage.distance_transform_edt(~marks) * self.resolution
        else:
            distance = np.full(marks.shape, np.inf)
        cost = inflation_cost(distance, inscribed, config)
        return cost[rows.start - r0 : rows.stop - r0, columns.start - c0 : columns.stop - c0]


def _grid_graph(free: np.ndarray, diagonal: bool, weights: np.ndarray | None = None):
    """The graph of the free cells of a grid, 4- or 8-connected; edge weights are the step
    length [cells] times the mean of the two cells' `weights` (1 without)."""
    rows, columns = free.shape
    index = np.arange(rows * columns).reshape(rows, columns)
    steps = [(0, 1, 1.0), (1, 0, 1.0)]
    if diagonal:
        steps += [(1, 1, math.sqrt(2.0)), (1, -1, math.sqrt(2.0))]
    sources, targets, lengths = [], [], []
    for dr, dc, length in steps:
        c_from = slice(max(0, -dc), columns - max(0, dc))
        c_to = slice(max(0, dc), columns - max(0, -dc) if dc < 0 else columns)
        a = index[: rows - dr, c_from]
        b = index[dr:, c_to]
        ok = free[: rows - dr, c_from] & free[dr:, c_to]
        a, b = a[ok], b[ok]
        weight = np.full(len(a), length)
        if weights is not None:
            flat = weights.ravel()
            weight = weight * 0.5 * (flat[a] + flat[b])
        sources += [a, b]
        targets += [b, a]
        lengths += [weight, weight]
    source = np.concatenate(sources)
    target = np.concatenate(targets)
    return csr_matrix((np.concatenate(lengths), (source, target)), shape=(rows * columns,) * 2)


class DWANavigator:
    """The dynamic window approach on the lidar's points (see the module's description).

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario; it must declare a lidar. The navigator reads the start, the goal, the
        robot's wheels and the lidar's mount from it, never its obstacles.
    config : DWAConfig
        The parameters; `DWA` or `DWA_FAST`.

    Raises
    ------
    ValueError
        If the scenario has no lidar.
    """

    def __init__(self, scenario: Scenario, config: DWAConfig = DWA) -> None:
        if scenario.lidar is None:
            raise ValueError("dwa needs a lidar: the scenario has no [sensor.lidar]")
        self.config = config
        geometry = scenario.robot.geometry
        self._radius = geometry.wheel_radius
        self._half_track = 0.5 * geometry.turning_track
        self._wheel_limit = geometry.max_wheel_speed
        self._lidar = scenario.lidar
        self._goal = np.array(scenario.goal.position, dtype=float)
        start = np.array(scenario.robot.start, dtype=float)
        pose = (float(start[0]), float(start[1]), float(scenario.robot.heading))
        self._pose = PoseSource(config.pose, geometry, pose)
        if config.footprint is None:
            angles = np.linspace(0, 2 * math.pi, 16, endpoint=False)
            polygon = scenario.robot_radius() * np.column_stack([np.cos(angles), np.sin(angles)])
        else:
            polygon = np.asarray(config.footprint, dtype=float)
        self._polygon = _padded(polygon, config.footprint_padding)
        self._inscribed = _inscribed(self._polygon)
        self._outline = np.vstack([[0.0, 0.0], _outline(self._polygon, config.resolution)])
        low = np.minimum(start, self._goal) - config.global_margin
        high = np.maximum(start, self._goal) + config.global_margin
        self._grid = _Grid((*low, *high), config.resolution)
        self._plan: np.ndarray | None = None
        self._planned_at = -math.inf
        self._escape: tuple[float, float, float] | None = None
        # TrajectoryPlanner's oscillation flags: which in-place rotations are ruled out
        # until the robot has moved oscillation_reset_dist from where they were set.
        self._flags = {"rotating_left": False, "rotating_right": False,
                       "stuck_left": False, "stuck_right": False}  # fmt: skip
        self._flags_at: tuple[float, float] = (float(start[0]), float(start[1]))
        self.plans: list[tuple[float, np.ndarray]] = []
        self.replans = 0

    @property
    def period(self) -> float:
        return 1.0 / self.config.controller_frequency

    @property
    def speed(self) -> float:
        """The top forward speed [m/s] it drives at: ``max_vel_x``."""
        return self.config.max_vel_x

    @property
    def mapped_points(self) -> np.ndarray:
        """The centres (n, 2) [m] of the cells the lidar has marked."""
        return self._grid.centre(np.argwhere(self._grid.marks))

    @property
    def global_plan(self) -> np.ndarray | None:
        """The global plan's points (n, 2) [m], None before the first."""
        return self._plan

    # --- the cycle -------------------------------------------------------------------------

    def command(self, observation: Observation) -> WheelCommand:
        x, y, heading = self._pose.pose(observation)
        state = observation.state
        left, right = state.wheel_speeds
        vx = 0.5 * (left + right) * self._radius
        vtheta = (right - left) * self._radius / (2.0 * self._half_track)
        reading = observation.readings.get(LIDAR)
        fresh = 0
        if reading is not None:
            fresh = self._mark(reading.value, (x, y, heading))
        t = observation.time
        if (
            self._plan is None
            or t - self._planned_at >= self.config.global_period - 1e-9
            or (fresh and self._plan_blocked((x, y)))
        ):
            self._global_plan((x, y), t)
        if math.hypot(*(self._goal - (x, y))) <= self.config.xy_goal_tolerance:
            return WheelCommand(0.0, 0.0)  # at the goal, as far as the planner cares
        v, w = self._local((x, y, heading), vx, vtheta)
        return self._wheels(v, w)

    def _wheels(self, v: float, w: float) -> WheelCommand:
        half = w * self._half_track
        left = (v - half) / self._radius
        right = (v + half) / self._radius
        peak = max(abs(left), abs(right))
        if peak > self._wheel_limit:
            left *= self._wheel_limit / peak
            right *= self._wheel_limit / peak
        return WheelCommand(left, right)

    def _mark(self, scan, pose) -> int:
        if self._pose.kind == "physics":
            ox, oy, oh = scan.origin
        else:
            mx, my = self._lidar.mount
            x, y, heading = pose
            cos_h, sin_h = math.cos(heading), math.sin(heading)
            ox, oy = x + cos_h * mx - sin_h * my, y + sin_h * mx + cos_h * my
            oh = heading + self._lidar.mount_yaw
        ranges = scan.ranges
        near = np.isfinite(ranges) & (ranges <= self.config.obstacle_range)
        directions = oh + scan.angles[near]
        r = ranges[near]
        points = np.column_stack([ox + r * np.cos(directions), oy + r * np.sin(directions)])
        return self._grid.mark(points)

    # --- the global plan (navfn's role) ------------------------------------------------------

    def _plan_blocked(self, at: tuple[float, float]) -> bool:
        """True if a cell of the plan ahead, beyond the robot's own neighbourhood, is now
        within the inscribed radius of an obstacle."""
        if self._plan is None:
            return True
        near = self._inscribed + self.config.inflation_radius
        ahead = self._plan[np.hypot(*(self._plan - at).T) > near]
        cells = self._grid.cell(ahead)
        cells = cells[cells[:, 0] >= 0]
        if not len(cells):
            return False
        rows, columns = cells[:, 0], cells[:, 1]
        window = (slice(int(rows.min()), int(rows.max()) + 1),
                  slice(int(columns.min()), int(columns.max()) + 1))  # fmt: skip
        costs = self._grid.costs(window, self._inscribed, self.config)
        return bool((costs[rows - window[0].start, columns - window[1].start] >= INSCRIBED).any())

    def _global_plan(self, at: tuple[float, float], t: float) -> None:
        grid = self._grid
        self._planned_at = t
        everything = (slice(0, grid.shape[0]), slice(0, grid.shape[1]))
        costs = grid.costs(everything, self._inscribed, self.config)
        start = grid.cell(np.array(at))
        goal = grid.cell(self._goal)
        if start[0] < 0 or goal[0] < 0:
            self._keep_or_straight(at)
            return
        free = costs < INSCRIBED
        free[start[0], start[1]] = True  # navfn clears the robot's own cell
        weights = (_NEUTRAL + _FACTOR * np.minimum(costs, INSCRIBED - 1)) / _NEUTRAL
        graph = _grid_graph(free, diagonal=True, weights=weights)
        columns = grid.shape[1]
        source = int(goal[0] * columns + goal[1])
        target = int(start[0] * columns + start[1])
        if not free[goal[0], goal[1]]:
            self._keep_or_straight(at)
            return
        distance, predecessors = dijkstra(
            graph, indices=source, return_predecessors=True, min_only=False
        )
        if not np.isfinite(distance[target]):
            self._keep_or_straight(at)
            return
        chain = [target]
        while chain[-1] != source:
            chain.append(int(predecessors[chain[-1]]))
        cells = np.column_stack(np.divmod(np.array(chain), columns))
        points = grid.centre(cells)
        points[0] = at
        points[-1] = self._goal
        self._set_plan(points, t)

    def _keep_or_straight(self, at: tuple[float, float]) -> None:
        """No plan found: keep the last one, as move_base does, or head straight for the goal
        before there is any."""
        if self._plan is None:
            self._set_plan(np.array([at, self._goal], dtype=float), self._planned_at)

    def _set_plan(self, points: np.ndarray, t: float) -> None:
        if self._plan is not None:
            self.replans += 1
        self._plan = points
        self.plans.append((t, points))

    # --- the local planner -------------------------------------------------------------------

    def _local(self, pose: tuple[float, float, float], vx: float, vtheta: float):
        config = self.config
        grid = self._grid
        x, y, heading = pose
        half = round(0.5 * config.local_size / grid.resolution)
        centre = grid.cell(np.array([x, y]))
        if centre[0] < 0:
            centre = np.clip(
                np.floor((np.array([y, x]) - grid.origin[::-1]) / grid.resolution).astype(int),
                0, np.array(grid.shape) - 1,
            )  # fmt: skip
        rows = slice(max(int(centre[0]) - half, 0), min(int(centre[0]) + half, grid.shape[0]))
        columns = slice(max(int(centre[1]) - half, 0), min(int(centre[1]) + half, grid.shape[1]))
        costs = grid.costs((rows, columns), self._inscribed, config)
        offset = np.array([rows.start, columns.start])
        path_map, goal_map = self._distance_maps(costs, offset, (x, y))

        samples = self._samples(vx, vtheta, float(np.hypot(*(self._goal - (x, y)))))
        best = self._score(samples, pose, costs, offset, path_map, goal_map)
        flags = self._flags
        if best is not None and best[0] <= 0:
            # As TrajectoryPlanner does: once it has rotated both ways without moving, the
            # way it turned first is ruled out (its names, swapped as in its code).
            if best[1] < 0:
                flags["stuck_right"] |= flags["rotating_right"]
                flags["rotating_left"] = True
            elif best[1] > 0:
                flags["stuck_left"] |= flags["rotating_left"]
                flags["rotating_right"] = True
        if math.hypot(x - self._flags_at[0], y - self._flags_at[1]) > config.oscillation_reset_dist:
            for name in flags:
                flags[name] = False
            self._flags_at = (x, y)
        if best is not None and self._escape is not None:
            sx, sy, sh = self._escape
            turned = abs(math.remainder(heading - sh, 2 * math.pi))
            if math.hypot(x - sx, y - sy) > config.escape_reset_dist or (
                turned > config.escape_reset_theta
            ):
                self._escape = None
        if best is not None:
            return best
        if self._escape is None:
            self._escape = (x, y, heading)
        return (config.escape_vel, 0.0)

    def _distance_maps(self, costs: np.ndarray, offset: np.ndarray, at):
        """Distances [m] of the window's cells to the plan and to the local goal, through
        cells of cost < 253; inf where none reaches."""
        grid = self._grid
        free = costs < INSCRIBED
        plan = self._plan
        assert plan is not None  # the cycle plans before it scores
        cells = grid.cell(plan) - offset
        inside = (
            (cells[:, 0] >= 0) & (cells[:, 0] < costs.shape[0])
            & (cells[:, 1] >= 0) & (cells[:, 1] < costs.shape[1])
        )  # fmt: skip
        # The plan from the point nearest the robot on (the part behind it is pruned).
        nearest = int(np.argmin(np.hypot(*(plan - at).T)))
        inside[:nearest] = False
        if not inside.any():
            blocked = np.full(costs.shape, np.inf)
            return blocked, blocked
        # The plan's run inside the window, up to where it first leaves it.
        first = int(np.argmax(inside))
        run = inside[first:]
        end = first + (int(np.argmin(run)) if not run.all() else len(run))
        path_cells = cells[first:end]
        path_cells = path_cells[free[path_cells[:, 0], path_cells[:, 1]]]
        goal = cells[end - 1]
        graph = _grid_graph(free, diagonal=False)
        columns = costs.shape[1]
        maps = []
        for sources in (path_cells, goal[None] if free[goal[0], goal[1]] else path_cells[-1:]):
            if not len(sources):
                maps.append(np.full(costs.shape, np.inf))
                continue
            flat = sources[:, 0] * columns + sources[:, 1]
            distance = dijkstra(graph, indices=np.unique(flat), unweighted=True, min_only=True)
            maps.append(distance.reshape(costs.shape) * grid.resolution)
        return maps[0], maps[1]

    def _samples(self, vx: float, vtheta: float, goal_distance: float) -> np.ndarray:
        """The velocity samples (n, 2) in the order TrajectoryPlanner tries them, with a
        flag column: 1 for the in-place rotations."""
        c = self.config
        period = 1.0 / c.controller_frequency
        top = min(c.max_vel_x, goal_distance / c.sim_time)
        top = max(min(top, vx + c.acc_lim_x * period), c.min_vel_x)
        low = max(c.min_vel_x, vx - c.acc_lim_x * period)
        high_w = min(c.max_vel_theta, vtheta + c.acc_lim_theta * period)
        low_w = max(c.min_vel_theta, vtheta - c.acc_lim_theta * period)
        rows = []
        forward: list[float] = []
        if self._escape is None:
            forward = np.linspace(low, top, c.vx_samples).tolist()
        for v in forward:
            rows.append((v, 0.0, 0.0))
            rows.extend((v, w, 0.0) for w in np.linspace(low_w, high_w, c.vtheta_samples)[:-1])
        step = (high_w - low_w) / (c.vtheta_samples - 1)
        for w in np.linspace(low_w, high_w, c.vtheta_samples):
            if abs(w) <= step:  # TrajectoryPlanner skips the slowest rotations
                continue
            limited = max(w, c.min_in_place_vel_theta) if w > 0 else min(
                w, -c.min_in_place_vel_theta
            )  # fmt: skip
            rows.append((0.0, limited, 1.0))
        return np.array(rows, dtype=float).reshape(-1, 3)

    def _score(self, samples, pose, costs, offset, path_map, goal_map):
        """The chosen (v, w) [m/s, rad/s], or None if no sample is valid."""
        c = self.config
        if not len(samples):
            return None
        x, y, heading = pose
        v, w, rotation = samples.T
        steps = np.maximum(
            np.rint(np.maximum(np.abs(v) * c.sim_time / c.sim_granularity,
                               np.abs(w) / c.angular_sim_granularity)).astype(int), 1,
        )  # fmt: skip
        longest = int(steps.max())
        k = np.arange(longest)
        dt = c.sim_time / steps
        # Constant velocities, integrated as TrajectoryPlanner does (Euler, heading first used).
        theta = heading + w[:, None] * dt[:, None] * k[None, :]
        dx = v[:, None] * np.cos(theta) * dt[:, None]
        dy = v[:, None] * np.sin(theta) * dt[:, None]
        px = x + np.concatenate([np.zeros((len(v), 1)), np.cumsum(dx, axis=1)[:, :-1]], axis=1)
        py = y + np.concatenate([np.zeros((len(v), 1)), np.cumsum(dy, axis=1)[:, :-1]], axis=1)
        valid_step = k[None, :] < steps[:, None]
        # Only the steps each rollout takes, flattened.
        which, step = np.nonzero(valid_step)
        sx_, sy_, st_ = px[which, step], py[which, step], theta[which, step]
        ox, oy = self._outline[:, 0].astype(np.float32), self._outline[:, 1].astype(np.float32)
        # Costs padded with a lethal border: a cell off the window reads lethal, as off the
        # map does in ROS.
        rows, columns = costs.shape
        padded = np.full((rows + 2, columns + 2), LETHAL, dtype=np.int16)
        padded[1:-1, 1:-1] = costs
        flat = padded.ravel()
        res = self._grid.resolution
        x0 = self._grid.origin[0] + (offset[1] - 1) * res
        y0 = self._grid.origin[1] + (offset[0] - 1) * res
        gx = ((sx_ - x0) / res).astype(np.float32)[:, None]
        gy = ((sy_ - y0) / res).astype(np.float32)[:, None]
        cx = (np.cos(st_) / res).astype(np.float32)[:, None]
        sn = (np.sin(st_) / res).astype(np.float32)[:, None]
        col = np.floor(gx + cx * ox - sn * oy).astype(np.int32)
        row = np.floor(gy + sn * ox + cx * oy).astype(np.int32)
        np.clip(col, 0, columns + 1, out=col)
        np.clip(row, 0, rows + 1, out=row)
        under = flat[row * (columns + 2) + col].max(axis=1)
        worst = np.zeros(valid_step.shape, dtype=np.int64)
        worst[which, step] = under
        hits = (worst >= LETHAL).any(axis=1)
        occ = worst.max(axis=1)
        centre_row, centre_col = row[:, 0] - 1, col[:, 0] - 1
        inside = (
            (centre_row >= 0) & (centre_row < rows) & (centre_col >= 0) & (centre_col < columns)
        )
        rr = np.clip(centre_row, 0, rows - 1)
        cc = np.clip(centre_col, 0, columns - 1)
        reach = np.where(inside, np.maximum(path_map[rr, cc], goal_map[rr, cc]), np.inf)
        impossible = np.zeros(len(v), dtype=bool)
        np.logical_or.at(impossible, which, ~np.isfinite(reach))
        path_d = np.full(valid_step.shape, np.inf)
        goal_d = np.full(valid_step.shape, np.inf)
        path_d[which, step] = np.where(inside, path_map[rr, cc], np.inf)
        goal_d[which, step] = np.where(inside, goal_map[rr, cc], np.inf)
        last = steps - 1
        rows = np.arange(len(v))
        # meter_scoring: TrajectoryPlannerROS multiplies all three scales by the resolution,
        # so the distances count in metres and the cell costs by resolution x 0-254.
        cost = (
            c.pdist_scale * path_d[rows, last] + c.gdist_scale * goal_d[rows, last]
            + c.occdist_scale * self._grid.resolution * occ
        )  # fmt: skip
        ok = ~hits & ~impossible
        best = None
        best_cost = math.inf
        forward = rotation == 0
        for i in np.flatnonzero(ok & forward):
            if cost[i] < best_cost:
                best, best_cost = i, cost[i]
        # In-place rotations: as good or no forward one, and looking nearer the goal.
        heading_distance = math.inf
        for i in np.flatnonzero(ok & ~forward):
            if best is not None and cost[i] > best_cost:
                continue
            end_theta = theta[i, last[i]]
            reach = c.heading_lookahead
            ahead = np.array([px[i, last[i]] + reach * math.cos(end_theta),
                              py[i, last[i]] + reach * math.sin(end_theta)])  # fmt: skip
            cell = self._grid.cell(ahead) - offset
            if not (0 <= cell[0] < costs.shape[0] and 0 <= cell[1] < costs.shape[1]):
                continue
            ahead_goal = goal_map[cell[0], cell[1]]
            ruled_out = self._flags["stuck_left"] if w[i] < 0 else self._flags["stuck_right"]
            if ahead_goal < heading_distance and not ruled_out:
                best, best_cost, heading_distance = i, cost[i], ahead_goal
        if best is None:
            return None
        return (float(v[best]), float(w[best]))


def _options(config: DWAConfig, options: dict[str, Any]) -> DWAConfig:
    known = {f.name for f in dataclasses.fields(DWAConfig)}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown option {unknown[0]!r}; known: {', '.join(sorted(known))}")
    return dataclasses.replace(config, **options)
