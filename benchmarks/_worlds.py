"""Seeded random worlds of disks for benchmarks, and their polygon approximations.

Two kinds of world, both on a square field whose side grows with the number of disks so
that the density stays the same at every size:

``disjoint``
    Disks rejection-sampled so that no two *inflated* disks overlap (they keep at least
    `gap` [m] apart, enough that their circumscribed polygons stay apart too).
``overlapping``
    Denser, with disks placed independently: they overlap, touch and form walls.

The start and the goal lie at the middle of the left and right sides, just outside the
band where disks are placed, so they are outside every inflated disk and can never be
enclosed by a wall of disks. The same ``(kind, n, seed)`` always gives the same world.

>>> w = random_world("disjoint", 20, seed=1)
>>> len(w.disks), w.problem().inflation
(20, 0.25)
>>> random_world("disjoint", 20, seed=1) == w
True
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner import Disk, Problem
from sim.experiments.worlds.barn import GOAL as BARN_GOAL
from sim.experiments.worlds.barn import START as BARN_START
from sim.experiments.worlds.gazebo import read_sdf

__all__ = [
    "BARN_GOAL",
    "BARN_START",
    "KINDS",
    "World",
    "barn_world",
    "disjoint_world",
    "overlapping_world",
    "random_world",
    "regular_polygon",
]

#: The kinds of world `random_world` builds.
KINDS: tuple[str, ...] = ("disjoint", "overlapping")

_KIND_CODE = {"disjoint": 1, "overlapping": 2}


@dataclass(frozen=True, slots=True)
class World:
    """A generated world: real disks, the inflation [m], start, goal and the field.

    `field` is ``(xmin, ymin, xmax, ymax)`` [m], the square the disk centres were drawn in.
    """

    kind: str
    seed: int
    disks: tuple[Disk, ...]
    inflation: float
    start: tuple[float, float]
    goal: tuple[float, float]
    field: tuple[float, float, float, float]

    @property
    def size(self) -> int:
        return len(self.disks)

    def problem(self) -> Problem:
        """The planning problem; raises `InvalidProblemError` if an endpoint is blocked."""
        return Problem(self.start, self.goal, self.disks, self.inflation)

    def inflated(self) -> tuple[Disk, ...]:
        return tuple(d.inflated(self.inflation) for d in self.disks)

    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box of the inflated disks, start and goal [m]."""
        centers = np.array([d.center for d in self.disks]).reshape(-1, 2)
        radii = np.array([d.radius + self.inflation for d in self.disks])
        xs = [self.start[0], self.goal[0], *(centers[:, 0] - radii), *(centers[:, 0] + radii)]
        ys = [self.start[1], self.goal[1], *(centers[:, 1] - radii), *(centers[:, 1] + radii)]
        return (min(xs), min(ys), max(xs), max(ys))


def _rng(kind: str, n: int, seed: int) -> np.random.Generator:
    # One independent stream per (kind, size, seed): adding a size changes no other world.
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(n), _KIND_CODE[kind]]))


def _field_side(radii: np.ndarray, inflation: float, coverage: float) -> float:
    """Side [m] of the square whose area the inflated disks cover `coverage` times."""
    area = float(np.sum(np.pi * (radii + inflation) ** 2))
    return math.sqrt(area / coverage) if area > 0 else 1.0


def _endpoints(side: float, reach: float) -> tuple[tuple[float, float], tuple[float, float]]:
    # Disks reach at most `reach` beyond the field, so these points are outside them all.
    return (-reach, side / 2.0), (side + reach, side / 2.0)


def disjoint_world(
    n: int,
    seed: int = 0,
    *,
    radius: tuple[float, float] = (0.2, 0.5),
    inflation: float = 0.25,
    coverage: float = 0.3,
    gap: float = 0.05,
    endpoint_clearance: float = 0.1,
    max_tries: int = 100_000,
) -> World:
    """`n` disks whose inflated disks keep at least `gap` [m] apart.

    Radii [m] are uniform in `radius`; the field is sized so the inflated disks cover
    `coverage` of it. Larger disks are placed first, each centre drawn uniformly until it
    fits (at most `max_tries` draws per disk, else `RuntimeError`).
    """
    rng = _rng("disjoint", n, seed)
    radii = np.sort(rng.uniform(*radius, size=n))[::-1]
    side = _field_side(radii, inflation, coverage)
    big = radii + inflation
    centers = np.empty((n, 2))
    # Placed disks by grid cell: a disk that keeps a new one too close lies in one of the
    # 3 x 3 cells around it, so each draw is checked against those only.
    cell = 2.0 * float(big.max(initial=0.0)) + gap
    placed: dict[tuple[int, int], list[int]] = {}
    for k in range(n):
        for _ in range(max_tries):
            c = rng.uniform(0.0, side, size=2)
            i, j = int(c[0] // cell), int(c[1] // cell)
            near = [
                m
                for di in (-1, 0, 1)
                for dj in (-1, 0, 1)
                for m in placed.get((i + di, j + dj), ())
            ]
            d = np.hypot(*(centers[near] - c).T)
            if (d >= big[near] + big[k] + gap).all():
                centers[k] = c
                placed.setdefault((i, j), []).append(k)
                break
        else:
            raise RuntimeError(f"could not place disk {k} of {n} (coverage {coverage} too high)")
    order = rng.permutation(n)
    disks = tuple(Disk(tuple(centers[i]), float(radii[i])) for i in order)
    reach = float(big.max(initial=0.0)) + endpoint_clearance
    start, goal = _endpoints(side, reach)
    return World("disjoint", seed, disks, inflation, start, goal, (0.0, 0.0, side, side))


def overlapping_world(
    n: int,
    seed: int = 0,
    *,
    radius: tuple[float, float] = (0.2, 0.5),
    inflation: float = 0.25,
    coverage: float = 0.7,
    endpoint_clearance: float = 0.1,
) -> World:
    """`n` disks with independent uniform centres: overlaps and walls allowed.

    `coverage` is the summed area of the inflated disks over the field's area (the union
    covers about ``1 - exp(-coverage)`` of it).
    """
    rng = _rng("overlapping", n, seed)
    radii = rng.uniform(*radius, size=n)
    side = _field_side(radii, inflation, coverage)
    centers = rng.uniform(0.0, side, size=(n, 2))
    disks = tuple(Disk(tuple(c), float(r)) for c, r in zip(centers, radii, strict=True))
    reach = float((radii + inflation).max(initial=0.0)) + endpoint_clearance
    start, goal = _endpoints(side, reach)
    return World("overlapping", seed, disks, inflation, start, goal, (0.0, 0.0, side, side))


def random_world(kind: str, n: int, seed: int = 0, **params) -> World:
    """The world of `kind` (one of `KINDS`) with `n` disks for `seed`."""
    if kind == "disjoint":
        return disjoint_world(n, seed, **params)
    if kind == "overlapping":
        return overlapping_world(n, seed, **params)
    raise ValueError(f"unknown kind {kind!r}; choose one of {', '.join(KINDS)}")


def regular_polygon(
    disk: Disk, sides: int = 16, *, circumscribed: bool = True, clockwise: bool = False
) -> np.ndarray:
    """Vertices (sides, 2) of a regular polygon about `disk`, first vertex not repeated.

    Circumscribed polygons contain the disk (their edges touch it); inscribed ones lie
    inside it (their vertices are on it).
    """
    scale = 1.0 / math.cos(math.pi / sides) if circumscribed else 1.0
    angles = 2.0 * math.pi * np.arange(sides) / sides
    if clockwise:
        angles = -angles
    offsets = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return np.asarray(disk.center) + disk.radius * scale * offsets


def barn_world(path: str | Path, inflation: float = 0.2) -> World:
    """The cylinders of a BARN Gazebo world file, read by the testbed's importer, with the
    challenge's start and goal. The world's number (``world_49.world`` gives 49) is its
    seed."""
    disks = tuple(Disk(c.center, c.radius) for c in read_sdf(path).cylinders)
    if not disks:
        raise ValueError(f"{path}: no cylinders")
    number = re.search(r"(\d+)", Path(path).stem)
    centers = np.array([d.center for d in disks])
    field = tuple(float(v) for v in (*centers.min(axis=0), *centers.max(axis=0)))
    seed = int(number[1]) if number else 0
    return World("barn", seed, disks, inflation, BARN_START, BARN_GOAL, field)
