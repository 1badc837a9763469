"""The table of planning methods: the built-ins, the bundled OMPL adapters and the plugins of
the entry-point group ``diffbot_testbed.planners``, each found by name and loaded once.

A plugin is an entry point whose object is either a callable
``f(problem, **options) -> Trajectory | None`` or a `Method`, which may add an options
dataclass, a search tree and a declaration that its paths have corners.
"""

from __future__ import annotations

import functools
import importlib.metadata
import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import MISSING, Field, dataclass, fields, is_dataclass
from enum import StrEnum
from typing import Any

import networkx as nx

from planner import exact, shortest_distance, tangent_graph
from planner.budget import TimeLimitReached
from planner.errors import PlannerError, UnknownMethodError
from planner.fillet import fillet_corners
from planner.problem import Problem, SearchTree
from planner.trajectory import Trajectory

__all__ = [
    "CORNER_MODES",
    "ENTRY_POINT_GROUP",
    "REQUIRED",
    "Method",
    "MethodInfo",
    "PluginError",
    "bind_options",
    "builtin_option_names",
    "method_info",
    "method_names",
    "solve",
    "trivial_tree",
]

#: The entry-point group in which installed distributions register planning methods.
ENTRY_POINT_GROUP = "diffbot_testbed.planners"


class Corners(StrEnum):
    """How a method's paths are driven: ``none`` (G1, lines and arcs meeting tangentially)
    or ``stop-and-turn`` (polylines whose corners the robot drives as stop, turn in place,
    go)."""

    NONE = "none"
    STOP_AND_TURN = "stop-and-turn"


#: The values of `Corners`, as a method declares them.
CORNER_MODES: tuple[str, ...] = tuple(Corners)

#: The option every ``stop-and-turn`` method takes: round each corner off with the largest
#: clear arc (`planner.fillet.fillet_corners`) before the plan is returned.
FILLET_OPTION = "fillet"
FILLET_DOC = "Round each corner off with the largest arc that keeps clear of the obstacles."


class PluginError(PlannerError):
    """A method that cannot be loaded, refuses its options, raises, or returns a wrong type."""


class _Required:
    __slots__ = ()

    def __repr__(self) -> str:
        return "required"


#: The default of an option without one.
REQUIRED: Any = _Required()


@dataclass(frozen=True, slots=True)
class Method:
    """A planning method with more than the bare callable.

    Attributes
    ----------
    solve : callable
        With `options` a dataclass, ``solve(problem, options_instance)``; without,
        ``solve(problem, **options)``. Returns a `Trajectory`, None (no path), or a pair
        ``(trajectory or None, SearchTree)``.
    options : type, optional
        A dataclass of the method's options with their defaults; its ``__post_init__`` may
        refuse values. Without it, the options are the keyword parameters of `solve`.
    corners : str
        One of `CORNER_MODES`: ``stop-and-turn`` declares that the path may have corners,
        which the robot then drives as stop, turn in place, go (or which the ``fillet``
        option rounds off).
    description : str
        One line for ``testbed methods``; default the first line of the docstring of `solve`.
    """

    solve: Callable[..., Any]
    options: type | None = None
    corners: str = "none"
    description: str = ""

    def __post_init__(self) -> None:
        if not callable(self.solve):
            raise PlannerError(f"expected a callable, got {self.solve!r}", "solve")
        if self.options is not None and not (
            isinstance(self.options, type) and is_dataclass(self.options)
        ):
            raise PlannerError(f"expected a dataclass type, got {self.options!r}", "options")
        if self.corners not in CORNER_MODES:
            raise PlannerError(
                f"must be one of {', '.join(CORNER_MODES)}, got {self.corners!r}", "corners"
            )


@dataclass(frozen=True, slots=True)
class MethodInfo:
    """A method found by name, with where it came from.

    Attributes
    ----------
    name : str
        The name ``--method`` and ``planner.method`` take.
    origin : str
        ``built-in``, ``bundled, needs ...`` or ``plugin NAME = VALUE from DIST VERSION``.
    method : Method
        The method, a bare callable wrapped into one.
    """

    name: str
    origin: str
    method: Method

    @property
    def builtin(self) -> bool:
        return self.origin == "built-in"

    @property
    def corners(self) -> str:
        return self.method.corners

    @property
    def options(self) -> dict[str, Any]:
        """Every option with its default (`REQUIRED` when it has none)."""
        own = _declared_options(self.method)
        if self.corners == Corners.STOP_AND_TURN:
            own.setdefault(FILLET_OPTION, False)
        return own

    @property
    def accepts_any_option(self) -> bool:
        """True for a bare callable with ``**options``: it is passed every option given."""
        if self.method.options is not None:
            return False
        parameters = inspect.signature(self.method.solve).parameters.values()
        return any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters)

    @property
    def description(self) -> str:
        text = self.method.description or inspect.getdoc(self.method.solve) or ""
        return text.strip().splitlines()[0] if text.strip() else ""


def _declared_options(method: Method) -> dict[str, Any]:
    if method.options is not None:
        return {
            f.name: _field_default(f)
            for f in fields(method.options)
            if f.init
        }  # fmt: skip
    parameters = list(inspect.signature(method.solve).parameters.values())[1:]
    keyword = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return {
        p.name: REQUIRED if p.default is inspect.Parameter.empty else p.default
        for p in parameters
        if p.kind in keyword
    }


def _field_default(f: Field) -> Any:
    """The default of an options field; `REQUIRED` if it has none."""
    if f.default is not MISSING:
        return f.default
    if f.default_factory is not MISSING:
        return f.default_factory()
    return REQUIRED


def _builtin(module) -> Method:
    summary = (inspect.getdoc(module) or "").splitlines()[0]
    return Method(module.solve, module.Options, description=summary)


_BUILTINS: dict[str, Method] = {
    "tangent-graph": _builtin(tangent_graph),
    "shortest-distance": _builtin(shortest_distance),
    "exact": _builtin(exact),
}

# OMPL's planners are loaded like plugins, from this package; `ompl` itself is imported only
# when one of them plans.
_OMPL_PLANNERS = ("RRTstar", "InformedRRTstar", "BITstar", "PRMstar", "RRTConnect")
_BUNDLED: dict[str, importlib.metadata.EntryPoint] = {
    f"ompl:{name}": importlib.metadata.EntryPoint(
        f"ompl:{name}", f"planner.ompl_methods:{name.upper()}", ENTRY_POINT_GROUP
    )
    for name in _OMPL_PLANNERS
}
_BUNDLED_ORIGIN = "bundled, needs the [ompl] extra"


def builtin_option_names() -> frozenset[str]:
    """The options some built-in method takes: every method accepts and ignores these."""
    return frozenset(name for m in _BUILTINS.values() for name in _declared_options(m))


@functools.cache
def _plugins() -> dict[str, tuple[importlib.metadata.EntryPoint, ...]]:
    found: dict[str, list[importlib.metadata.EntryPoint]] = {}
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(entry.name, []).append(entry)
    return {name: tuple(entries) for name, entries in found.items()}


def method_names() -> tuple[str, ...]:
    """Every method name: the built-ins in the paper's order, then OMPL's, then the plugins'
    sorted. Nothing is loaded."""
    plugins = sorted(set(_plugins()) - set(_BUILTINS) - set(_BUNDLED))
    return (*_BUILTINS, *_BUNDLED, *plugins)


def _plugin_origin(entry: importlib.metadata.EntryPoint) -> str:
    dist = entry.dist
    source = f" from {dist.name} {dist.version}" if dist is not None else ""
    return f"plugin {entry.name} = {entry.value}{source}"


@functools.cache
def method_info(name: str) -> MethodInfo:
    """The method called `name`, loaded on first use.

    Raises
    ------
    UnknownMethodError
        If no method has that name.
    PluginError
        If its entry point cannot be loaded, names two objects, or is not a callable or a
        `Method`; the message names the method and the entry point.
    """
    if not isinstance(name, str):
        raise UnknownMethodError(f"expected a method name, got {name!r}", "method")
    if name in _BUILTINS:
        return MethodInfo(name, "built-in", _BUILTINS[name])
    if name in _BUNDLED:
        return _load(_BUNDLED[name], _BUNDLED_ORIGIN)
    entries = _plugins().get(name)
    if not entries:
        raise UnknownMethodError(
            f"unknown method {name!r}; choose one of {', '.join(method_names())}", "method"
        )
    if len(entries) > 1:
        both = "; ".join(_plugin_origin(e) for e in entries)
        raise PluginError(f"method {name!r} is registered twice: {both}")
    return _load(entries[0], _plugin_origin(entries[0]))


def _load(entry: importlib.metadata.EntryPoint, origin: str) -> MethodInfo:
    try:
        target = entry.load()
    except Exception as err:
        raise PluginError(
            f"method {entry.name!r} ({origin}) cannot be loaded: {_one_line(err)}"
        ) from err
    if isinstance(target, Method):
        return MethodInfo(entry.name, origin, target)
    if callable(target):
        return MethodInfo(entry.name, origin, Method(target))
    raise PluginError(
        f"method {entry.name!r} ({origin}) is a {type(target).__name__}, not a callable "
        "f(problem, **options) or a planner.Method"
    )


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def bind_options(info: MethodInfo, options: Mapping[str, Any]) -> tuple[Any, dict[str, Any]]:
    """Check `options` for `info`'s method; returns what its solve takes and the options used.

    An option the method does not take is ignored if some built-in method takes it (so one
    scenario can be planned with every method), and refused otherwise. For a method with
    an options dataclass the first value is its instance; for a bare callable, the keyword
    arguments.

    Raises
    ------
    PlannerError
        On an unknown option (naming the method) or a value the method refuses.
    """
    declared = info.options
    shared = builtin_option_names()
    if info.builtin:
        unknown = sorted(set(options) - shared)
        if unknown:
            raise PlannerError(f"unknown option {unknown[0]!r}; known: {', '.join(sorted(shared))}")
    elif not info.accepts_any_option:
        unknown = sorted(set(options) - set(declared) - shared)
        if unknown:
            raise PluginError(
                f"method {info.name!r} takes no option {unknown[0]!r}; its options: "
                f"{', '.join(declared) or 'none'}"
            )
    chosen = {
        k: v
        for k, v in options.items()
        if k in declared or (info.accepts_any_option and k not in shared)
    }
    corners = info.corners == Corners.STOP_AND_TURN
    fillet = chosen.pop(FILLET_OPTION, False) if corners else False
    if not isinstance(fillet, bool):
        raise PluginError(
            f"expected true or false, got {fillet!r} (method {info.name!r})", "fillet"
        )
    missing = [k for k, v in declared.items() if v is REQUIRED and k not in chosen]
    if missing:
        raise PluginError(f"method {info.name!r} needs the option {missing[0]!r}")
    options_type = info.method.options
    if options_type is None:
        bound: Any = {k: v for k, v in declared.items() if k != FILLET_OPTION} | chosen
        used = dict(bound)
    else:
        try:
            bound = options_type(**chosen)
        except PlannerError as err:
            if info.builtin:
                raise
            raise PluginError(f"{err.reason} (method {info.name!r})", err.field) from err
        except (TypeError, ValueError) as err:
            raise PluginError(f"method {info.name!r}: {_one_line(err)}") from err
        used = {f.name: getattr(bound, f.name) for f in fields(options_type)}
    if corners:
        used[FILLET_OPTION] = fillet
    return bound, used


def trivial_tree(
    problem: Problem, trajectory: Trajectory | None, cut: str | None = None
) -> SearchTree:
    """The search tree of a method that gives only its path: the path's joints in a chain
    (a single start node when there is no path, as when the search was `cut` before it
    began)."""
    graph = nx.DiGraph()
    graph.add_node(0, pos=problem.start)
    if trajectory is None:
        return SearchTree(graph, paths=0, cut=cut)
    for index, segment in enumerate(trajectory.segments, start=1):
        graph.add_node(index, pos=segment.end)
        graph.add_edge(index - 1, index, length=segment.length, segments=(segment,))
    return SearchTree(graph, paths=1)


def solve(
    info: MethodInfo, problem: Problem, bound: Any, used: Mapping[str, Any]
) -> tuple[Trajectory | None, SearchTree]:
    """Run `info`'s method on `problem` with options `bound` (from `bind_options`).

    A plugin that raises, or returns anything but a trajectory, None or a
    ``(trajectory or None, SearchTree)`` pair, is a `PluginError` naming it; a built-in
    that raises keeps its traceback (that is a bug here). A method whose time limit runs
    out before its search begins (`TimeLimitReached`) has no path and says why. A
    ``stop-and-turn`` method's corners are filleted when ``used["fillet"]`` is true.
    """
    method = info.method
    try:
        if method.options is None:
            result = method.solve(problem, **bound)
        else:
            result = method.solve(problem, bound)
    except TimeLimitReached as reached:
        return None, trivial_tree(problem, None, cut=str(reached))
    except PlannerError:
        raise
    except Exception as err:
        if info.builtin:
            raise
        raise PluginError(f"method {info.name!r} raised {_one_line(err)}") from err
    trajectory, tree = _normalise(info, problem, result)
    if trajectory is not None and used.get(FILLET_OPTION):
        trajectory = fillet_corners(problem.inflated_obstacles, trajectory)
    return trajectory, tree


def _normalise(info: MethodInfo, problem: Problem, result: Any):
    tree = None
    if isinstance(result, tuple) and len(result) == 2 and isinstance(result[1], SearchTree):
        result, tree = result
    if result is not None and not isinstance(result, Trajectory):
        raise PluginError(
            f"method {info.name!r} returned a {type(result).__name__}; expected a "
            "planner.Trajectory, None for no path, or a (trajectory, SearchTree) pair"
        )
    if result is not None and not (result.segments and math.isfinite(result.length)):
        raise PluginError(f"method {info.name!r} returned an empty trajectory; return None")
    return result, tree if tree is not None else trivial_tree(problem, result)
