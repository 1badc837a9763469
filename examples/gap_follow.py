"""A heuristic policy on the lidar scan: follow the free gap nearest the goal's bearing.

It is a policy as a learned one would be, a function from the environment's observation
(``scan``, ``goal`` as distance and bearing, ``velocity``) to an action in [-1, 1]², and it
runs wherever a policy runs::

    testbed barn --policy examples.gap_follow:policy --worlds 0-9 --out gap.jsonl

(from the repository's root, where ``examples`` imports), in ``sim.gym.run_policy`` and as an
agent of ``gymnasium.make("diffbot_testbed/Navigation-v0")``.

The method: every beam's hit is a point in the robot's frame; a heading is free for as far as
no point lies within a corridor of the robot's half-width plus a margin about it. Among the
headings free for the lookahead (or up to the goal, if nearer), it steers to the one nearest
the goal's bearing; when none is, to the one free the farthest. It slows where the way ahead
is short and turns in place when the heading is far off its own.

`policy` is made for the BARN challenge's robot and sensor: the Jackal (footprint 0.333 m,
2.22 m/s and 11.8 rad/s at full action) and the Hokuyo UST-10 (720 beams over 270°).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["GapFollower", "policy"]


@dataclass(frozen=True)
class GapFollower:
    """Follow the free heading nearest the goal.

    Parameters
    ----------
    half_width : float
        Half-width [m] of the corridor a heading must keep clear: the Jackal's half-width
        (0.215 m) and a margin for its corners as it turns.
    lookahead : float
        How far [m] a heading should be free (or up to the goal, if nearer); a heading free
        for less costs `shortfall` per lookahead it falls short.
    min_free : float
        How far [m] a heading must be free to be taken at all; when none is, the robot turns
        in place at `boxed_turn` [rad/s] towards the side with more room.
    shortfall : float
        Cost [rad] of a heading free for no distance at all, against one free for the
        lookahead; the cost of a heading is otherwise its angle [rad] off the goal.
    keep_on : float
        Cost [-] per radian of turning: a goal square to either side is not a coin toss.
    cruise : float
        Speed [m/s] on a free way; slower where the way is short or the turn sharp.
    turn_gain : float
        Yaw rate [rad/s] per radian of heading to the chosen way.
    turn_in_place : float
        Heading [rad] beyond which the robot stops and turns.
    boxed_turn : float
        Yaw rate [rad/s] when boxed in.
    fov : float
        The scan's field of view [rad], centred ahead.
    max_speed, max_yaw_rate : float
        The speed [m/s] and yaw rate [rad/s] of a full action (the environment's
        ``actions.max_speed`` and ``actions.max_yaw_rate``).
    candidates : int
        Headings tried, evenly over the field of view.
    """

    half_width: float = 0.38
    lookahead: float = 2.0
    min_free: float = 0.5
    shortfall: float = 2.0
    keep_on: float = 0.3
    cruise: float = 1.0
    turn_gain: float = 2.0
    turn_in_place: float = math.radians(60.0)
    boxed_turn: float = 1.0
    fov: float = math.radians(270.0)
    max_speed: float = 2.2246
    max_yaw_rate: float = 11.845895790622755
    candidates: int = 181

    def free_distances(self, scan: np.ndarray, headings: np.ndarray) -> np.ndarray:
        """How far [m] the robot can go along each of `headings` [rad] before its corridor
        meets a point the scan `scan` [m] saw, up to twice the lookahead."""
        angles = np.linspace(-0.5 * self.fov, 0.5 * self.fov, len(scan))
        reach = 2.0 * self.lookahead
        near = scan < reach
        x, y = scan[near] * np.cos(angles[near]), scan[near] * np.sin(angles[near])
        ux, uy = np.cos(headings)[:, None], np.sin(headings)[:, None]
        along = ux * x + uy * y
        across = np.abs(-uy * x + ux * y)
        blocking = (along > 0.0) & (across < self.half_width)
        # Where the corridor's leading edge, a half-width disk, first touches the point.
        entry = along - np.sqrt(np.maximum(self.half_width**2 - across**2, 0.0))
        distance = np.where(blocking, entry, np.inf)
        return np.minimum(distance.min(axis=1, initial=np.inf), reach)

    def __call__(self, observation: Mapping[str, np.ndarray]) -> np.ndarray:
        """The action (speed, yaw rate as fractions of the full action) for `observation`."""
        scan = np.asarray(observation["scan"], dtype=float)
        goal_distance, bearing = (float(v) for v in observation["goal"])
        headings = np.linspace(-0.5 * self.fov, 0.5 * self.fov, self.candidates)
        free = self.free_distances(scan, headings)
        wanted = min(goal_distance, self.lookahead)
        off = np.abs(np.mod(headings - bearing + math.pi, 2 * math.pi) - math.pi)
        cost = off + self.shortfall * np.maximum(0.0, wanted - free) / self.lookahead
        cost += self.keep_on * np.abs(headings)
        cost[free < self.min_free] = np.inf
        if not np.isfinite(cost).any():
            side = 1.0 if free[headings > 0].max() >= free[headings < 0].max() else -1.0
            return np.array([0.0, side * self.boxed_turn / self.max_yaw_rate], dtype=np.float32)
        choice = int(np.argmin(cost))
        heading = float(headings[choice])
        # The way is as long as the chosen heading is free, and no longer than what lies
        # straight ahead, with half a metre for the turn that is under way.
        ahead = float(self.free_distances(scan, np.zeros(1))[0])
        room = min(float(free[choice]), ahead + 0.5)
        slow = min(1.0, max(0.0, (room - 0.5 * self.min_free) / self.lookahead))
        speed = self.cruise * slow * max(0.0, math.cos(heading)) ** 2
        if abs(heading) > self.turn_in_place:
            speed = 0.0
        yaw_rate = max(-self.max_yaw_rate, min(self.max_yaw_rate, self.turn_gain * heading))
        return np.array([speed / self.max_speed, yaw_rate / self.max_yaw_rate], dtype=np.float32)


#: The policy for BARN's Jackal and its UST-10 lidar.
policy = GapFollower()
