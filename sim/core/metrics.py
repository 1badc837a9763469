"""What a run's navigation is measured by, beyond arrival and contacts: the navigator's cycle
time, how much of the run the robot spent near an obstacle, how smoothly its speed changed,
and how well a navigator's map matches the world.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.core.loop import Ending, Navigator, Observation, RunObserver, WheelCommand
from sim.core.perception import disk_rows, match_disks
from sim.core.sensors import LIDAR

if TYPE_CHECKING:
    from sim.core.world import World

__all__ = [
    "NEAR_OBSTACLE",
    "SEEN_TOLERANCE",
    "TIMING_KEYS",
    "CycleTimer",
    "LidarCoverage",
    "MapError",
    "cycle_stats",
    "map_error",
    "near_obstacle_share",
    "speed_smoothness",
]

#: Keys of a run's JSON that measure the machine rather than the run; all others are
#: deterministic.
TIMING_KEYS: tuple[str, ...] = (
    "wall_time", "realtime_factor", "plan_time_s", "cycle_time_mean", "cycle_time_p99",
    "cycle_time_max",
)  # fmt: skip
#: Distance [m] from the robot's footprint circle to an obstacle's surface within which the
#: robot counts as near it (the safety metric).
NEAR_OBSTACLE = 0.1
#: Distance [m] of a lidar point from a true disk's surface within which the point is on it.
SEEN_TOLERANCE = 0.01


class CycleTimer:
    """A navigator that times each `command` of the one it wraps, in wall-clock seconds.

    Examples
    --------
    >>> from sim.core.loop import WheelCommand
    >>> class Still:
    ...     period = 0.1
    ...     def command(self, observation):
    ...         return WheelCommand(0.0, 0.0)
    >>> timer = CycleTimer(Still())
    >>> timer.period, timer.command(None), len(timer.times)
    (0.1, WheelCommand(left=0.0, right=0.0, reference=None), 1)
    """

    __slots__ = ("navigator", "times")

    def __init__(self, navigator: Navigator) -> None:
        self.navigator = navigator
        self.times: list[float] = []

    @property
    def period(self) -> float:
        return self.navigator.period

    def command(self, observation: Observation) -> WheelCommand:
        started = time.perf_counter()
        command = self.navigator.command(observation)
        self.times.append(time.perf_counter() - started)
        return command


def cycle_stats(times) -> tuple[float, float, float] | None:
    """Mean, 99th percentile and largest of `times` [s]; None if there are none.

    Examples
    --------
    >>> [round(v, 6) for v in cycle_stats([0.001] * 99 + [0.1])]
    [0.00199, 0.00199, 0.1]
    """
    values = np.asarray(times, dtype=float)
    if not len(values):
        return None
    return (float(values.mean()), float(np.percentile(values, 99)), float(values.max()))


def near_obstacle_share(clearance, distance: float = NEAR_OBSTACLE) -> float | None:
    """The share of observations at which the footprint was within `distance` [m] of an
    obstacle: `clearance` [m] per observation (the physics' distance from the footprint
    circle to the nearest obstacle surface). None without observations.

    Examples
    --------
    >>> near_obstacle_share([0.5, 0.09, 0.2, 0.0])
    0.5
    """
    values = np.asarray(clearance, dtype=float)
    if not len(values):
        return None
    return float(np.mean(values < distance))


def speed_smoothness(poses, timestep: float) -> float | None:
    """Mean |Δv| / Δt [m/s²] of the forward speed, each speed the base's displacement over
    one step along its heading; None for fewer than three poses.

    Examples
    --------
    >>> poses = [[0.0, 0, 0], [0.0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.2, 0, 0]]
    >>> round(speed_smoothness(poses, 0.1), 6)  # 0, 1, 1, 0 m/s: |dv| sums to 2 in 3 steps
    6.666667
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    if len(poses) < 3:
        return None
    step = np.diff(poses[:, :2], axis=0)
    speed = (step[:, 0] * np.cos(poses[:-1, 2]) + step[:, 1] * np.sin(poses[:-1, 2])) / timestep
    return float(np.abs(np.diff(speed)).mean() / timestep)


@dataclass(frozen=True, slots=True)
class MapError:
    """A navigator's map against the world: `true` disks in the world, `seen` of them hit by
    the lidar at least once, `mapped` disks in the map, `missed` seen disks no mapped disk
    matches, `invented` mapped disks whose centre lies in no true disk, and `duplicates`
    mapped disks on a true disk another mapped disk already matches. A mapped disk matches
    a true disk when its centre lies inside it (its edge included), one to one, nearest
    first."""

    true: int
    seen: int
    mapped: int
    missed: int
    invented: int
    duplicates: int

    def to_json(self) -> dict[str, Any]:
        return {
            "true": self.true, "seen": self.seen, "mapped": self.mapped,
            "missed": self.missed, "invented": self.invented, "duplicates": self.duplicates,
        }  # fmt: skip


def map_error(mapped, truth, seen) -> MapError:
    """Compare `mapped` disks (k, >=3: x, y, radius [m]) with the world's `truth` (n, 3), of
    which those flagged in `seen` (n,) the lidar hit.

    Examples
    --------
    >>> truth = np.array([[0.0, 0.0, 0.1], [1.0, 0.0, 0.1], [5.0, 0.0, 0.1]])
    >>> mapped = np.array([[0.02, 0.0, 0.1], [3.0, 0.0, 0.1], [-0.05, 0.0, 0.05]])
    >>> map_error(mapped, truth, [True, True, False])
    MapError(true=3, seen=2, mapped=3, missed=1, invented=1, duplicates=1)
    """
    truth = np.asarray(truth, dtype=float).reshape(-1, 3)
    mapped = disk_rows(mapped)
    seen = np.asarray(seen, dtype=bool).reshape(-1)
    of_mapped, of_truth = match_disks(mapped, truth, truth[:, 2])
    unmatched = mapped[of_mapped < 0]
    on_some = np.zeros(len(unmatched), dtype=bool)
    if len(unmatched) and len(truth):
        gap = np.hypot(
            unmatched[:, None, 0] - truth[None, :, 0], unmatched[:, None, 1] - truth[None, :, 1]
        )
        on_some = (gap <= truth[None, :, 2]).any(axis=1)
    return MapError(
        true=len(truth), seen=int(seen.sum()), mapped=len(mapped),
        missed=int((seen & (of_truth < 0)).sum()), invented=int((~on_some).sum()),
        duplicates=int(on_some.sum()),
    )  # fmt: skip


class LidarCoverage(RunObserver):
    """Which of the world's disks the lidar has hit: a scan's point within
    `SEEN_TOLERANCE` of a disk's surface (noise included) marks it seen. Scans are checked
    every `period` [s].

    Parameters
    ----------
    disks : ndarray, shape (n, 3)
        The world's disks: x [m], y [m], radius [m].
    period : float
        Time [s] between two scans checked.
    """

    def __init__(self, disks, period: float = 0.1) -> None:
        self.disks = np.asarray(disks, dtype=float).reshape(-1, 3)
        self.seen = np.zeros(len(self.disks), dtype=bool)
        self._period = float(period)
        self._last = -math.inf

    def observe(self, world: World, observation: Observation) -> Ending | None:
        reading = observation.readings.get(LIDAR)
        if reading is None or reading.time - self._last < self._period - 1e-9:
            return None
        self._last = reading.time
        points = reading.value.points()
        # A disk once seen stays seen: only the others are checked.
        unseen = np.flatnonzero(~self.seen)
        if not len(points) or not len(unseen):
            return None
        disks = self.disks[unseen]
        offset = points[:, None, :] - disks[None, :, :2]
        gap = np.abs(np.hypot(offset[..., 0], offset[..., 1]) - disks[None, :, 2])
        self.seen[unseen] = (gap <= SEEN_TOLERANCE).any(axis=0)
        return None
