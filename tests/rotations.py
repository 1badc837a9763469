"""The rotation of a URDF or SDF origin's roll, pitch and yaw, written out here so that tests
check the code's own transforms against it."""

from __future__ import annotations

import math

import numpy as np


def rpy_rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll): rolled about x, then pitched about y, then yawed about z,
    all about the fixed axes."""
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)],
                   [0, math.sin(roll), math.cos(roll)]])  # fmt: skip
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0],
                   [-math.sin(pitch), 0, math.cos(pitch)]])  # fmt: skip
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                   [0, 0, 1]])  # fmt: skip
    return rz @ ry @ rx
