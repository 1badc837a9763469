"""Scenario files (TOML): one schema table drives their validation, the README table and
``testbed schema``.

A scenario is a disk robot and its goal, the planner's settings, circular obstacles and the
simulation's settings, all in SI units (metres, seconds, radians).
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import importlib.util
import json
import math
import os
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, NamedTuple

import planner
from planner.dda import DEFAULT_RESOLUTION
from planner.registry import REQUIRED  # the default of a key that must be given
from sim.core.fields import FieldError, is_number
from sim.core.status import RunStatus
from sim.errors import InputFileError

__all__ = [
    "FIELDS",
    "SECTIONS",
    "CompareSpec",
    "Field",
    "FieldSpec",
    "GoalSpec",
    "MetricSpec",
    "ObstacleSpec",
    "PlannerSpec",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "Section",
    "SimSpec",
    "builtin_scenarios",
    "json_schema",
    "load_scenario",
    "parse_scenario",
    "robots_markdown",
    "scenario_toml",
    "schema_markdown",
]

Point = tuple[float, float]


class ScenarioError(InputFileError):
    """A scenario file that cannot be used (see `InputFileError`)."""


# --- the value types a scenario is made of -----------------------------------------------


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """The robot: start pose [m, rad], cruise speed [m/s], acceleration limit [m/s²], the
    bundled model, its URDF (the model's unless given), an optional footprint radius [m]
    that overrides the URDF's, and the clearance [m] within which it slows (0: never)."""

    start: Point
    heading: float
    speed: float
    accel: float
    model: str
    urdf: Path | None
    radius: float | None
    regulate: float = 0.0

    def __post_init__(self) -> None:
        if self.urdf is None:
            object.__setattr__(self, "urdf", _robot_module("robot.model").ROBOT_MODELS[self.model])


@dataclass(frozen=True, slots=True)
class GoalSpec:
    """The goal `position` [m], the distance [m] within which the robot may arrive, and the
    speed [m/s] and yaw rate [rad/s] it must stay below for `settle_time` [s] to have."""

    position: Point
    tolerance: float
    settle_speed: float = 0.01
    settle_yaw_rate: float = 0.05
    settle_time: float = 0.1


@dataclass(frozen=True, slots=True)
class PlannerSpec:
    """Planning method, clearance [m], turning radius [m] and DDA step [m], and the options
    of `method` that are not keys of the schema (a plugin's, such as OMPL's ``time_limit``),
    as ``(name, value)`` pairs."""

    method: str
    clearance: float
    turn_radius: float
    resolution: float
    method_options: tuple[tuple[str, Any], ...] = ()

    @property
    def options(self) -> dict[str, Any]:
        """Keyword options for `planner.plan` with `method`."""
        return {"turn_radius": self.turn_radius, **dict(self.method_options)}

    def options_for(self, method: str) -> dict[str, Any]:
        """Keyword options for `planner.plan` with `method`, which may not be this table's:
        ``turn_radius`` (every method ignores it but the one that turns), and those of
        `method_options` that `method` takes too."""
        if method == self.method:
            return self.options
        takes = planner.method_options(method) if self.method_options else {}
        shared = {k: v for k, v in self.method_options if k in takes}
        return {"turn_radius": self.turn_radius, **shared}


@dataclass(frozen=True, slots=True)
class ObstacleSpec:
    """A fixed cylinder: `center` [m], `radius` [m] and `height` [m]."""

    center: Point
    radius: float
    height: float


@dataclass(frozen=True, slots=True)
class SimSpec:
    """Physics time step [s] and the simulated time [s] after which a run times out."""

    timestep: float
    max_time: float


@dataclass(frozen=True, slots=True)
class FieldSpec:
    """The field's walls: `bounds` (xmin, ymin, xmax, ymax) [m] of the rectangle the robot
    stays inside, or None for an open field."""

    bounds: tuple[float, float, float, float] | None


@dataclass(frozen=True, slots=True)
class MetricSpec:
    """The BARN challenge's navigation metric: a reference path's length [m], the speed [m/s]
    that makes it the optimal time, and the factor that caps the time it is scored against.

    Examples
    --------
    >>> metric = MetricSpec(reference_length=10.0, reference_speed=2.0, clip_factor=8.0)
    >>> metric.optimal_time, metric.score(None), metric.score(5.0), metric.score(80.0)
    (5.0, 0.0, 0.5, 0.125)
    """

    reference_length: float
    reference_speed: float
    clip_factor: float

    @property
    def optimal_time(self) -> float:
        """``t_opt`` [s]: the reference length over the reference speed."""
        return self.reference_length / self.reference_speed

    def score(self, arrival_time: float | None) -> float:
        """``success · t_opt / clip(t, 2 t_opt, clip_factor · t_opt)``; 0 without arrival.

        Parameters
        ----------
        arrival_time : float or None
            Arrival time [s] of a run that arrived; None for any other run.
        """
        if arrival_time is None:
            return 0.0
        optimal = self.optimal_time
        return optimal / min(max(arrival_time, 2 * optimal), self.clip_factor * optimal)


@dataclass(frozen=True, slots=True)
class CompareSpec:
    """Target positions [m] and methods for the comparison of planners (the paper's Fig. 8)."""

    targets: tuple[Point, ...]
    methods: tuple[str, ...]


# --- the schema table ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Derived:
    """A default computed at load time from the scenario's path; `text` documents it."""

    text: str
    compute: Callable[[str], Any]


#: The bundled robots, by `robot.model` name.
ROBOT_MODEL_NAMES: tuple[str, ...] = ("diffbot", "turtlebot3_burger", "jackal")


@dataclass(frozen=True, slots=True)
class Field:
    """One key of a scenario file.

    Attributes
    ----------
    section : str
        Its table, such as ``"robot"``; ``""`` for a top-level key.
    key : str
        Its name inside the table.
    kind : str
        One of ``number``, ``point``, ``points``, ``bounds``, ``string``, ``path``,
        ``method``, ``methods``.
    default : object
        Its value when absent: a literal, `REQUIRED`, or a default derived at load time.
        A `Fraction` is documented as one (``1/240``) and read as a float.
    unit : str
        SI unit of the value, ``""`` when it has none.
    bound : str
        Bounds of a number: ``"> 0"``, ``">= 0"``, or clauses joined by ``" and "`` such as
        ``">= 0.0001 and <= 0.1"``; ``""`` for none.
    doc : str
        One line saying what the key is.
    """

    section: str
    key: str
    kind: str
    default: Any
    unit: str = ""
    bound: str = ""
    doc: str = ""

    @property
    def name(self) -> str:
        """Dotted name as in error messages, ``obstacles[].radius`` for an array's keys."""
        if not self.section:
            return self.key
        brackets = "[]" if _SECTION_BY_NAME[self.section].array else ""
        return f"{self.section}{brackets}.{self.key}"

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def range_text(self) -> str:
        """The allowed values in words: ``> 0``, ``>= 0`` or the valid choices."""
        if self.bound:
            return self.bound
        if self.kind in ("method", "methods"):
            builtin = ", ".join(f"`{m}`" for m in planner.METHODS)
            return f"one of {builtin}, or a name `testbed methods` lists"
        if self.kind == "model":
            return "one of " + ", ".join(f"`{m}`" for m in ROBOT_MODEL_NAMES)
        return ""

    @property
    def default_text(self) -> str:
        if self.required:
            return "required"
        if isinstance(self.default, _Derived):
            return self.default.text
        return f"`{_show(self.default)}`"

    @property
    def default_value(self) -> Any:
        """The literal default as parsing fills it in (a `Fraction` becomes a float)."""
        return float(self.default) if isinstance(self.default, Fraction) else self.default


@dataclass(frozen=True, slots=True)
class Section:
    """A table of the scenario file and the value type its keys build.

    `array` marks an array of tables (``[[obstacles]]``); an `optional` section may be
    absent, and is then None, even though it has required keys.
    """

    name: str
    spec: type
    array: bool = False
    optional: bool = False
    doc: str = ""


SECTIONS: tuple[Section, ...] = (
    Section("robot", RobotSpec, doc="The robot and its start pose."),
    Section("goal", GoalSpec, doc="Where the robot must arrive."),
    Section("planner", PlannerSpec, doc="How the path is planned."),
    Section("obstacles", ObstacleSpec, array=True, doc="Fixed cylinders, one table each."),
    Section("sim", SimSpec, doc="The physics simulation."),
    Section("field", FieldSpec, doc="The field's walls."),
    Section("metric", MetricSpec, optional=True, doc="The BARN navigation metric of each run."),
    Section("compare", CompareSpec, optional=True, doc="Planners compared over targets (Fig. 8)."),
)
_SECTION_BY_NAME = {section.name: section for section in SECTIONS}

_TURN_RADIUS = planner.method_options("shortest-distance")["turn_radius"]

#: Every key of a scenario file: the one table validation, the README and the schema use.
FIELDS: tuple[Field, ...] = (
    # section, key, kind, default, unit, bound, doc
    Field("", "name", "string", _Derived("file stem", lambda source: Path(source).stem),
          "", "", "Scenario name, used in reports."),
    Field("robot", "start", "point", REQUIRED, "m", "", "Start position [x, y]."),
    Field("robot", "heading", "number", 0.0, "rad", "",
          "Start heading, counter-clockwise from +x."),
    Field("robot", "speed", "number", 0.5, "m/s", "> 0", "Cruise speed."),
    Field("robot", "accel", "number", 1.0, "m/s²", "> 0", "Acceleration limit."),
    Field("robot", "model", "model", "diffbot", "", "", "Bundled robot: its URDF, unless "
          "`robot.urdf` is given (`testbed schema` lists each one's limits)."),
    Field("robot", "urdf", "path", _Derived("the model's URDF", lambda source: None),
          "", "", "Robot description, relative to the scenario file."),
    Field("robot", "radius", "number", _Derived("URDF footprint", lambda source: None),
          "m", "> 0", "Footprint radius the planner plans for, overriding the URDF's; "
          "contacts and clearance in the simulation still come from the URDF's body."),
    Field("robot", "regulate", "number", 0.0, "m", ">= 0", "Within this clearance of an "
          "obstacle the speed scales down with the clearance, as nav2's Regulated Pure "
          "Pursuit does (never below 0.25 m/s); 0 turns it off."),
    Field("goal", "position", "point", REQUIRED, "m", "", "Goal position [x, y]."),
    Field("goal", "tolerance", "number", 0.05, "m", "> 0",
          "Distance to the goal within which the robot may arrive."),
    Field("goal", "settle_speed", "number", 0.01, "m/s", "> 0",
          "Speed the robot must stay below, within the tolerance, to have arrived."),
    Field("goal", "settle_yaw_rate", "number", 0.05, "rad/s", "> 0",
          "Yaw rate the robot must stay below, within the tolerance, to have arrived."),
    Field("goal", "settle_time", "number", 0.1, "s", ">= 0",
          "How long it must stay settled; the arrival time is the start of that hold."),
    Field("planner", "method", "method", "exact", "", "", "Planning method."),
    Field("planner", "clearance", "number", 0.02, "m", ">= 0",
          "Margin kept beyond the robot radius: obstacles grow by radius + clearance. At 0 "
          "the path is tangent to the robot's footprint and the physics reports contacts."),
    Field("planner", "turn_radius", "number", _TURN_RADIUS, "m", "> 0",
          "Turning radius of `shortest-distance`'s avoidance arcs."),
    Field("planner", "resolution", "number", DEFAULT_RESOLUTION, "m", ">= 0.0005 and <= 0.05",
          "DDA step of the controller's reference."),
    Field("obstacles", "center", "point", REQUIRED, "m", "", "Cylinder axis position [x, y]."),
    Field("obstacles", "radius", "number", REQUIRED, "m", "> 0", "Cylinder radius."),
    Field("obstacles", "height", "number", 0.3, "m", "> 0", "Cylinder height."),
    Field("sim", "timestep", "number", Fraction(1, 240), "s", "> 0 and <= 0.02",
          "Fixed physics time step; longer steps make the contact physics unstable."),
    Field("sim", "max_time", "number", 60.0, "s", "> 0",
          "Simulated time after which a run times out."),
    Field("field", "bounds", "bounds", _Derived("none (open field)", lambda source: None),
          "m", "", "Walls around the field, [xmin, ymin, xmax, ymax]: every method keeps "
          "the inflated robot inside and the simulation builds the four walls."),
    Field("metric", "reference_length", "number", REQUIRED, "m", "> 0",
          "Length of a reference path from start to goal (BARN's path file)."),
    Field("metric", "reference_speed", "number", 2.0, "m/s", "> 0",
          "Speed that turns the reference length into the optimal time t_opt."),
    Field("metric", "clip_factor", "number", 8.0, "1", ">= 2",
          "Arrival times are scored against t_opt/clip(t, 2 t_opt, clip_factor t_opt); "
          "older BARN scripts use 4."),
    Field("compare", "targets", "points", REQUIRED, "m", "",
          "Goal positions to compare the methods at."),
    Field("compare", "methods", "methods", _Derived("all", lambda source: planner.METHODS),
          "", "", "Methods to compare."),
)  # fmt: skip


def _fields_of(section: str) -> tuple[Field, ...]:
    return tuple(f for f in FIELDS if f.section == section)


# --- validation of one value by its kind -----------------------------------------------------


def _show(value: Any) -> str:
    """A value as it would be written in TOML, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Fraction):
        return f"{value.numerator}/{value.denominator}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "a table"
    return str(value)


def _finite_number(value: Any, where: str) -> float:
    if not is_number(value):
        raise FieldError(where, f"must be a number, got {_show(value)}")
    try:
        number = float(value)
    except OverflowError:  # TOML integers have no size limit in tomllib
        number = math.inf
    if not math.isfinite(number):
        raise FieldError(where, f"must be finite, got {_show(value)}")
    return number


def _bound_clauses(field: Field) -> list[tuple[str, float]]:
    """The (operator, limit) clauses of `field.bound`."""
    clauses = field.bound.split(" and ") if field.bound else []
    return [(operator, float(limit)) for operator, limit in map(str.split, clauses)]


def _check_number(field: Field, value: Any, where: str, base: Path) -> float:
    number = _finite_number(value, where)
    for operator, limit in _bound_clauses(field):
        if not _BOUND_OPERATORS[operator][0](number, limit):
            raise FieldError(where, f"must be {field.bound}, got {_show(value)}")
    return number


def _as_point(value: Any, where: str) -> Point:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise FieldError(where, f"must be a point [x, y] of 2 numbers, got {_show(value)}")
    x, y = (_finite_number(item, f"{where}[{index}]") for index, item in enumerate(value))
    return (x, y)


def _check_point(field: Field, value: Any, where: str, base: Path) -> Point:
    return _as_point(value, where)


def _non_empty_list(value: Any, where: str, what: str) -> list:
    if not isinstance(value, list) or not value:
        raise FieldError(where, f"must be a non-empty list of {what}, got {_show(value)}")
    return value


def _check_points(field: Field, value: Any, where: str, base: Path) -> tuple[Point, ...]:
    items = _non_empty_list(value, where, "points [x, y]")
    return tuple(_as_point(item, f"{where}[{index}]") for index, item in enumerate(items))


def _check_bounds(
    field: Field, value: Any, where: str, base: Path
) -> tuple[float, float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 4:
        raise FieldError(where, f"must be [xmin, ymin, xmax, ymax], 4 numbers, got {_show(value)}")
    xmin, ymin, xmax, ymax = (_finite_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    if not (xmin < xmax and ymin < ymax):
        raise FieldError(where, f"must have xmin < xmax and ymin < ymax, got {_show(value)}")
    return (xmin, ymin, xmax, ymax)


def _check_string(field: Field, value: Any, where: str, base: Path) -> str:
    if not isinstance(value, str) or not value.strip():
        raise FieldError(where, f"must be a non-empty string, got {_show(value)}")
    return value


def _check_path(field: Field, value: Any, where: str, base: Path) -> Path:
    path = base / _check_string(field, value, where, base)
    if not path.is_file():
        raise FieldError(where, f"file not found: {_show(value)}")
    return path


def _as_method(value: Any, where: str) -> str:
    names = planner.methods()
    if isinstance(value, str) and value in names:
        return value
    choices = ", ".join(_show(m) for m in planner.METHODS)
    close = difflib.get_close_matches(value, names, n=1) if isinstance(value, str) else []
    hint = f" (did you mean {_show(close[0])}?)" if close else ""
    raise FieldError(
        where,
        f"unknown method {_show(value)}{hint}; choose one of {choices} or a method "
        "'testbed methods' lists",
    )


def _check_method(field: Field, value: Any, where: str, base: Path) -> str:
    return _as_method(value, where)


def _check_model(field: Field, value: Any, where: str, base: Path) -> str:
    if isinstance(value, str) and value in ROBOT_MODEL_NAMES:
        return value
    choices = ", ".join(_show(m) for m in ROBOT_MODEL_NAMES)
    raise FieldError(where, f"unknown robot model {_show(value)}; choose one of {choices}")


def _check_methods(field: Field, value: Any, where: str, base: Path) -> tuple[str, ...]:
    items = _non_empty_list(value, where, "method names")
    methods = tuple(_as_method(item, f"{where}[{index}]") for index, item in enumerate(items))
    for index, method in enumerate(methods):
        if method in methods[:index]:
            raise FieldError(f"{where}[{index}]", f"{_show(method)} is listed twice")
    return methods


_Check = Callable[[Field, Any, str, Path], Any]


# bound operator -> (test, JSON Schema keyword)
_BOUND_OPERATORS: dict[str, tuple[Callable[[float, float], bool], str]] = {
    ">": (lambda value, limit: value > limit, "exclusiveMinimum"),
    ">=": (lambda value, limit: value >= limit, "minimum"),
    "<": (lambda value, limit: value < limit, "exclusiveMaximum"),
    "<=": (lambda value, limit: value <= limit, "maximum"),
}

_JSON_POINT: dict[str, Any] = {
    "type": "array",
    "items": {"type": "number"},
    "minItems": 2,
    "maxItems": 2,
}


# Plugins add methods, so the schema names the built-ins as examples rather than as an enum.
_JSON_METHOD: dict[str, Any] = {
    "type": "string",
    "minLength": 1,
    "examples": list(planner.METHODS),
}


def _json_number(field: Field) -> dict[str, Any]:
    schema: dict[str, Any] = {"type": "number"}
    for operator, limit in _bound_clauses(field):
        schema[_BOUND_OPERATORS[operator][1]] = limit
    return schema


class _Kind(NamedTuple):
    label: str  # the type as the README and `testbed schema` name it
    check: _Check  # validates and converts a value read from TOML
    json: Callable[[Field], dict[str, Any]]  # the value's JSON Schema


_KINDS: dict[str, _Kind] = {
    "number": _Kind("number", _check_number, _json_number),
    "point": _Kind("[x, y]", _check_point, lambda f: _JSON_POINT),
    "points": _Kind("list of [x, y]", _check_points,
                    lambda f: {"type": "array", "items": _JSON_POINT, "minItems": 1}),
    "bounds": _Kind("[xmin, ymin, xmax, ymax]", _check_bounds, lambda f: {
        "type": "array", "items": {"type": "number"}, "minItems": 4, "maxItems": 4}),
    "string": _Kind("string", _check_string, lambda f: {"type": "string", "minLength": 1}),
    "path": _Kind("path", _check_path, lambda f: {"type": "string", "minLength": 1}),
    "method": _Kind("string", _check_method, lambda f: _JSON_METHOD),
    "model": _Kind("string", _check_model, lambda f: {"enum": list(ROBOT_MODEL_NAMES)}),
    "methods": _Kind("list of strings", _check_methods, lambda f: {
        "type": "array", "items": _JSON_METHOD, "minItems": 1, "uniqueItems": True}),
}  # fmt: skip

# --- parsing a whole file ----------------------------------------------------------------------


def _refuse_unknown_keys(table: Mapping[str, Any], known: list[str], prefix: str) -> None:
    for key in table:
        if key in known:
            continue
        where = f"{prefix}{key}"
        close = difflib.get_close_matches(key, known, n=1)
        if close:
            raise FieldError(where, f"unknown key (did you mean {_show(close[0])}?)")
        raise FieldError(where, f"unknown key; known keys: {', '.join(known)}")


def _read_fields(
    table: Mapping[str, Any],
    section: str,
    prefix: str,
    source: str,
    base: Path,
    extra: tuple[str, ...] = (),
) -> dict[str, Any]:
    """Check the keys of one table against the schema (and the `extra` keys it may also
    hold, which are left to the caller); returns the values with defaults."""
    fields = _fields_of(section)
    known = [f.key for f in fields]
    if not section:
        known += [s.name for s in SECTIONS]
    _refuse_unknown_keys(table, known + list(extra), prefix)
    values = {}
    for field in fields:
        where = f"{prefix}{field.key}"
        if field.key in table:
            check = _KINDS[field.kind].check
            values[field.key] = check(field, table[field.key], where, base)
        elif field.required:
            raise FieldError(where, "missing required key")
        elif isinstance(field.default, _Derived):
            values[field.key] = field.default.compute(source)
        else:
            values[field.key] = field.default_value
    return values


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise FieldError(where, f"must be a table, got {_show(value)}")
    return value


def _read_section(data: Mapping[str, Any], section: Section, source: str, base: Path) -> Any:
    name = section.name
    if name not in data and section.optional:
        return None
    raw = data.get(name, [] if section.array else {})
    if section.array:
        if not isinstance(raw, list):
            raise FieldError(name, f"must be an array of tables [[{name}]], got {_show(raw)}")
        specs = []
        for index, item in enumerate(raw):
            where = f"{name}[{index}]"
            table = _table(item, where)
            specs.append(section.spec(**_read_fields(table, name, f"{where}.", source, base)))
        return tuple(specs)
    table = _table(raw, name)
    if section.spec is PlannerSpec:
        return _read_planner(table, source, base)
    return section.spec(**_read_fields(table, name, f"{name}.", source, base))


def _read_planner(table: Mapping[str, Any], source: str, base: Path) -> PlannerSpec:
    """The ``[planner]`` table: the schema's keys, and any option of its method, checked by
    the method (a plugin is loaded for it)."""
    fields = {f.key: f for f in _fields_of("planner")}
    method = _as_method(table.get("method", fields["method"].default), "planner.method")
    extra = tuple(k for k in table if k not in fields)
    takes: dict[str, Any] = {}
    if extra:
        try:
            takes = planner.method_options(method)
        except planner.PlannerError as err:
            raise FieldError("planner.method", str(err)) from err
    values = _read_fields(table, "planner", "planner.", source, base, tuple(takes))
    options = {k: table[k] for k in extra}
    if options:
        try:
            planner.check_options(method, **options)
        except planner.PlannerError as err:
            if err.field in options:
                raise FieldError(f"planner.{err.field}", err.reason) from err
            raise FieldError("planner", str(err)) from err
    return PlannerSpec(**values, method_options=tuple(options.items()))


def parse_scenario(data: Mapping[str, Any], path: str | os.PathLike[str]) -> Scenario:
    """Validate the parsed TOML `data` of the scenario file at `path`.

    Parameters
    ----------
    data : mapping
        The TOML document as `tomllib` returns it.
    path : str or path-like
        Where it came from: relative paths in it (``robot.urdf``) are resolved from its
        folder, its stem is the default name, and error messages name it as given.

    Returns
    -------
    Scenario
        With every default filled in.

    Raises
    ------
    ScenarioError
        On the first key that is unknown, missing, of the wrong type, out of range, or on a
        start, goal or comparison target inside an inflated obstacle.

    Examples
    --------
    >>> data = {"robot": {"start": [0, 0], "radius": 0.2}, "goal": {"position": [4, 0]},
    ...         "obstacles": [{"center": [2, 0], "radius": -0.2}]}
    >>> parse_scenario(data, "world.toml")
    Traceback (most recent call last):
    ...
    sim.core.scenario.ScenarioError: world.toml: obstacles[0].radius: must be > 0, got -0.2
    """
    source = os.fspath(path)
    base = Path(source).parent
    try:
        values = _read_fields(_table(data, ""), "", "", source, base)
        sections = {s.name: _read_section(data, s, source, base) for s in SECTIONS}
    except FieldError as err:
        raise ScenarioError(source, err.field, err.reason) from err.__cause__
    scenario = Scenario(path=Path(source), **values, **sections)
    _check_reachable(scenario, source)
    return scenario


# tomllib (3.11) puts the position only in its message: "Reason (at line 3, column 9)".
_TOML_POSITION = re.compile(
    r"^(?P<reason>.*?)\s*\(at (?:line (?P<line>\d+), column (?P<column>\d+)|end of document)\)$"
)


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate the scenario file at `path`.

    Parameters
    ----------
    path : str or path-like
        A TOML scenario file; error messages name it as given here.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        If the file cannot be read, is not valid TOML (with its line and column), or
        fails validation (see `parse_scenario`).
    """
    source = os.fspath(path)
    try:
        with open(source, "rb") as handle:
            data = tomllib.load(handle)
    except FileNotFoundError as err:
        raise ScenarioError(source, None, "file not found") from err
    except IsADirectoryError as err:
        raise ScenarioError(source, None, "is a directory, not a scenario file") from err
    except OSError as err:
        raise ScenarioError(source, None, f"cannot read: {err.strerror}") from err
    except UnicodeDecodeError as err:
        raise ScenarioError(source, None, f"not UTF-8 text: {err.reason}") from err
    except tomllib.TOMLDecodeError as err:
        match = _TOML_POSITION.match(str(err))
        if match is None:
            raise ScenarioError(source, None, f"invalid TOML: {err}") from err
        where = (
            f"line {match['line']}, column {match['column']}" if match["line"] else "end of file"
        )
        raise ScenarioError(source, where, f"invalid TOML: {match['reason']}") from err
    return parse_scenario(data, source)


# --- the scenario --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Scenario:
    """A validated scenario file.

    Attributes
    ----------
    name : str
        Name used in reports.
    path : pathlib.Path
        The file it was read from.
    robot, goal, planner, sim : RobotSpec, GoalSpec, PlannerSpec, SimSpec
        Its tables.
    obstacles : tuple of ObstacleSpec
        Its ``[[obstacles]]``, in file order.
    field : FieldSpec
        Its ``[field]`` table: the walls, if it has any.
    metric : MetricSpec or None
        Its ``[metric]`` table, if it has one: runs then report the BARN metric.
    compare : CompareSpec or None
        Its ``[compare]`` table, if it has one.
    """

    name: str
    path: Path
    robot: RobotSpec
    goal: GoalSpec
    planner: PlannerSpec
    obstacles: tuple[ObstacleSpec, ...]
    sim: SimSpec
    field: FieldSpec
    metric: MetricSpec | None
    compare: CompareSpec | None

    def robot_radius(self) -> float:
        """Footprint radius [m]: ``robot.radius`` if given, else read from the URDF.

        Raises
        ------
        ScenarioError
            If the URDF cannot be read.
        """
        return _robot_radius(self, str(self.path))

    def problem(self, robot_radius: float) -> planner.Problem:
        """The planning problem for a robot of footprint `robot_radius` [m].

        Obstacles are inflated by ``robot_radius + planner.clearance``.

        Raises
        ------
        ScenarioError
            If the start or the goal lies inside an inflated obstacle.
        """
        return _problem(self, robot_radius, str(self.path), "goal.position")

    def plan(self, method: str | None = None) -> planner.Plan:
        """Plan this scenario with `method` (default: its own) and its planner options.

        Raises
        ------
        ScenarioError
            If the URDF cannot be read, or the start or goal lies inside an obstacle.
        planner.PlannerError
            If `method` is unknown.
        """
        problem = self.problem(self.robot_radius())
        chosen = method or self.planner.method
        return planner.plan(problem, chosen, **self.planner.options_for(chosen))

    def nav_metric(self, status: str, arrival_time: float | None) -> float | None:
        """The BARN navigation metric of a run that ended with `status` at `arrival_time` [s],
        or None if the scenario has no ``[metric]`` table (see `MetricSpec.score`)."""
        if self.metric is None:
            return None
        return self.metric.score(arrival_time if status == RunStatus.ARRIVED else None)

    def with_goal(self, position: Point) -> Scenario:
        """The same scenario with the goal moved to `position` [m], as a comparison does."""
        try:
            point = _as_point(list(position), "goal.position")
        except FieldError as err:
            raise ScenarioError(str(self.path), err.field, err.reason) from None
        return dataclasses.replace(self, goal=dataclasses.replace(self.goal, position=point))


def _problem(scenario: Scenario, robot_radius: float, source: str, goal_field: str):
    disks = tuple(planner.Disk(o.center, o.radius) for o in scenario.obstacles)
    try:
        return planner.Problem(
            start=scenario.robot.start,
            goal=scenario.goal.position,
            obstacles=disks,
            inflation=robot_radius + scenario.planner.clearance,
            bounds=scenario.field.bounds,
        )
    except planner.InvalidProblemError as err:
        field = {"start": "robot.start", "goal": goal_field}.get(err.field, err.field)
        raise ScenarioError(source, field, err.reason) from err


def _check_reachable(scenario: Scenario, source: str) -> None:
    """Refuse a start, goal or comparison target inside an inflated obstacle."""
    radius = _robot_radius(scenario, source)
    _check_inside_walls(scenario, radius + scenario.planner.clearance, source)
    _problem(scenario, radius, source, "goal.position")
    if scenario.compare is not None:
        for index, target in enumerate(scenario.compare.targets):
            _problem(scenario.with_goal(target), radius, source, f"compare.targets[{index}]")


def _check_inside_walls(scenario: Scenario, inflation: float, source: str) -> None:
    """Refuse a start, goal or comparison target closer to a wall than the inflated robot,
    and an obstacle centred outside the walls."""
    bounds = scenario.field.bounds
    if bounds is None:
        return
    xmin, ymin, xmax, ymax = bounds
    targets = scenario.compare.targets if scenario.compare is not None else ()
    points = [("robot.start", scenario.robot.start), ("goal.position", scenario.goal.position)]
    points += [(f"compare.targets[{i}]", target) for i, target in enumerate(targets)]
    for name, (x, y) in points:
        if not (
            xmin + inflation <= x <= xmax - inflation and ymin + inflation <= y <= ymax - inflation
        ):
            raise ScenarioError(
                source,
                "field.bounds",
                f"{name} {_show(list((x, y)))} is not inside the walls "
                f"by the robot's inflated radius {inflation:.3g} m",
            )
    for index, obstacle in enumerate(scenario.obstacles):
        x, y = obstacle.center
        if not (xmin < x < xmax and ymin < y < ymax):
            raise ScenarioError(
                source,
                "field.bounds",
                f"obstacles[{index}].center {_show(list((x, y)))} is outside the walls",
            )


def _robot_module(source: str):
    try:
        return importlib.import_module("sim.core.robot")
    except ModuleNotFoundError as err:
        if err.name != "sim.core.robot":
            raise
        raise ScenarioError(
            source, "robot.urdf", "the URDF reader sim.core.robot is not installed"
        ) from err


def _robot_radius(scenario: Scenario, source: str) -> float:
    if scenario.robot.radius is not None:
        return scenario.robot.radius
    robot = _robot_module(source)
    try:
        return float(robot.load_robot_geometry(scenario.robot.urdf).footprint_radius)
    except (OSError, ValueError, SyntaxError) as err:
        # xml.etree's ParseError is a SyntaxError.
        raise ScenarioError(source, "robot.urdf", f"cannot read the footprint: {err}") from err


# --- writing a scenario document, and the bundled scenarios ------------------------------------


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"TOML has no {value!r} in a scenario")
        return repr(value) if isinstance(value, int) else repr(number)
    if isinstance(value, str | os.PathLike):
        return json.dumps(os.fspath(value))  # a JSON string is a TOML basic string
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(item) for item in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")


def scenario_toml(data: Mapping[str, Any], comment: str = "") -> str:
    """A scenario document (the layout `parse_scenario` reads) as TOML text.

    Parameters
    ----------
    data : mapping
        Top-level keys, then tables (``robot``, ``goal``, ...) and arrays of tables
        (``obstacles``), in that order in the text.
    comment : str
        Lines written first, each as a ``#`` comment (such as where the world came from).

    Examples
    --------
    >>> text = scenario_toml({"name": "w", "goal": {"position": [1.0, 2]},
    ...                       "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]})
    >>> tomllib.loads(text) == {"name": "w", "goal": {"position": [1.0, 2]},
    ...                         "obstacles": [{"center": [0.5, 0.0], "radius": 0.1}]}
    True
    """
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
    scalars = {k: v for k, v in data.items() if not isinstance(v, Mapping | list)}
    tables = {k: v for k, v in data.items() if isinstance(v, Mapping)}
    arrays = {k: v for k, v in data.items() if isinstance(v, list)}
    lines += [f"{key} = {_toml_value(value)}" for key, value in scalars.items()]
    for key, table in tables.items():
        lines += ["", f"[{key}]", *(f"{k} = {_toml_value(v)}" for k, v in table.items())]
    for key, items in arrays.items():
        for item in items:
            lines += ["", f"[[{key}]]", *(f"{k} = {_toml_value(v)}" for k, v in item.items())]
    return "\n".join(lines).lstrip("\n") + "\n"


def builtin_scenarios() -> Path:
    """The folder of the scenarios shipped with the package (``paper/``, ``baselines.json``),
    found from any working folder.

    Examples
    --------
    >>> (builtin_scenarios() / "paper" / "shortest_path.toml").is_file()
    True
    """
    spec = importlib.util.find_spec("scenarios")
    if spec is None or not spec.submodule_search_locations:
        raise ScenarioError("scenarios", None, "the bundled scenarios are not installed")
    return Path(next(iter(spec.submodule_search_locations)))


# --- documentation and JSON Schema from the same table -----------------------------------------


def schema_markdown() -> str:
    """The scenario keys as a Markdown table, as in the README and ``testbed schema``."""
    lines = [
        "| Key | Type | Default | Unit | Range | Description |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for field in FIELDS:
        cells = (
            f"`{field.name}`",
            _KINDS[field.kind].label,
            field.default_text,
            field.unit or "–",
            field.range_text or "–",
            field.doc,
        )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def robots_markdown() -> str:
    """The bundled robots (`robot.model`) and their limits as a Markdown table, as
    ``testbed schema --robots`` prints them; every figure is read from the model's URDF."""
    from sim.core.controller import WHEEL_SPEED_HEADROOM

    robot = _robot_module("robot.model")
    lines = [
        "| `robot.model` | Wheel radius [m] | Track [m] | Footprint [m] | Mass [kg] "
        "| Top speed [m/s] | Cruise at most [m/s] | Motor torque [N m] | Stall torque [N m] "
        "| No-load speed [rad/s] | Acceleration at most [m/s²] |",
        "| --- |" + " --- |" * 10,
    ]
    for name in ROBOT_MODEL_NAMES:
        g = robot.load_robot_geometry(robot.ROBOT_MODELS[name])
        cells = (
            f"`{name}`", f"{g.wheel_radius:.4g}", f"{g.track_width:.4g}",
            f"{g.footprint_radius:.3g}", f"{g.mass:.3g}", f"{g.max_wheel_rim_speed:.3g}",
            f"{WHEEL_SPEED_HEADROOM * g.max_wheel_rim_speed:.3g}", f"{g.motor_force:.3g}",
            f"{g.stall_torque:.3g}", f"{g.no_load_speed:.3g}", f"{g.max_accel:.3g}",
        )  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _json_object(section: str) -> dict[str, Any]:
    properties = {}
    for field in _fields_of(section):
        described = f"{field.doc} [{field.unit}]" if field.unit else field.doc
        prop = {**_KINDS[field.kind].json(field), "description": described}
        if not field.required and not isinstance(field.default, _Derived):
            prop["default"] = field.default_value
        properties[field.key] = prop
    required = [f.key for f in _fields_of(section) if f.required]
    schema: dict[str, Any] = {
        "type": "object",
        "properties": properties,
        "additionalProperties": False,
    }
    if required:
        schema["required"] = required
    return schema


def json_schema() -> dict[str, Any]:
    """A JSON Schema (draft 2020-12) of the scenario file, built from `FIELDS`."""
    schema = _json_object("")
    schema = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "testbed scenario",
        **schema,
    }
    for section in SECTIONS:
        table = {**_json_object(section.name), "description": section.doc}
        if section.array:
            table = {"type": "array", "items": table, "description": section.doc}
        schema["properties"][section.name] = table
    schema["required"] = [
        s.name
        for s in SECTIONS
        if not (s.optional or s.array) and any(f.required for f in _fields_of(s.name))
    ]
    return schema
