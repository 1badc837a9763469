"""Sensors the run loop reads (`sim.core.loop.Sensor`): a planar lidar, cast exactly in 2-D
against the world's disks and walls, or by PyBullet's ``rayTestBatch`` against every body.

The exact caster culls by angle: each disk can only hit the beams inside the angular span it
subtends, so a scan costs the beams each disk covers, not beams times disks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sim.core.loop import RobotState

if TYPE_CHECKING:
    from sim.core.scenario import LidarSpec, Scenario
    from sim.core.world import World

__all__ = ["LIDAR", "Lidar", "LidarScan", "cast_exact", "lidar_for"]

#: The name a lidar's readings have in `sim.core.loop.Observation.readings`.
LIDAR = "lidar"


@dataclass(frozen=True, slots=True)
class LidarScan:
    """One scan.

    Attributes
    ----------
    origin : tuple of float
        Where the scan was taken: x [m], y [m] and the heading [rad] of its centre beam.
    angles : ndarray, shape (beams,)
        Beam directions [rad] in the sensor's frame, from ``-fov / 2`` to ``+fov / 2``.
    ranges : ndarray, shape (beams,)
        Measured range [m] of each beam, noise included; ``inf`` where it saw nothing
        within its range.
    """

    origin: tuple[float, float, float]
    angles: np.ndarray
    ranges: np.ndarray

    def points(self) -> np.ndarray:
        """The world points (n, 2) [m] of the beams that hit something."""
        hit = np.isfinite(self.ranges)
        x, y, heading = self.origin
        directions = heading + self.angles[hit]
        r = self.ranges[hit]
        return np.column_stack([x + r * np.cos(directions), y + r * np.sin(directions)])


def cast_exact(
    origin: tuple[float, float],
    directions: np.ndarray,
    centers: np.ndarray,
    radii: np.ndarray,
    walls: tuple[float, float, float, float] | None,
    range_max: float,
) -> np.ndarray:
    """Distance [m] along each of `directions` [rad] from `origin` (x, y) [m] to the first
    disk (`centers` (n, 2), `radii` (n,) [m]) or wall face, ``inf`` beyond `range_max`.

    The beams are evenly spaced and increasing (a scan). A disk that holds the origin is not
    seen: the robot is inside it only when it already touches it.

    Examples
    --------
    >>> cast_exact((0.0, 0.0), np.array([0.0, np.pi / 2]), np.array([[2.0, 0.0]]),
    ...            np.array([0.5]), None, 10.0).tolist()
    [1.5, inf]
    """
    directions = np.asarray(directions, dtype=float)
    beams = len(directions)
    ranges = np.full(beams, np.inf)
    ox, oy = float(origin[0]), float(origin[1])
    if walls is not None:
        _cast_walls(ox, oy, directions, walls, ranges)
    if len(centers) and beams:
        offset = np.asarray(centers, dtype=float) - (ox, oy)
        distance = np.hypot(offset[:, 0], offset[:, 1])
        radii = np.asarray(radii, dtype=float)
        near = (distance - radii <= range_max) & (distance > radii)
        if near.any():
            _cast_disks(ox, oy, directions, offset[near], distance[near], radii[near], ranges)
    ranges[ranges > range_max] = np.inf
    return ranges


def _cast_disks(ox, oy, directions, offset, distance, radii, ranges) -> None:
    """Lower `ranges` where a beam hits one of the disks, testing each disk only against the
    beams inside the angular span it subtends."""
    beams = len(directions)
    step = (directions[-1] - directions[0]) / (beams - 1) if beams > 1 else 1.0
    centre = 0.5 * (directions[0] + directions[-1])
    # Bearings and spans relative to the scan's centre beam, in [-pi, pi).
    bearing = np.mod(np.arctan2(offset[:, 1], offset[:, 0]) - centre + np.pi, 2 * np.pi) - np.pi
    half = np.arcsin(np.clip(radii / distance, 0.0, 1.0))
    first = directions[0] - centre
    disks, lows, highs = [], [], []
    # A span that crosses the back of the scan continues at its other end.
    for shift in (0.0, -2 * np.pi, 2 * np.pi):
        low = np.ceil((bearing + shift - half - first) / step - 1e-9).astype(np.int64)
        high = np.floor((bearing + shift + half - first) / step + 1e-9).astype(np.int64)
        low, high = np.maximum(low, 0), np.minimum(high, beams - 1)
        some = high >= low
        disks.append(np.flatnonzero(some))
        lows.append(low[some])
        highs.append(high[some])
    disk = np.concatenate(disks)
    low, counts = np.concatenate(lows), np.concatenate(highs) - np.concatenate(lows) + 1
    if not len(disk):
        return
    pair_disk = np.repeat(disk, counts)
    starts = np.repeat(np.cumsum(counts) - counts, counts)
    beam = np.repeat(low, counts) + np.arange(len(pair_disk)) - starts
    ux, uy = np.cos(directions[beam]), np.sin(directions[beam])
    cx, cy, r = offset[pair_disk, 0], offset[pair_disk, 1], radii[pair_disk]
    along = ux * cx + uy * cy
    # The square of half the chord, from the beam's distance to the centre: well conditioned
    # where the beam grazes the disk, unlike the difference of two squares of the distances.
    across = ux * cy - uy * cx
    inside = (r - across) * (r + across)
    hit = (inside >= 0) & (along > 0)
    np.minimum.at(ranges, beam[hit], along[hit] - np.sqrt(inside[hit]))


def _cast_walls(ox, oy, directions, walls, ranges) -> None:
    """Lower `ranges` to the distance to the inner face of the field's walls."""
    xmin, ymin, xmax, ymax = walls
    ux, uy = np.cos(directions), np.sin(directions)
    # A component too small to divide by gives a wall beyond any range: inf, as it should.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tx = np.where(ux > 0, (xmax - ox) / ux, np.where(ux < 0, (xmin - ox) / ux, np.inf))
        ty = np.where(uy > 0, (ymax - oy) / uy, np.where(uy < 0, (ymin - oy) / uy, np.inf))
    np.minimum(ranges, np.minimum(tx, ty), out=ranges)


class Lidar:
    """A planar lidar on the robot (`sim.core.loop.Sensor`), as `LidarSpec` describes it.

    Parameters
    ----------
    spec : LidarSpec
        The sensor.
    centers, radii : ndarray
        The world's disks (n, 2) and (n,) [m], for the exact caster.
    walls : tuple of float or None
        The field's walls (xmin, ymin, xmax, ymax) [m].
    """

    name = LIDAR

    def __init__(
        self,
        spec: LidarSpec,
        centers: np.ndarray,
        radii: np.ndarray,
        walls: tuple[float, float, float, float] | None = None,
    ) -> None:
        self.spec = spec
        self._centers = np.asarray(centers, dtype=float).reshape(-1, 2)
        self._radii = np.asarray(radii, dtype=float).reshape(-1)
        self._walls = walls
        half = 0.5 * spec.fov
        # A full circle has no repeated beam at its two ends.
        full = spec.fov >= 2 * math.pi - 1e-9
        self.angles = np.linspace(-half, half, spec.beams, endpoint=not full and spec.beams > 1)
        if spec.beams == 1:
            self.angles = np.zeros(1)
        self._rng = np.random.default_rng(spec.seed)

    @property
    def period(self) -> float:
        return 1.0 / self.spec.rate

    def origin(self, state: RobotState) -> tuple[float, float, float]:
        """Where the sensor is at the robot's `state`: x [m], y [m], centre heading [rad]."""
        mx, my = self.spec.mount
        cos_h, sin_h = math.cos(state.heading), math.sin(state.heading)
        return (
            state.x + cos_h * mx - sin_h * my,
            state.y + sin_h * mx + cos_h * my,
            state.heading + self.spec.mount_yaw,
        )

    def true_ranges(self, world: World | None, state: RobotState) -> np.ndarray:
        """Ranges [m] without noise, by the spec's caster."""
        x, y, heading = self.origin(state)
        directions = heading + self.angles
        if self.spec.caster == "pybullet":
            if world is None:
                raise ValueError("the pybullet caster needs the world")
            return world.ray_ranges((x, y), directions, self.spec.height, self.spec.range_max)
        return cast_exact(
            (x, y), directions, self._centers, self._radii, self._walls, self.spec.range_max
        )

    def read(self, world: World, state: RobotState, time: float) -> LidarScan:
        ranges = self.true_ranges(world, state)
        if self.spec.noise > 0:
            ranges = ranges + self._rng.normal(0.0, self.spec.noise, len(ranges))
        ranges[ranges < self.spec.range_min] = np.inf
        return LidarScan(self.origin(state), self.angles, ranges)


def lidar_for(scenario: Scenario) -> Lidar | None:
    """The lidar `scenario` declares in ``[sensor.lidar]``, or None."""
    if scenario.lidar is None:
        return None
    centers = np.array([o.center for o in scenario.obstacles], dtype=float).reshape(-1, 2)
    radii = np.array([o.radius for o in scenario.obstacles], dtype=float)
    return Lidar(scenario.lidar, centers, radii, scenario.field.bounds)
