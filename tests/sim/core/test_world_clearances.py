"""The world's ray ranges: every ray of a batch measures the distance to the first wall."""

from __future__ import annotations

import math

import numpy as np

from sim.core.world import World

BOUNDS = (-1.0, 2.0, 3.0, 7.5)


def _ray_to_walls(origin, angle, bounds) -> float:
    """Distance from `origin` inside `bounds` along `angle` to the first wall face."""
    x, y = origin
    xmin, ymin, xmax, ymax = bounds
    c, s = math.cos(angle), math.sin(angle)
    times = []
    if c > 1e-12:
        times.append((xmax - x) / c)
    if c < -1e-12:
        times.append((xmin - x) / c)
    if s > 1e-12:
        times.append((ymax - y) / s)
    if s < -1e-12:
        times.append((ymin - y) / s)
    return min(times)


def test_rays_measure_the_distance_to_the_walls_in_every_direction():
    # More rays than one rayTestBatch call answers (16 383), so the last come from a second.
    origin = (0.2, 3.1)
    angles = np.linspace(-math.pi, math.pi, 16_384 + 21, endpoint=False)
    with World(bounds=BOUNDS) as world:
        got = world.ray_ranges(origin, angles, 0.1, 20.0)
    want = [_ray_to_walls(origin, a, BOUNDS) for a in angles]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-4)
