"""Policies the tests run by name (``tests.sim.gym.policies:NAME``), as ``--policy`` imports
them."""

from __future__ import annotations

import numpy as np


def straight(observation):
    """Half speed ahead, whatever it sees."""
    return np.array([0.5, 0.0], dtype=np.float32)


def to_goal(observation):
    """Turn towards the goal and drive to it, slowing to a stop on it."""
    distance, bearing = (float(v) for v in observation["goal"])
    speed = min(0.3, 0.8 * distance) if abs(bearing) < 0.5 else 0.0
    return np.array([speed, np.clip(0.3 * bearing, -1.0, 1.0)], dtype=np.float32)


def still(observation):
    """Stay where it is."""
    return np.zeros(2, dtype=np.float32)


not_callable = 3
