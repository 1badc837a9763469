"""The environment's worlds: a scenario, a BARN world, or a generator that draws a new world at
each reset; and what each episode changes in it (the start jitter, the lidar's noise seed),
drawn from the environment's one random generator.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.core.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from sim.experiments.worlds.barn import BarnProtocol, bundled_worlds, read_world_folder
from sim.experiments.worlds.generate import CellularSpec, WorldSpec, spec_from_params
from sim.gym.interface import GymInputError, default_lidar

__all__ = [
    "MAX_JITTER_DRAWS",
    "WorldSource",
    "episode_scenario",
    "resolve_world",
    "with_default_lidar",
]

#: Draws of a jittered start before an episode gives up finding one outside the obstacles.
MAX_JITTER_DRAWS = 100

_FORMS = (
    "a Scenario, a scenario file, {'barn': INDEX} (with 'source' and 'metric' optional), "
    "{'generator': PARAMS or SPEC} (with 'index' optional), or a WorldSpec or CellularSpec"
)


@dataclass(frozen=True, slots=True)
class WorldSource:
    """Where each episode's world comes from: one `fixed` scenario, or world `index` of
    `generator` (a world drawn at each reset when `index` is None), with `overrides`.

    Attributes
    ----------
    label : str
        What the world is, for messages and ``repr``.
    fixed : Scenario or None
        The scenario of every episode.
    generator : WorldSpec or CellularSpec or None
        The generator of the episodes' worlds.
    index : int or None
        The generator's world of every episode; None draws one at each reset.
    overrides : tuple of (str, object)
        Values in place of the generated ones, by dotted key.
    """

    label: str
    fixed: Scenario | None = None
    generator: WorldSpec | CellularSpec | None = None
    index: int | None = None
    overrides: tuple[tuple[str, Any], ...] = ()

    def first(self) -> Scenario:
        """A world of this source, without drawing: the fixed one, or the generator's world
        `index` (0 when it draws), which fixes the spaces of the environment."""
        if self.fixed is not None:
            return self.fixed
        return self.draw(self.index or 0)

    def draw(self, index: int) -> Scenario:
        """The generator's world `index`, with the default lidar if it declares none."""
        assert self.generator is not None
        return with_default_lidar(self.generator.scenario(index, dict(self.overrides)))

    def scenario(self, rng: np.random.Generator, index: int | None = None) -> Scenario:
        """The world of an episode: the fixed one, or the generator's world `index`, else
        the source's own index, else one drawn from `rng`."""
        if self.fixed is not None:
            if index is not None:
                raise GymInputError(f"world_index: {self.label} is one world, not a generator")
            return self.fixed
        if index is None:
            index = self.index if self.index is not None else int(rng.integers(0, 2**31 - 1))
        return self.draw(index)


def with_default_lidar(scenario: Scenario) -> Scenario:
    """`scenario`, with `sim.gym.interface.default_lidar` if it declares no
    ``[sensor.lidar]``: a policy observes a scan."""
    if scenario.lidar is not None:
        return scenario
    return dataclasses.replace(scenario, lidar=default_lidar())


def _overrides(
    robot: str | None, lidar: Mapping[str, Any] | None, overrides: Mapping[str, Any] | None
) -> dict[str, Any]:
    given: dict[str, Any] = {}
    if robot is not None:
        given["robot.model"] = robot
    if lidar is not None:
        if not isinstance(lidar, Mapping):
            raise GymInputError(f"lidar: must be a mapping of [sensor.lidar] keys, got {lidar!r}")
        given |= {f"sensor.lidar.{key}": value for key, value in lidar.items()}
    if overrides is not None:
        if not isinstance(overrides, Mapping):
            raise GymInputError(f"overrides: must be a mapping of dotted keys, got {overrides!r}")
        given |= dict(overrides)
    return given


def resolve_world(
    world: Any,
    *,
    robot: str | None = None,
    lidar: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> WorldSource:
    """`world` as a `WorldSource`, read and validated once.

    Parameters
    ----------
    world : object
        One of: a `Scenario`, taken as it is; a scenario file (str or path); ``{"barn":
        N}``, BARN world N under the challenge's protocol (`BarnProtocol`), from the bundled
        worlds or those of the folder ``"source"`` (laid out as the challenge's
        ``jackal_helper/worlds/BARN``), scored with the metric of version ``"metric"``
        (default 2024); ``{"generator": PARAMS}``, a generator of random worlds
        (`WorldSpec`, `CellularSpec`, or their ``params()``), drawing a new world at each
        reset or always world ``"index"``; or a `WorldSpec` or `CellularSpec` itself.
    robot : str, optional
        ``robot.model`` in place of the world's.
    lidar : mapping, optional
        ``[sensor.lidar]`` keys in place of the world's (a world without the table gets
        `default_lidar` and these).
    overrides : mapping, optional
        Any other scenario values, by dotted key (``{"robot.speed": 1.5}``), as ``--set``.

    Raises
    ------
    GymInputError
        If `world` is none of these forms, or `robot`, `lidar` or `overrides` are given
        with a `Scenario` (give its file instead).
    sim.core.scenario.ScenarioError
        If the file or an override is invalid.
    sim.errors.InputFileError
        If a BARN folder cannot be read.
    """
    given = _overrides(robot, lidar, overrides)
    if isinstance(world, Scenario):
        if given:
            raise GymInputError(
                "robot, lidar and overrides apply to scenario files, BARN and generated "
                f"worlds; give {world.name}'s file instead of its Scenario"
            )
        return WorldSource(world.name, fixed=with_default_lidar(world))
    if isinstance(world, str | os.PathLike):
        return WorldSource(os.fspath(world), fixed=with_default_lidar(load_scenario(world, given)))
    if isinstance(world, WorldSpec | CellularSpec):
        world = {"generator": world}
    if not isinstance(world, Mapping):
        raise GymInputError(f"world: must be {_FORMS}; got {world!r}")
    if "barn" in world:
        return _barn(world, given)
    if "generator" in world:
        return _generated(world, given)
    raise GymInputError(f"world: must be {_FORMS}; got a mapping with keys {sorted(world)}")


def _barn(world: Mapping[str, Any], given: dict[str, Any]) -> WorldSource:
    _refuse_keys(world, ("barn", "source", "metric"))
    index = world["barn"]
    if isinstance(index, bool) or not isinstance(index, int):
        raise GymInputError(f"world: 'barn' must be a world index, got {index!r}")
    source = world.get("source")
    worlds = bundled_worlds() if source is None else read_world_folder(source)
    if index not in worlds:
        where = "the bundled worlds" if source is None else os.fspath(source)
        raise GymInputError(
            f"world: BARN world {index} is not in {where}, which holds {len(worlds)} "
            f"({', '.join(map(str, sorted(worlds)[:8]))}{' ...' if len(worlds) > 8 else ''})"
        )
    try:
        protocol = BarnProtocol(world.get("metric", BarnProtocol().metric_version))
    except ValueError as err:
        raise GymInputError(f"world: 'metric': {err}") from err
    barn = worlds[index]
    scenario = parse_scenario(barn.scenario_data(protocol), f"{barn.name}.toml", given)
    return WorldSource(f"BARN {barn.name}", fixed=with_default_lidar(scenario))


def _generated(world: Mapping[str, Any], given: dict[str, Any]) -> WorldSource:
    _refuse_keys(world, ("generator", "index"))
    spec = world["generator"]
    if isinstance(spec, Mapping):
        spec = spec_from_params(dict(spec))
    if not isinstance(spec, WorldSpec | CellularSpec):
        raise GymInputError(f"world: 'generator' must be a spec or its params, got {spec!r}")
    index = world.get("index")
    if index is not None and (isinstance(index, bool) or not isinstance(index, int) or index < 0):
        raise GymInputError(f"world: 'index' must be an integer >= 0, got {index!r}")
    source = WorldSource(
        f"{spec.kind} worlds of seed {spec.seed}", generator=spec, index=index,
        overrides=tuple(given.items()),
    )  # fmt: skip
    source.first()  # refuse a bad spec or override now, not at the first reset
    return source


def _refuse_keys(world: Mapping[str, Any], known: tuple[str, ...]) -> None:
    unknown = [key for key in world if key not in known]
    if unknown:
        raise GymInputError(
            f"world: unknown key {unknown[0]!r} for this form; it takes {', '.join(known)}"
        )


def episode_scenario(
    scenario: Scenario,
    rng: np.random.Generator,
    jitter: tuple[float, float] = (0.0, 0.0),
) -> Scenario:
    """`scenario` as one episode runs it: the lidar's noise seeded from `rng`, and the start
    moved by up to ``jitter[0]`` [m] (uniform over the disk) and turned by up to
    ``jitter[1]`` [rad] either way, drawn from `rng` until the start is outside every
    inflated obstacle.

    Raises
    ------
    GymInputError
        If no free start is drawn in `MAX_JITTER_DRAWS` draws.
    """
    lidar = scenario.lidar
    if lidar is None:
        raise GymInputError(f"{scenario.name}: an episode needs a lidar (with_default_lidar)")
    distance, angle = jitter
    if distance > 0 or angle > 0:
        scenario = _jittered(scenario, rng, distance, angle)
    seed = int(rng.integers(0, 2**63 - 1))
    return dataclasses.replace(scenario, lidar=dataclasses.replace(lidar, seed=seed))


def _jittered(
    scenario: Scenario, rng: np.random.Generator, distance: float, angle: float
) -> Scenario:
    robot = scenario.robot
    for _ in range(MAX_JITTER_DRAWS):
        radius = distance * math.sqrt(rng.random())
        direction = rng.uniform(0.0, 2.0 * math.pi)
        turn = rng.uniform(-angle, angle) if angle > 0 else 0.0
        start = (robot.start[0] + radius * math.cos(direction),
                 robot.start[1] + radius * math.sin(direction))  # fmt: skip
        moved = dataclasses.replace(
            scenario, robot=dataclasses.replace(robot, start=start, heading=robot.heading + turn)
        )
        try:
            moved.problem(moved.robot_radius())
        except ScenarioError:
            continue
        return moved
    raise GymInputError(
        f"start_jitter: no start within {distance:g} m of {list(robot.start)} is clear of "
        f"{scenario.name}'s obstacles in {MAX_JITTER_DRAWS} draws"
    )
