"""Random worlds for sweeps: disks in a square field (`WorldSpec`) or BARN-like grids grown by a
cellular automaton inside walls (`CellularSpec`). World `index` of a spec is a pure function of
its parameters and `index`, so every process that draws it draws the same world.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from planner.checks import is_integer_at_least, is_number
from sim.core.resources import DEFAULT_MAX_DISKS
from sim.core.scenario import FIELDS, Scenario, parse_scenario, scenario_toml
from sim.errors import BadInputError, LimitError

__all__ = ["GENERATORS", "CellularSpec", "GenerateError", "WorldSpec", "spec_from_params"]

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


class _Generator:
    """What every spec offers on top of its ``name(index)`` and ``data(index)``."""

    __slots__ = ()
    #: The spec's name in `GENERATORS` and in the ``generator`` of a sweep's records.
    kind = ""

    def name(self, index: int) -> str:
        raise NotImplementedError

    def data(self, index: int) -> dict[str, Any]:
        raise NotImplementedError

    def scenario(self, index: int, overrides: Mapping[str, Any] | None = None) -> Scenario:
        """World `index` as a validated `Scenario` (its path is ``<name>.toml``), with the
        values of `overrides` in place of the generated ones (see
        `sim.core.scenario.load_scenario`).

        Raises
        ------
        GenerateError
            As `data` does.
        sim.core.scenario.ScenarioError
            If the document fails validation (a bug of this module).
        """
        data = self.data(index)
        return parse_scenario(data, f"{data['name']}.toml", overrides)

    def toml(self, index: int) -> str:
        """World `index` as the text of a scenario file that runs it again."""
        parameters = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        comment = f"World {index} of {type(self).__name__}({parameters})."
        return scenario_toml(self.data(index), comment=comment)

    @property
    def most_disks(self) -> int:
        """The most disks [-] a world of this spec can hold."""
        raise NotImplementedError

    def check_size(self, max_disks: int = DEFAULT_MAX_DISKS) -> None:
        """Refuse a spec whose worlds may hold more than `max_disks` disks, before one is drawn.

        Raises
        ------
        sim.errors.LimitError
            Naming ``--max-disks``, the flag that raises the limit.
        """
        if self.most_disks > max_disks:
            raise LimitError(
                None, "--max-disks",
                f"a {self.kind} world of up to {self.most_disks:.3g} disks is beyond the limit of "
                f"{max_disks} disks per world",
            )  # fmt: skip

    def params(self) -> dict[str, Any]:
        """The spec's parameters as JSON values; `spec_from_params` makes the spec again."""
        return {"kind": self.kind, **json.loads(json.dumps(asdict(self)))}  # type: ignore[call-overload]

    @property
    def digest(self) -> str:
        """8 hex digits identifying every parameter but the seed, for world names."""
        parameters = {**self.params(), "version": _ALGORITHM_VERSION, "inflation": self.inflation}
        del parameters["seed"]
        if parameters.pop("kind") != WorldSpec.kind:
            parameters["kind"] = self.kind
        text = json.dumps(parameters, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]

    @property
    def inflation(self) -> float:
        """How much [m] the planner grows each disk: the robot footprint plus `clearance`."""
        return _footprint_radius() + self.clearance  # type: ignore[attr-defined]


def _check_index(index: int) -> None:
    if not is_integer_at_least(index, 0):
        raise GenerateError(f"index: must be an integer >= 0, got {index!r}")


@dataclass(frozen=True, slots=True)
class WorldSpec(_Generator):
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
        if not is_integer_at_least(self.seed, 0):
            raise GenerateError(f"seed: must be an integer >= 0, got {self.seed!r}")
        if not (len(self.disks) == 2 and all(is_integer_at_least(d, 0) for d in self.disks)):
            raise GenerateError(f"disks: must be two integers >= 0, got {self.disks!r}")
        low, high = self.disks
        if not (0 <= low <= high):
            raise GenerateError(f"disks: must be 0 <= least <= most, got {low} {high}")
        if not (len(self.radius) == 2 and all(is_number(r) for r in self.radius)):
            raise GenerateError(f"radius: must be two numbers, got {self.radius!r}")
        if not isinstance(self.overlap, bool):
            raise GenerateError(f"overlap: must be true or false, got {self.overlap!r}")
        for key in ("density", "field", "min_distance", "clearance"):
            value = getattr(self, key)
            if not (is_number(value) or (value is None and key != "clearance")):
                raise GenerateError(f"{key}: must be a number, got {value!r}")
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

    kind = "random"

    @property
    def most_disks(self) -> int:
        """The most disks [-] a world holds: the upper end of `disks`."""
        return self.disks[1]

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
        _check_index(index)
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


@dataclass(frozen=True, slots=True)
class CellularSpec(_Generator):
    """BARN-like worlds: a grid of cells, filled at random and smoothed by a cellular
    automaton into clusters, one cylinder per filled cell, inside a walled field.

    World `index` draws from ``numpy.random.default_rng([seed, index])``. Each cell is
    filled with probability `fill`; then `smoothing` times, every cell becomes filled if at
    least 5 of its 8 neighbours are, empty if at most 3 are (the rule of cave generators,
    which BARN's worlds use). Cells outside the grid count as empty. The grid of
    ``columns × rows`` cells of side `cell` is the middle of the field; the start is in the
    free strip below it, facing +y, and the goal in the free strip above it, `margin` [m] deep
    each; ``field.bounds`` is the field's rectangle, so the walls close it on every side.
    Not every world has a path: a clustered grid may wall the goal off.

    Parameters
    ----------
    seed : int
        Seed of the sweep, >= 0.
    fill : float
        Probability that a cell starts filled, in [0, 1).
    smoothing : int
        Iterations of the automaton, >= 0.
    columns, rows : int
        Grid size in cells (BARN's is 30 × 30).
    cell : float
        Cell side [m]; each cylinder's diameter (BARN: 0.15).
    margin : float
        Depth [m] of the free strips below and above the grid.
    clearance : float
        The scenario's ``planner.clearance`` [m].

    Examples
    --------
    >>> spec = CellularSpec(seed=3)
    >>> spec.data(1) == CellularSpec(seed=3).data(1), spec.name(1).startswith("barn-")
    (True, True)
    >>> spec.scenario(1).field.bounds
    (0.0, 0.0, 4.5, 6.5)
    """

    seed: int = 0
    fill: float = 0.4
    smoothing: int = 2
    columns: int = 30
    rows: int = 30
    cell: float = 0.15
    margin: float = 1.0
    clearance: float = _DEFAULT_CLEARANCE

    kind = "barn"

    @property
    def most_disks(self) -> int:
        """The most disks [-] a world holds: one per cell of its grid."""
        return self.columns * self.rows

    def __post_init__(self) -> None:
        if not is_integer_at_least(self.seed, 0):
            raise GenerateError(f"seed: must be an integer >= 0, got {self.seed!r}")
        for key in ("fill", "cell", "margin", "clearance"):
            if not is_number(getattr(self, key)):
                raise GenerateError(f"{key}: must be a number, got {getattr(self, key)!r}")
        if not (0 <= self.fill < 1):
            raise GenerateError(f"fill: must be in [0, 1), got {self.fill}")
        for key in ("smoothing", "columns", "rows"):
            value = getattr(self, key)
            least = 0 if key == "smoothing" else 1
            if not is_integer_at_least(value, least):
                raise GenerateError(f"{key}: must be an integer >= {least}, got {value!r}")
        if not (0 < self.cell < math.inf):
            raise GenerateError(f"cell: must be > 0 and finite, got {self.cell}")
        if not (0 <= self.clearance < math.inf):
            raise GenerateError(f"clearance: must be >= 0 and finite, got {self.clearance}")
        reach = self.inflation + _ENDPOINT_MARGIN
        if not (2 * reach <= self.margin < math.inf) or self.columns * self.cell < 2 * reach:
            raise GenerateError(
                f"margin: the start and goal strips must be at least {2 * reach:.3g} m deep "
                f"and wide for the robot, got margin {self.margin} and width "
                f"{self.columns * self.cell:.3g} m"
            )

    def name(self, index: int) -> str:
        """Name of world `index`, such as ``barn-1a2b3c4d-s0-00042``."""
        return f"barn-{self.digest}-s{self.seed}-{index:05d}"

    def grid(self, index: int) -> np.ndarray:
        """World `index`'s filled cells, a boolean array of shape (rows, columns), row 0 at
        the bottom."""
        _check_index(index)
        rng = np.random.default_rng([self.seed, index])
        filled = rng.random((self.rows, self.columns)) < self.fill
        for _ in range(self.smoothing):
            padded = np.pad(filled.astype(np.int8), 1)
            neighbours = sum(
                padded[1 + dy : 1 + dy + self.rows, 1 + dx : 1 + dx + self.columns]
                for dy in (-1, 0, 1)
                for dx in (-1, 0, 1)
                if dy or dx
            )
            filled = np.where(neighbours >= 5, True, np.where(neighbours <= 3, False, filled))
        return filled

    def data(self, index: int) -> dict[str, Any]:
        """World `index` as a scenario document in the TOML layout (see `parse_scenario`)."""
        rows, columns = np.nonzero(self.grid(index))
        # Rounded to the picometre: a cell's centre is the decimal it is meant to be (0.225,
        # not 0.22499999999999998), and the file holds that shortest decimal.
        width = _decimal(self.columns * self.cell)
        height = _decimal(self.rows * self.cell + 2 * self.margin)
        xs = (columns + 0.5) * self.cell
        ys = self.margin + (rows + 0.5) * self.cell
        return {
            "name": self.name(index),
            "robot": {
                "start": [_decimal(0.5 * width), _decimal(0.5 * self.margin)],
                "heading": 0.5 * math.pi,
            },
            "goal": {"position": [_decimal(0.5 * width), _decimal(height - 0.5 * self.margin)]},
            "planner": {"clearance": self.clearance},
            "field": {"bounds": [0.0, 0.0, width, height]},
            "obstacles": [
                {"center": [_decimal(x), _decimal(y)], "radius": _decimal(0.5 * self.cell)}
                for x, y in zip(xs, ys, strict=True)
            ],
        }


def _decimal(value: float) -> float:
    """`value` [m] rounded to 1e-12 m: sums of cell sides without their binary round-off."""
    return round(float(value), 12)


#: The world generators by their `kind`.
GENERATORS: dict[str, type[_Generator]] = {
    WorldSpec.kind: WorldSpec,
    CellularSpec.kind: CellularSpec,
}


def spec_from_params(params: dict[str, Any]) -> WorldSpec | CellularSpec:
    """The spec whose `params` these are, as a sweep's records hold them.

    Raises
    ------
    GenerateError
        If the kind is unknown or a parameter is invalid.
    """
    values = dict(params)
    kind = values.pop("kind", WorldSpec.kind)
    if not isinstance(kind, str) or kind not in GENERATORS:
        raise GenerateError(
            f"kind: unknown generator {kind!r}; choose one of {', '.join(GENERATORS)}"
        )
    spec_type = GENERATORS[kind]
    try:
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        return spec_type(**values)  # type: ignore[return-value]
    except GenerateError:
        raise
    except (TypeError, ValueError) as err:  # a missing or unknown parameter, a wrong type
        raise GenerateError(f"{kind} generator: {err}") from err
