"""The table of navigators: a name to a factory ``(scenario, **options) -> Navigator``.

Built in:

- ``oracle:<method>``: plan once on the known map with the method, walk the DDA reference and
  track it (`sim.core.navigation.PathFollower`);
- ``replan:<method>``: plan with the method on the disks the lidar has seen, and replan when
  a new one blocks the path (`sim.core.replan.ReplanNavigator`);
- ``dwa`` and ``dwa-fast``: the BARN challenge's DWA baselines on the lidar's points
  (`sim.core.dwa.DWANavigator`).

Any installed distribution adds navigators through the entry-point group
``diffbot_testbed.navigators``: the entry point's name is the navigator's name, and its
object a factory ``f(scenario, **options)`` returning an object with ``period`` and
``command(observation)`` (`sim.core.loop.Navigator`). A plugin is loaded when first asked
for, and a broken one fails with its own name in the message.
"""

from __future__ import annotations

import functools
import importlib.metadata
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import planner
from sim.core.loop import Navigator
from sim.core.navigation import ORACLE
from sim.errors import BadInputError

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = [
    "ENTRY_POINT_GROUP",
    "NAVIGATOR_KINDS",
    "NavigatorError",
    "NavigatorInfo",
    "NavigatorPluginError",
    "make_navigator",
    "navigator_info",
    "navigator_names",
    "with_lidar",
]

#: The entry-point group in which installed distributions register navigators.
ENTRY_POINT_GROUP = "diffbot_testbed.navigators"

#: A factory: the scenario (with a lidar) and the navigator's options to a navigator.
Factory = Callable[..., Navigator]


class NavigatorError(BadInputError):
    """An unknown navigator name, or options a navigator refuses."""


class NavigatorPluginError(NavigatorError):
    """A navigator plugin that cannot be loaded, raises, or returns no navigator."""


@dataclass(frozen=True, slots=True)
class NavigatorInfo:
    """A navigator found by name.

    Attributes
    ----------
    name : str
        The name as given: ``oracle:exact``, ``replan:tangent-graph``, ``dwa``, a plugin's.
    origin : str
        ``built-in`` or ``plugin NAME = VALUE from DIST VERSION``.
    factory : callable
        ``factory(scenario, **options) -> Navigator``.
    method : str or None
        The planning method of ``oracle:`` and ``replan:`` navigators, None for the others.
    senses : bool
        Whether it reads the lidar: a run gives it the scenario's ``[sensor.lidar]``, or
        the UST-10 of the defaults if the scenario declares none.
    """

    name: str
    origin: str
    factory: Factory
    method: str | None = None
    senses: bool = True

    @property
    def oracle(self) -> bool:
        return self.name.startswith(f"{ORACLE}:")


def _oracle(method: str) -> Factory:
    def make(scenario: Scenario, **options: Any) -> Navigator:
        from sim.core.limits import scenario_reference
        from sim.core.navigation import PathFollower

        _no_options(f"{ORACLE}:{method}", options)
        plan = scenario.plan(method)
        if plan.trajectory is None:
            raise NavigatorError(f"{ORACLE}:{method}: no path from the start to the goal")
        reference = scenario_reference(
            scenario, plan.trajectory, scenario.robot.geometry,
            stop_and_turn=not plan.trajectory.is_g1(),
        )  # fmt: skip
        return PathFollower(reference, scenario.robot.geometry, scenario.sim.timestep)

    return make


def _replan(method: str) -> Factory:
    def make(scenario: Scenario, **options: Any) -> Navigator:
        from sim.core.replan import ReplanNavigator, ReplanOptions

        try:
            chosen = ReplanOptions.from_options(**options)
        except (TypeError, ValueError) as err:
            raise NavigatorError(f"replan:{method}: {err}") from err
        return ReplanNavigator(scenario, method, chosen)

    return make


def _dwa(fast: bool) -> Factory:
    def make(scenario: Scenario, **options: Any) -> Navigator:
        import dataclasses

        from sim.core.dwa import DWA, DWA_FAST, DWANavigator, _options
        from sim.core.robot import ROBOT_MODELS

        config = DWA_FAST if fast else DWA
        if scenario.robot.urdf != ROBOT_MODELS["jackal"]:
            # The challenge's footprint is the Jackal's; another robot keeps its own.
            config = dataclasses.replace(config, footprint=None)
        # Stopping short of a goal tolerance tighter than the planner's would never arrive.
        tolerance = min(config.xy_goal_tolerance, scenario.goal.tolerance)
        config = dataclasses.replace(config, xy_goal_tolerance=tolerance)
        try:
            config = _options(config, dict(options))
        except (TypeError, ValueError) as err:
            raise NavigatorError(f"{'dwa-fast' if fast else 'dwa'}: {err}") from err
        return DWANavigator(scenario, config)

    return make


def _no_options(name: str, options: Mapping[str, Any]) -> None:
    if options:
        raise NavigatorError(f"{name}: takes no options, got {', '.join(sorted(options))}")


#: The navigators that take a planning method after the colon.
NAVIGATOR_KINDS: dict[str, Callable[[str], Factory]] = {ORACLE: _oracle, "replan": _replan}
_PLAIN: dict[str, Factory] = {"dwa": _dwa(False), "dwa-fast": _dwa(True)}


@functools.cache
def _plugins() -> dict[str, tuple[importlib.metadata.EntryPoint, ...]]:
    found: dict[str, list[importlib.metadata.EntryPoint]] = {}
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(entry.name, []).append(entry)
    return {name: tuple(entries) for name, entries in found.items()}


def navigator_names() -> tuple[str, ...]:
    """Every navigator name: the built-in kinds (``oracle:<method>``, ``replan:<method>``),
    ``dwa``, ``dwa-fast``, then the plugins' sorted. Nothing is loaded."""
    kinds = tuple(f"{kind}:<method>" for kind in NAVIGATOR_KINDS)
    plugins = sorted(set(_plugins()) - set(_PLAIN))
    return (*kinds, *_PLAIN, *plugins)


def _origin(entry: importlib.metadata.EntryPoint) -> str:
    dist = entry.dist
    source = f" from {dist.name} {dist.version}" if dist is not None else ""
    return f"plugin {entry.name} = {entry.value}{source}"


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


@functools.cache
def navigator_info(name: str) -> NavigatorInfo:
    """The navigator called `name`; a plugin is loaded on first use.

    Raises
    ------
    NavigatorError
        If no navigator has that name (the message lists them), or its method is unknown.
    NavigatorPluginError
        If its entry point cannot be loaded, is registered twice or is not callable.
    """
    if not isinstance(name, str):
        raise NavigatorError(f"navigator: expected a name, got {name!r}")
    kind, colon, method = name.partition(":")
    if colon and kind in NAVIGATOR_KINDS:
        if method not in planner.methods():
            raise NavigatorError(
                f"navigator {name!r}: unknown method {method!r}; choose one of "
                f"{', '.join(planner.methods())}"
            )
        return NavigatorInfo(name, "built-in", NAVIGATOR_KINDS[kind](method), method,
                             senses=kind != ORACLE)  # fmt: skip
    if name in _PLAIN:
        return NavigatorInfo(name, "built-in", _PLAIN[name])
    entries = _plugins().get(name)
    if not entries:
        raise NavigatorError(
            f"unknown navigator {name!r}; choose one of {', '.join(navigator_names())}"
        )
    if len(entries) > 1:
        both = "; ".join(_origin(e) for e in entries)
        raise NavigatorPluginError(f"navigator {name!r} is registered twice: {both}")
    entry = entries[0]
    origin = _origin(entry)
    try:
        target = entry.load()
    except Exception as err:
        raise NavigatorPluginError(
            f"navigator {name!r} ({origin}) cannot be loaded: {_one_line(err)}"
        ) from err
    if not callable(target):
        raise NavigatorPluginError(
            f"navigator {name!r} ({origin}) is a {type(target).__name__}, not a factory "
            "f(scenario, **options) -> Navigator"
        )
    return NavigatorInfo(name, origin, target)


def with_lidar(scenario: Scenario) -> Scenario:
    """`scenario` itself if it declares a lidar, else the same scenario with the lidar of
    the defaults (``[sensor.lidar]`` with no keys: the UST-10 of BARN's Jackal)."""
    if scenario.lidar is not None:
        return scenario
    import dataclasses

    from sim.core.scenario import FIELDS, LidarSpec

    defaults = {f.key: f.default_value for f in FIELDS if f.section == "lidar"}
    return dataclasses.replace(scenario, lidar=LidarSpec(**defaults))


def make_navigator(name: str, scenario: Scenario, **options: Any) -> Navigator:
    """The navigator `name` for `scenario`, built with `options`.

    Raises
    ------
    NavigatorError
        On an unknown name or refused options.
    NavigatorPluginError
        If a plugin's factory raises or returns something without ``period`` and
        ``command``; the message names the plugin.
    """
    info = navigator_info(name)
    if info.origin == "built-in":
        return info.factory(scenario, **options)
    try:
        navigator = info.factory(scenario, **options)
    except BadInputError:
        raise
    except Exception as err:
        raise NavigatorPluginError(
            f"navigator {name!r} ({info.origin}) raised {_one_line(err)}"
        ) from err
    if not isinstance(navigator, Navigator):
        raise NavigatorPluginError(
            f"navigator {name!r} ({info.origin}) returned a {type(navigator).__name__}, "
            "not a navigator (an object with period and command(observation))"
        )
    return navigator
