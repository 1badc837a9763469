"""A PyBullet world of its own: ground, fixed cylinders and one differential-drive robot.

Each `World` owns one ``DIRECT`` physics client, so several can live in one process.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sim.core.quiet import import_pybullet
from sim.core.robot import GRAVITY, GROUND_FRICTION, RobotBody, RobotGeometry, load_robot
from sim.core.tyres import WheelFriction

__all__ = [
    "CONTACT_DISTANCE",
    "DEFAULT_OBSTACLE_HEIGHT",
    "DEFAULT_TIMESTEP",
    "WALLS",
    "WALL_HEIGHT",
    "WALL_THICKNESS",
    "ObstacleContact",
    "World",
    "surface_clearances",
]


pybullet = import_pybullet()

#: Distance [m] within which a robot-obstacle point is a contact even without force: Bullet
#: resolves a penetration within the step, so a graze can end a step a little apart.
CONTACT_DISTANCE = 1e-3
#: The field's walls, in the order of `World.wall_bodies`: each named by the bound its inner
#: face lies on.
WALLS = ("xmin", "ymin", "xmax", "ymax")
#: Thickness and height [m] of each wall.
WALL_THICKNESS = 0.1
WALL_HEIGHT = 0.3
#: Default physics time step [s].
DEFAULT_TIMESTEP = 1.0 / 240.0
#: Height [m] of an obstacle given without one (a `planner.Disk`).
DEFAULT_OBSTACLE_HEIGHT = 0.3

# PyBullet keeps at most 16 shapes of a collision shape array (the rest are silently dropped)
# and crashes on visual shape arrays of more.
_SHAPES_PER_BODY = 16
# The most rays one rayTestBatch call answers: it refuses more than 16384 and, given 16384,
# returns 16383 results, silently dropping the last ray.
_RAYS_PER_BATCH = 16383
# Distance [m] the robot may move before the set of obstacles it could touch is rebuilt.
_NEAR_SET_RADIUS = 0.25
# Margin [m] added to the footprint before Bullet is asked for contacts: covers the robot
# tilting and moving during the step after its pose was read.
_CONTACT_MARGIN = 0.01
_OBSTACLE_RGBA = (0.55, 0.55, 0.6, 1.0)


class Cylinder(Protocol):
    """An obstacle as the world builds it: a `center` (x, y) [m] and a `radius` [m]; a
    `height` [m] too, unless it is `DEFAULT_OBSTACLE_HEIGHT`."""

    @property
    def center(self) -> tuple[float, float]: ...

    @property
    def radius(self) -> float: ...


@dataclass(frozen=True, slots=True)
class ObstacleContact:
    """One contact point between the robot and an obstacle.

    Attributes
    ----------
    obstacle : int
        Index of the obstacle, in the order the world was given them; a field wall is
        ``-1 - k`` for wall k of `WALLS` (-1 the wall at xmin, ..., -4 the one at ymax).
    point : tuple of float
        Contact point on the obstacle's surface (x, y, z) [m].
    distance : float
        Signed distance [m] between the two surfaces there; negative when they overlap.
    normal_force : float
        Normal force [N] Bullet applied there in the last step.
    """

    obstacle: int
    point: tuple[float, float, float]
    distance: float
    normal_force: float = 0.0


def _spatial_groups(centers: np.ndarray, size: int) -> list[np.ndarray]:
    """Indices of `centers` in groups of at most `size`, each compact in the plane.

    Halves the set across its longer side until every part is small enough, so that a
    group's bounding box is small and the robot overlaps few of them at a time.
    """
    groups: list[np.ndarray] = []
    pending = [np.arange(len(centers))]
    while pending:
        members = pending.pop()
        if len(members) <= size:
            if len(members):
                groups.append(members)
            continue
        points = centers[members]
        axis = int(np.argmax(points.max(axis=0) - points.min(axis=0)))
        order = members[np.argsort(points[:, axis], kind="stable")]
        # Split at a multiple of `size`, so that every group but one is full.
        half = (math.ceil(len(order) / size) // 2) * size
        pending.extend((order[half:], order[:half]))
    return groups


def surface_clearances(
    positions,
    centers,
    radii,
    bounds: tuple[float, float, float, float] | None = None,
) -> np.ndarray:
    """Smallest distance [m] from each point to the surface of any of the cylinders at
    `centers` (shape (k, 2)) [m] of `radii` [m], or to the inner face of the walls at
    `bounds` (xmin, ymin, xmax, ymax) [m]; negative inside one, infinite with neither.

    Examples
    --------
    >>> surface_clearances([[0, 0], [3, 0]], [[1, 0]], [0.5], (-1, -1, 4, 1)).tolist()
    [0.5, 1.0]
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    if bounds is None:
        out = np.full(len(positions), np.inf)
    else:
        xmin, ymin, xmax, ymax = bounds
        x, y = positions[:, 0], positions[:, 1]
        out = np.minimum.reduce([x - xmin, y - ymin, xmax - x, ymax - y])
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if not len(centers):
        return out
    # Blocks bound the (points x obstacles) temporary to a few megabytes.
    block = max(1, 1_000_000 // len(centers))
    for start in range(0, len(positions), block):
        chunk = positions[start : start + block]
        dx = chunk[:, None, 0] - centers[None, :, 0]
        dy = chunk[:, None, 1] - centers[None, :, 1]
        nearest = (np.hypot(dx, dy) - radii).min(axis=1)
        out[start : start + block] = np.minimum(out[start : start + block], nearest)
    return out


class World:
    """A physics world: ground plane, fixed cylinders and (after `add_robot`) one robot.

    The cylinders are grouped, nearest together, into fixed bodies of 16 (the most a
    PyBullet compound shape holds), each a compound collision shape. Bullet's broadphase
    then sees a few dozen bodies instead of hundreds, and the step rate hardly depends on
    the number of cylinders; one body per cylinder divides it several times over, and a
    multibody with one link per cylinder (at most 127) is slower still. A contact names the
    body only, so `obstacle_contacts` finds the cylinder from the contact point among that
    body's 16.

    Parameters
    ----------
    timestep : float
        Fixed physics time step [s].
    obstacles : iterable
        Cylinders standing on the ground: objects with ``center`` (x, y) [m], ``radius`` [m]
        and optionally ``height`` [m] (default `DEFAULT_OBSTACLE_HEIGHT`), such as the
        scenario's `ObstacleSpec` or `planner.Disk`.
    bounds : tuple of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]: four fixed boxes whose inner faces
        lie on the rectangle (see `WALLS`); their contacts and clearance count like an
        obstacle's.
    gravity : float
        Gravitational acceleration [m/s²].

    Examples
    --------
    >>> from planner import Disk
    >>> with World(obstacles=[Disk((1.0, 0.0), 0.2)]) as world:
    ...     world.step()
    ...     world.steps, world.obstacle_count
    (1, 1)
    """

    def __init__(
        self,
        timestep: float = DEFAULT_TIMESTEP,
        obstacles: Iterable[Cylinder] = (),
        *,
        bounds: tuple[float, float, float, float] | None = None,
        gravity: float = GRAVITY,
    ) -> None:
        timestep = float(timestep)
        if not (math.isfinite(timestep) and timestep > 0):
            raise ValueError(f"timestep: must be finite and > 0, got {timestep}")
        obstacles = tuple(obstacles)
        centers = np.array([tuple(o.center) for o in obstacles], dtype=float).reshape(-1, 2)
        radii = np.array([float(o.radius) for o in obstacles], dtype=float)
        heights = np.array(
            [float(getattr(o, "height", None) or DEFAULT_OBSTACLE_HEIGHT) for o in obstacles],
            dtype=float,
        )
        if not (np.isfinite(centers).all() and (radii > 0).all() and (heights > 0).all()):
            raise ValueError("obstacles: centers must be finite, radii and heights > 0")
        for array in (centers, radii, heights):
            array.setflags(write=False)

        self._timestep = timestep
        self._steps = 0
        self._closed = False
        self._robot: RobotBody | None = None
        self._wheel_friction: WheelFriction | None = None
        self._visuals = False
        self.obstacle_centers = centers
        self.obstacle_radii = radii
        self.obstacle_heights = heights
        client = pybullet.connect(pybullet.DIRECT)
        if client < 0:
            self._closed = True
            raise RuntimeError("PyBullet could not open another physics client")
        self._client = client
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=timestep, deterministicOverlappingPairs=1, physicsClientId=client
        )
        pybullet.setGravity(0.0, 0.0, -gravity, physicsClientId=client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
        self.ground_body = pybullet.createMultiBody(0.0, plane, physicsClientId=client)
        pybullet.changeDynamics(
            self.ground_body, -1, lateralFriction=GROUND_FRICTION, physicsClientId=client
        )
        self._members: dict[int, np.ndarray] = {}
        bodies = []
        for members in _spatial_groups(centers, _SHAPES_PER_BODY):
            count = len(members)
            shape = pybullet.createCollisionShapeArray(
                [pybullet.GEOM_CYLINDER] * count,
                radii=radii[members].tolist(),
                lengths=heights[members].tolist(),
                collisionFramePositions=[
                    (x, y, 0.5 * h)
                    for (x, y), h in zip(
                        centers[members].tolist(), heights[members].tolist(), strict=True
                    )
                ],
                physicsClientId=client,
            )
            body = pybullet.createMultiBody(
                0.0, shape, -1, (0.0, 0.0, 0.0), useMaximalCoordinates=True,
                physicsClientId=client,
            )  # fmt: skip
            bodies.append(body)
            self._members[body] = members
        #: The fixed bodies holding the cylinders, up to 16 each.
        self.obstacle_bodies: tuple[int, ...] = tuple(bodies)
        self._body_of = np.empty(len(radii), dtype=int)
        for body, members in self._members.items():
            self._body_of[members] = body
        self._near_origin: tuple[float, float] | None = None
        self._near: list[tuple[float, float, float, int]] = []
        self.bounds: tuple[float, float, float, float] | None = None
        if bounds is not None:
            xmin, ymin, xmax, ymax = (float(v) for v in bounds)
            self.bounds = (xmin, ymin, xmax, ymax)
        #: The four wall bodies of `bounds`, in the order of `WALLS`; empty without bounds.
        self.wall_bodies: tuple[int, ...] = () if self.bounds is None else self._add_walls()

    # --- lifetime ---------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the physics client; calling it again does nothing."""
        if not self._closed:
            self._closed = True
            pybullet.disconnect(physicsClientId=self._client)

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __del__(self) -> None:
        # A world dropped without close() must not keep its physics client alive.
        with contextlib.suppress(Exception):
            self.close()

    def __repr__(self) -> str:
        state = "closed" if getattr(self, "_closed", True) else f"client {self._client}"
        count = len(getattr(self, "obstacle_radii", ()))
        return f"World(<{count} obstacles, {state}>)"

    # --- time ---------------------------------------------------------------------------

    @property
    def client(self) -> int:
        """The PyBullet physics client id."""
        return self._client

    @property
    def timestep(self) -> float:
        """Fixed physics time step [s]."""
        return self._timestep

    @property
    def steps(self) -> int:
        """Physics steps taken so far."""
        return self._steps

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self._steps * self._timestep

    @property
    def obstacle_count(self) -> int:
        return len(self.obstacle_radii)

    def step(self) -> None:
        """Advance the physics by one time step."""
        if self._wheel_friction is not None:
            self._wheel_friction.apply()
        pybullet.stepSimulation(physicsClientId=self._client)
        self._steps += 1

    # --- the robot ------------------------------------------------------------------------

    def add_robot(
        self, geometry: RobotGeometry, position: tuple[float, float], heading: float
    ) -> RobotBody:
        """Load the robot at `position` (x, y) [m] with `heading` [rad] (see `load_robot`).

        A skid-steer robot's wheels slide on Coulomb friction that this world applies as
        forces before each step (`sim.core.tyres`), not on Bullet's friction constraint,
        which cannot turn it.

        Raises
        ------
        RuntimeError
            If the world already has a robot.
        """
        if self._robot is not None:
            raise RuntimeError("this world already has a robot")
        self._robot = load_robot(self._client, geometry, position, heading)
        if geometry.wheels_per_side > 1:
            self._wheel_friction = WheelFriction(
                self._client, self._robot.body, self._robot.driven_joints,
                geometry.wheel_friction,
            )  # fmt: skip
        offset = self._robot.inertial_offset
        orientation = self._robot.inertial_orientation
        if max(abs(v) for v in orientation[:3]) > 1e-12:
            raise NotImplementedError("a rotated base inertial frame is not supported")
        self._offset = offset
        self._motor_torques = geometry.motor_torques
        # Both wheels of a side are driven alike (a skid-steer robot's).
        self._driven = self._robot.driven_joints
        self._per_side = len(self._driven) // 2
        self._reach = geometry.footprint_radius + _CONTACT_MARGIN
        return self._robot

    @property
    def wheel_friction(self) -> WheelFriction | None:
        """The Coulomb friction forces of a skid-steer robot's wheels; None for others."""
        return self._wheel_friction

    @property
    def robot(self) -> RobotBody:
        """The robot, once `add_robot` has loaded it."""
        if self._robot is None:
            raise RuntimeError("no robot: call add_robot first")
        return self._robot

    def _link_origin(self, position, orientation) -> tuple[float, float, float, tuple]:
        # PyBullet reports the base at its centre of mass; the robot's point is the link origin.
        qx, qy, qz, qw = orientation
        ox, oy, oz = self._offset
        tx = 2.0 * (qy * oz - qz * oy)
        ty = 2.0 * (qz * ox - qx * oz)
        tz = 2.0 * (qx * oy - qy * ox)
        rx = ox + qw * tx + (qy * tz - qz * ty)
        ry = oy + qw * ty + (qz * tx - qx * tz)
        rz = oz + qw * tz + (qx * ty - qy * tx)
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return position[0] - rx, position[1] - ry, yaw, (rx, ry, rz)

    def robot_pose(self) -> tuple[float, float, float]:
        """Position (x, y) [m] of the robot's base origin and its heading [rad].

        One PyBullet call; cheap enough for every control step.
        """
        position, orientation = pybullet.getBasePositionAndOrientation(
            self.robot.body, physicsClientId=self._client
        )
        x, y, yaw, _ = self._link_origin(position, orientation)
        return x, y, yaw

    def robot_velocity(self) -> tuple[float, float, float]:
        """Velocity (vx, vy) [m/s] of the robot's base origin and its yaw rate [rad/s]."""
        body = self.robot.body
        _, orientation = pybullet.getBasePositionAndOrientation(body, physicsClientId=self._client)
        (vx, vy, _), (wx, wy, wz) = pybullet.getBaseVelocity(body, physicsClientId=self._client)
        _, _, _, (rx, ry, rz) = self._link_origin((0.0, 0.0, 0.0), orientation)
        # v_origin = v_com + w x (origin - com), and origin - com = -r.
        return vx - (wy * rz - wz * ry), vy - (wz * rx - wx * rz), wz

    def wheel_states(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Angles [rad] and speeds [rad/s] of the left and right wheel joints (a side's
        mean, where it has two)."""
        robot = self.robot
        if self._per_side == 1:
            left, right = pybullet.getJointStates(
                robot.body, robot.wheel_joints, physicsClientId=self._client
            )
            return (left[0], right[0]), (left[1], right[1])
        states = pybullet.getJointStates(robot.body, self._driven, physicsClientId=self._client)
        n = self._per_side
        left, right = states[:n], states[n:]
        angles = (sum(s[0] for s in left) / n, sum(s[0] for s in right) / n)
        return angles, (sum(s[1] for s in left) / n, sum(s[1] for s in right) / n)

    def set_wheel_speeds(
        self, left: float, right: float, current: tuple[float, float] | None = None
    ) -> tuple[float, float]:
        """Ask the wheel motors for `left` and `right` speeds [rad/s] over the next step.

        Each motor pushes towards its speed with no more torque than its torque-speed line
        gives at the wheel's `current` speed [rad/s] (read from the joints when not given;
        see `RobotGeometry.motor_torques`), so what the wheels reach is up to the physics.
        Both wheels of a skid-steer robot's side get that side's speed and torque limit.

        Returns
        -------
        tuple of float
            The torque limits [N m] the two motors were given.
        """
        robot = self.robot
        if current is None:
            current = self.wheel_states()[1]
        torques = self._motor_torques((left, right), current)
        n = self._per_side
        pybullet.setJointMotorControlArray(
            robot.body, self._driven, pybullet.VELOCITY_CONTROL,
            targetVelocities=(left,) * n + (right,) * n,
            forces=(torques[0],) * n + (torques[1],) * n, physicsClientId=self._client,
        )  # fmt: skip
        return torques

    # --- contacts and clearance ----------------------------------------------------------------

    def obstacle_contacts(
        self, near: tuple[float, float] | None = None
    ) -> tuple[ObstacleContact, ...]:
        """Points where the robot touches an obstacle, after the last step.

        A point is a contact when it carried normal force in the step or lies within
        `CONTACT_DISTANCE` of the obstacle; Bullet's other manifold points, further apart,
        are not.

        Parameters
        ----------
        near : tuple of float, optional
            The robot's position (x, y) [m] at the start of the last step. Bullet is then
            asked only about the obstacles within reach of it, and not at all when none is,
            which makes the call nearly free for most of a run.
        """
        if not self.obstacle_bodies and not self.wall_bodies:
            return ()
        client = self._client
        robot = self.robot.body
        if near is None:
            bodies = [*self.obstacle_bodies, *self.wall_bodies]
        else:
            bodies = self._bodies_within_reach(near[0], near[1])
            if not bodies:
                return ()
        # The step's manifold points carry the forces; a gap Bullet kept no manifold point
        # for is found by asking for the closest points within CONTACT_DISTANCE.
        points = [
            point
            for body in bodies
            for query in (pybullet.getContactPoints, self._closest_points)
            for point in query(robot, body, physicsClientId=client)
        ]
        contacts = []
        for point in points:
            distance = point[8]
            force = point[9]
            if distance > CONTACT_DISTANCE and force <= 0.0:
                continue
            on_obstacle = point[6]
            body = point[2]
            if body in self.wall_bodies:
                index = -1 - self.wall_bodies.index(body)
            else:
                index = self._nearest_surface(on_obstacle, self._members[body])
            contacts.append(ObstacleContact(index, tuple(on_obstacle), distance, force))
        return tuple(contacts)

    @staticmethod
    def _closest_points(robot: int, body: int, physicsClientId: int):
        return pybullet.getClosestPoints(
            robot, body, CONTACT_DISTANCE, physicsClientId=physicsClientId
        )

    def _bodies_within_reach(self, x: float, y: float) -> list[int]:
        """Obstacle bodies with a cylinder within the robot's reach of (x, y)."""
        origin = self._near_origin
        if origin is None or (x - origin[0]) ** 2 + (y - origin[1]) ** 2 > _NEAR_SET_RADIUS**2:
            self._refresh_near_set(x, y)
        reach = self._reach
        bodies: list[int] = []
        for cx, cy, radius, body in self._near:
            if math.hypot(x - cx, y - cy) - radius <= reach and body not in bodies:
                bodies.append(body)
        if self.wall_bodies:
            xmin, ymin, xmax, ymax = self._walls_bounds()
            gaps = (x - xmin, y - ymin, xmax - x, ymax - y)
            bodies += [
                wall for wall, gap in zip(self.wall_bodies, gaps, strict=True) if gap <= reach
            ]
        return bodies

    def _refresh_near_set(self, x: float, y: float) -> None:
        # Within _NEAR_SET_RADIUS of (x, y), no other cylinder can come within reach.
        self._near_origin = (x, y)
        offset = self.obstacle_centers - np.array((x, y))
        surface = np.hypot(offset[:, 0], offset[:, 1]) - self.obstacle_radii
        (close,) = np.nonzero(surface <= self._reach + _NEAR_SET_RADIUS)
        self._near = [
            (float(self.obstacle_centers[i, 0]), float(self.obstacle_centers[i, 1]),
             float(self.obstacle_radii[i]), int(self._body_of[i]))
            for i in close
        ]  # fmt: skip

    def _nearest_surface(self, point, candidates: np.ndarray) -> int:
        offset = self.obstacle_centers[candidates] - np.asarray(point[:2], dtype=float)
        gap = np.abs(np.hypot(offset[:, 0], offset[:, 1]) - self.obstacle_radii[candidates])
        return int(candidates[int(np.argmin(gap))])

    def _walls_bounds(self) -> tuple[float, float, float, float]:
        if self.bounds is None:
            raise RuntimeError("this world has no walls")
        return self.bounds

    def _add_walls(self) -> tuple[int, ...]:
        xmin, ymin, xmax, ymax = self._walls_bounds()
        half_t = 0.5 * WALL_THICKNESS
        cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
        # Each wall reaches past the corners, so that the corners are closed.
        half_w = 0.5 * (xmax - xmin) + WALL_THICKNESS
        half_h = 0.5 * (ymax - ymin) + WALL_THICKNESS
        walls = {  # (centre x, centre y, half extent x, half extent y), in the order of WALLS
            "xmin": (xmin - half_t, cy, half_t, half_h),
            "ymin": (cx, ymin - half_t, half_w, half_t),
            "xmax": (xmax + half_t, cy, half_t, half_h),
            "ymax": (cx, ymax + half_t, half_w, half_t),
        }
        client = self._client
        bodies = []
        for name in WALLS:
            x, y, half_x, half_y = walls[name]
            extents = (half_x, half_y, 0.5 * WALL_HEIGHT)
            shape = pybullet.createCollisionShape(
                pybullet.GEOM_BOX, halfExtents=extents, physicsClientId=client
            )
            visual = pybullet.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=extents, rgbaColor=_OBSTACLE_RGBA,
                physicsClientId=client,
            )  # fmt: skip
            bodies.append(
                pybullet.createMultiBody(
                    0.0, shape, visual, (x, y, 0.5 * WALL_HEIGHT), physicsClientId=client
                )
            )
        return tuple(bodies)

    def wall_clearances(self, positions) -> np.ndarray:
        """Distance [m] from each point (x, y) to the nearest wall's inner face; infinite
        without walls, negative beyond one."""
        return surface_clearances(positions, (), (), self.bounds)

    def ray_ranges(
        self,
        origin: tuple[float, float],
        directions: np.ndarray,
        height: float,
        range_max: float,
    ) -> np.ndarray:
        """Distance [m] from `origin` (x, y) [m] at `height` [m] along each of `directions`
        [rad] to the first body PyBullet's ``rayTestBatch`` hits, ``inf`` within no
        `range_max` [m]. The rays start just outside the robot's footprint, so that they do
        not hit the robot itself."""
        directions = np.asarray(directions, dtype=float)
        start = self._robot.geometry.footprint_radius + 1e-3 if self._robot is not None else 0.0
        unit = np.column_stack([np.cos(directions), np.sin(directions), np.zeros(len(directions))])
        base = np.array([origin[0], origin[1], height], dtype=float)
        froms, tos = base + start * unit, base + range_max * unit
        ranges = np.full(len(directions), np.inf)
        # rayTestBatch takes at most this many rays a call.
        for first in range(0, len(directions), _RAYS_PER_BATCH):
            chunk = slice(first, first + _RAYS_PER_BATCH)
            hits = pybullet.rayTestBatch(
                froms[chunk].tolist(), tos[chunk].tolist(), physicsClientId=self._client
            )
            for k, hit in enumerate(hits, start=first):
                if hit[0] >= 0:
                    ranges[k] = start + hit[2] * (range_max - start)
        return ranges

    def clearances(self, positions) -> np.ndarray:
        """Smallest distance [m] from each point to any obstacle or wall surface (negative
        inside); see `surface_clearances`.

        Parameters
        ----------
        positions : array_like, shape (n, 2)
            Points (x, y) [m].

        Returns
        -------
        ndarray, shape (n,)
            Infinite where there are no obstacles.
        """
        return surface_clearances(
            positions, self.obstacle_centers, self.obstacle_radii, self.bounds
        )

    # --- rendering -------------------------------------------------------------------------

    def add_visuals(self, rgba: tuple[float, float, float, float] = _OBSTACLE_RGBA) -> None:
        """Give the cylinders visual shapes, for cameras; calling it again does nothing.

        The physics does not need them, so worlds are built without.
        """
        if self._visuals:
            return
        self._visuals = True
        client = self._client
        entries = list(
            zip(
                self.obstacle_centers.tolist(),
                self.obstacle_radii.tolist(),
                self.obstacle_heights.tolist(),
                strict=True,
            )
        )
        for start in range(0, len(entries), _SHAPES_PER_BODY):
            chunk = entries[start : start + _SHAPES_PER_BODY]
            shape = pybullet.createVisualShapeArray(
                [pybullet.GEOM_CYLINDER] * len(chunk),
                radii=[r for _, r, _ in chunk],
                lengths=[h for _, _, h in chunk],
                visualFramePositions=[(c[0], c[1], 0.5 * h) for c, _, h in chunk],
                rgbaColors=[rgba] * len(chunk),
                physicsClientId=client,
            )
            pybullet.createMultiBody(
                0.0, -1, shape, (0.0, 0.0, 0.0), useMaximalCoordinates=True,
                physicsClientId=client,
            )  # fmt: skip
