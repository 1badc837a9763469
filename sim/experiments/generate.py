"""Random worlds of disks for sweeps: world `index` of a `WorldSpec` is a pure function of the
spec's parameters and `index`, so every process that draws it draws the same world.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from sim.core.scenario import FIELDS, Scenario, parse_scenario
from sim.errors import BadInputError

__all__ = ["GenerateError", "WorldSpec"]

# Bump when the drawing below changes, so that old results never match new worlds' ids.
_ALGORITHM_VERSION = 1

# Start and goal keep this much [m] beyond every inflated disk, so they are strictly outside.
_ENDPOINT_MARGIN = 0.05

# Draws of one disk centre (without overlap) or of one endpoint before giving up.
_MAX_DRAWS = 10_000

_DEFAULT_CLEARANCE = next(f for f in FIELDS if f.name == "planner.clearance").default_value


class GenerateError(BadInputError):
    """Generator parameters that are invalid, or a world that cannot be drawn with them."""


@functools.cache
def _footprint_radius() -> float:
    """Footprint radius [m] of the bundled robot, which generated worlds use."""
    from sim.core.robot import DEFAULT_URDF, load_robot_geometry

    return float(load_robot_geometry(DEFAULT_URDF).footprint_radius)


@dataclass(frozen=True, slots=True)
class WorldSpec:
    """How random worlds are drawn.

    World `index` draws from ``numpy.random.default_rng([seed, index])``: its number of
    disks, their radii and centres, then the start and the goal, each outside every inflated
    disk (radius + robot footprint + `clearance`) by a margin. The robot starts facing the
    goal. Everything not drawn takes the scenario file's defaults.

    Parameters
    ----------
    seed : int
        Seed of the sweep, >= 0.
    disks : tuple of int
        Least and most disks per world (inclusive), drawn uniformly.
    radius : tuple of float
        Least and largest disk radius [m], drawn uniformly.
    density : float or None
        Summed disk area over field area, in (0, 1): the square field's side follows from
        each world's disks. None when `field` is given.
    field : float or None
        Side [m] of the square field, the same for every world; it replaces `density`.
    overlap : bool
        Whether inflated disks may overlap, forming walls (True), or must keep apart so that
        the robot fits between any two (False).
    min_distance : float or None
        Least start-to-goal distance [m]; default half the field's side.
    clearance : float
        The scenario's ``planner.clearance`` [m].

    Raises
    ------
    GenerateError
        Naming the first parameter out of range.

    Examples
    --------
    >>> spec = WorldSpec(seed=7, disks=(2, 4), radius=(0.1, 0.2), density=0.1)
    >>> spec.data(3) == WorldSpec(seed=7, disks=(2, 4), radius=(0.1, 0.2), density=0.1).data(3)
    True
    >>> spec.name(3).endswith("-s7-00003"), len(spec.scenario(3).obstacles) in (2, 3, 4)
    (True, True)
    """

    seed: int = 0
    disks: tuple[int, int] = (3, 8)
    radius: tuple[float, float] = (0.1, 0.3)
    density: float | None = 0.1
    field: float | None = None
    overlap: bool = True
    min_distance: float | None = None
    clearance: float = _DEFAULT_CLEARANCE

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise GenerateError(f"seed: must be an integer >= 0, got {self.seed!r}")
        low, high = self.disks
        if not (0 <= low <= high):
            raise GenerateError(f"disks: must be 0 <= least <= most, got {low} {high}")
        small, large = self.radius
        if not (0 < small <= large and math.isfinite(large)):
            raise GenerateError(f"radius: must be 0 < least <= largest, got {small} {large}")
        if self.field is not None:
            object.__setattr__(self, "density", None)
        elif self.density is None:
            raise GenerateError("density: give a density or a field size")
        if self.density is not None:
            if not (0 < self.density < 1):
                raise GenerateError(f"density: must be in (0, 1), got {self.density}")
            if low == 0:
                raise GenerateError("disks: a field sized by density needs at least 1 disk")
        if self.field is not None and not (0 < self.field < math.inf):
            raise GenerateError(f"field: must be > 0 and finite, got {self.field}")
        if self.min_distance is not None and not (0 <= self.min_distance < math.inf):
            raise GenerateError(f"min_distance: must be >= 0 and finite, got {self.min_distance}")
        if not (0 <= self.clearance < math.inf):
            raise GenerateError(f"clearance: must be >= 0 and finite, got {self.clearance}")

    @property
    def inflation(self) -> float:
        """How much [m] the planner grows each disk: the robot footprint plus `clearance`."""
        return _footprint_radius() + self.clearance

    @property
    def digest(self) -> str:
        """8 hex digits identifying every parameter but the seed, for world names."""
        parameters = {**asdict(self), "version": _ALGORITHM_VERSION, "inflation": self.inflation}
        del parameters["seed"]
        text = json.dumps(parameters, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]

    def name(self, index: int) -> str:
        """Name of world `index`, such as ``gen-1a2b3c4d-s0-00042``: unique per world."""
        return f"gen-{self.digest}-s{self.seed}-{index:05d}"

    def data(self, index: int) -> dict[str, Any]:
        """World `index` as a scenario document in the TOML layout (see `parse_scenario`).

        Raises
        ------
        GenerateError
            If its disks cannot be placed without overlap, or no start and goal fit.
        """
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise GenerateError(f"index: must be an integer >= 0, got {index!r}")
        rng = np.random.default_rng([self.seed, index])
        inflation = self.inflation
        count = int(rng.integers(self.disks[0], self.disks[1], endpoint=True))
        # Largest first: without overlap, the big disks are the hard ones to place.
        radii = np.sort(rng.uniform(*self.radius, size=count))[::-1]
        side = self.field
        if side is None:
            side = math.sqrt(float(np.sum(np.pi * radii**2)) / self.density)
        if self.overlap:
            centers = rng.uniform(0.0, side, size=(count, 2))
        else:
            centers = self._apart(rng, radii + inflation, side, index)
        reach = radii + inflation + _ENDPOINT_MARGIN
        start = self._free_point(rng, centers, reach, side, index, "start")
        least = side / 2 if self.min_distance is None else self.min_distance
        goal = self._free_point(rng, centers, reach, side, index, "goal", start, least)
        heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
        return {
            "name": self.name(index),
            "robot": {"start": list(start), "heading": heading},
            "goal": {"position": list(goal)},
            "planner": {"clearance": self.clearance},
            "obstacles": [
                {"center": [float(x), float(y)], "radius": float(r)}
                for (x, y), r in zip(centers, radii, strict=True)
            ],
        }

    def scenario(self, index: int) -> Scenario:
        """World `index` as a validated `Scenario` (its path is ``<name>.toml``).

        Raises
        ------
        GenerateError
            As `data` does.
        sim.core.scenario.ScenarioError
            If the document fails validation (a bug of this module).
        """
        data = self.data(index)
        return parse_scenario(data, f"{data['name']}.toml")

    def _apart(
        self, rng: np.random.Generator, reach: np.ndarray, side: float, index: int
    ) -> np.ndarray:
        """Centres, one disk at a time, until each is clear of the inflated disks before it."""
        centers = np.empty((len(reach), 2))
        for k in range(len(reach)):
            for _ in range(_MAX_DRAWS):
                candidate = rng.uniform(0.0, side, size=2)
                gaps = np.hypot(*(centers[:k] - candidate).T) - reach[:k] - reach[k]
                if (gaps > 0).all():
                    centers[k] = candidate
                    break
            else:
                raise GenerateError(
                    f"{self.name(index)}: cannot place disk {k + 1} of {len(reach)} without "
                    f"overlap in a {side:.3g} m field; lower the density or allow overlap"
                )
        return centers

    def _free_point(
        self,
        rng: np.random.Generator,
        centers: np.ndarray,
        reach: np.ndarray,
        side: float,
        index: int,
        what: str,
        other: tuple[float, float] | None = None,
        least: float = 0.0,
    ) -> tuple[float, float]:
        """A point of the field outside every disk's `reach` [m], `least` [m] from `other`."""
        for _ in range(_MAX_DRAWS):
            x, y = rng.uniform(0.0, side, size=2)
            if (np.hypot(centers[:, 0] - x, centers[:, 1] - y) > reach).all() and (
                other is None or math.dist((x, y), other) >= least
            ):
                return (float(x), float(y))
        raise GenerateError(
            f"{self.name(index)}: no free {what} in a {side:.3g} m field; "
            "lower the density, the disks or the minimum distance"
        )
