"""The schema table: every key of a scenario file declared once, with its kind, default, unit,
limits and doc. Validation, the README's table, ``testbed schema`` and the JSON Schema read it.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from fractions import Fraction
from pathlib import Path
from typing import Any, NamedTuple

import planner
from planner.dda import DEFAULT_RESOLUTION
from planner.registry import REQUIRED  # the default of a key that must be given
from sim.core.fields import FieldError, is_number
from sim.core.resources import (
    DEFAULT_MAX_REFERENCE_POINTS,
    DEFAULT_MAX_STEPS,
    DEFAULT_MAX_URDF_MB,
)
from sim.core.robot import ROBOT_MODELS
from sim.core.scenario.specs import (
    GOAL_RULES,
    METRIC_LOWER_CLIP,
    CompareSpec,
    FieldSpec,
    GoalSpec,
    LidarSpec,
    MetricSpec,
    ObstacleSpec,
    PlannerSpec,
    RobotSpec,
    SimSpec,
)
from sim.core.scenario.values import (
    MAX_COORDINATE,
    MAX_COORDINATE_TEXT,
    Point,
    as_method,
    as_point,
    coordinate,
    finite_number,
    non_empty_list,
    show,
)
from sim.core.text import printable

__all__ = [
    "FIELDS",
    "KINDS",
    "ROBOT_MODEL_NAMES",
    "SECTIONS",
    "Comparison",
    "Derived",
    "Field",
    "FieldKind",
    "Kind",
    "Limit",
    "Section",
    "fields_of",
    "section_named",
    "section_named_or_none",
]


class FieldKind(StrEnum):
    """What a key's value is, and so how it is checked and documented."""

    NUMBER = "number"
    INTEGER = "integer"
    POINT = "point"
    POINTS = "points"
    BOUNDS = "bounds"
    STRING = "string"
    PATH = "path"
    METHOD = "method"
    METHODS = "methods"
    MODEL = "model"
    CHOICE = "choice"


class Comparison(StrEnum):
    """The operator of a number's `Limit`, written as in the docs."""

    ABOVE = ">"
    AT_LEAST = ">="
    BELOW = "<"
    AT_MOST = "<="

    @property
    def holds(self) -> Callable[[float, float], bool]:
        """``holds(value, limit)``: whether `value` is within the limit."""
        return _COMPARISON_TESTS[self]

    @property
    def json_keyword(self) -> str:
        """The JSON Schema keyword of this limit."""
        return _COMPARISON_JSON[self]


_COMPARISON_TESTS = {
    Comparison.ABOVE: operator.gt,
    Comparison.AT_LEAST: operator.ge,
    Comparison.BELOW: operator.lt,
    Comparison.AT_MOST: operator.le,
}
_COMPARISON_JSON = {
    Comparison.ABOVE: "exclusiveMinimum",
    Comparison.AT_LEAST: "minimum",
    Comparison.BELOW: "exclusiveMaximum",
    Comparison.AT_MOST: "maximum",
}


@dataclass(frozen=True, slots=True)
class Limit:
    """One bound of a number, such as ``> 0``: `comparison` against `value`."""

    comparison: Comparison
    value: float

    def __str__(self) -> str:
        return f"{self.comparison} {self.value}"


def _above(value: float) -> tuple[Limit, ...]:
    return (Limit(Comparison.ABOVE, value),)


def _at_least(value: float) -> tuple[Limit, ...]:
    return (Limit(Comparison.AT_LEAST, value),)


def _at_most(value: float) -> tuple[Limit, ...]:
    return (Limit(Comparison.AT_MOST, value),)


@dataclass(frozen=True, slots=True)
class Derived:
    """A default computed at load time from the scenario's path; `text` documents it."""

    text: str
    compute: Callable[[str], Any]


#: The bundled robots, by `robot.model` name.
ROBOT_MODEL_NAMES: tuple[str, ...] = tuple(ROBOT_MODELS)


@dataclass(frozen=True, slots=True)
class Field:
    """One key of a scenario file.

    Attributes
    ----------
    section : str
        Its table, such as ``"robot"``; ``""`` for a top-level key.
    key : str
        Its name inside the table.
    kind : FieldKind
        What the value is (a string naming one is converted).
    default : object
        Its value when absent: a literal, `REQUIRED`, or a default derived at load time.
        A `Fraction` is documented as one (``1/240``) and read as a float.
    unit : str
        SI unit of the value, ``""`` when it has none.
    limits : tuple of Limit
        The bounds a number must keep, all of them; empty for none.
    choices : tuple
        The values a ``choice`` may take.
    doc : str
        One line saying what the key is.
    """

    section: str
    key: str
    kind: FieldKind
    default: Any
    unit: str = ""
    limits: tuple[Limit, ...] = ()
    doc: str = ""
    choices: tuple[Any, ...] = ()

    @property
    def name(self) -> str:
        """Dotted name as in error messages, ``obstacles[].radius`` for an array's keys."""
        if not self.section:
            return self.key
        section = section_named(self.section)
        brackets = "[]" if section.array else ""
        return f"{section.key}{brackets}.{self.key}"

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def bound(self) -> str:
        """The limits as the docs and messages write them: ``> 0 and <= 0.02``; ``""``."""
        return " and ".join(str(limit) for limit in self.limits)

    @property
    def range_text(self) -> str:
        """The allowed values in words: ``> 0``, ``>= 0`` or the valid choices."""
        if self.limits:
            return self.bound
        if self.kind in (FieldKind.METHOD, FieldKind.METHODS):
            builtin = ", ".join(f"`{m}`" for m in planner.METHODS)
            return f"one of {builtin}, or a name `testbed methods` lists"
        if self.kind is FieldKind.CHOICE:
            return "one of " + ", ".join(f"`{show(c)}`" for c in self.choices)
        if self.kind is FieldKind.MODEL:
            return "one of " + ", ".join(f"`{m}`" for m in ROBOT_MODEL_NAMES)
        if self.kind in (FieldKind.POINT, FieldKind.POINTS, FieldKind.BOUNDS):
            return f"each coordinate within ±{MAX_COORDINATE_TEXT}"
        return ""

    @property
    def default_text(self) -> str:
        if self.required:
            return "required"
        if isinstance(self.default, Derived):
            return self.default.text
        return f"`{show(self.default)}`"

    @property
    def default_value(self) -> Any:
        """The literal default as parsing fills it in (a `Fraction` becomes a float)."""
        return float(self.default) if isinstance(self.default, Fraction) else self.default


@dataclass(frozen=True, slots=True)
class Section:
    """A table of the scenario file and the value type its keys build.

    `array` marks an array of tables (``[[obstacles]]``); an `optional` section may be
    absent, and is then None, even though it has required keys. `name` is the `Scenario`
    attribute; `within` the table it is nested in, if any (``[sensor.lidar]``).
    """

    name: str
    spec: type
    array: bool = False
    optional: bool = False
    doc: str = ""
    within: str = ""

    @property
    def key(self) -> str:
        """The table's dotted name in the file: ``robot``, ``sensor.lidar``."""
        return f"{self.within}.{self.name}" if self.within else self.name


SECTIONS: tuple[Section, ...] = (
    Section("robot", RobotSpec, doc="The robot and its start pose."),
    Section("goal", GoalSpec, doc="Where the robot must arrive."),
    Section("planner", PlannerSpec, doc="How the path is planned."),
    Section("obstacles", ObstacleSpec, array=True, doc="Fixed cylinders, one table each."),
    Section("sim", SimSpec, doc="The physics simulation."),
    Section("field", FieldSpec, doc="The field's walls."),
    Section("metric", MetricSpec, optional=True, doc="The BARN navigation metric of each run."),
    Section("compare", CompareSpec, optional=True, doc="Planners compared over targets (Fig. 8)."),
    Section(
        "lidar",
        LidarSpec,
        optional=True,
        within="sensor",
        doc="A 2-D lidar on the robot; its scans are the navigator's observations.",
    ),
)
_SECTION_BY_NAME = {section.name: section for section in SECTIONS}


def section_named(name: str) -> Section:
    """The section called `name`."""
    return _SECTION_BY_NAME[name]


def section_named_or_none(name: str) -> Section | None:
    """The section called `name`, or None if there is none."""
    return _SECTION_BY_NAME.get(name)


_TURN_RADIUS = planner.method_options("shortest-distance")["turn_radius"]

#: Every key of a scenario file: the one table validation, the README and the schema use.
FIELDS: tuple[Field, ...] = (
    # section, key, kind, default, unit, limits, doc
    Field("", "name", FieldKind.STRING, Derived("file stem", lambda source: Path(source).stem),
          "", (), "Scenario name, used in reports."),
    Field("robot", "start", FieldKind.POINT, REQUIRED, "m", (), "Start position [x, y]."),
    Field("robot", "heading", FieldKind.NUMBER, 0.0, "rad", (),
          "Start heading, counter-clockwise from +x."),
    Field("robot", "speed", FieldKind.NUMBER, 0.5, "m/s", _above(0), "Cruise speed."),
    Field("robot", "accel", FieldKind.NUMBER, 1.0, "m/s²", _above(0), "Acceleration limit."),
    Field("robot", "model", FieldKind.MODEL, "diffbot", "", (), "Bundled robot: its URDF, unless "
          "`robot.urdf` is given (`testbed schema` lists each one's limits)."),
    Field("robot", "urdf", FieldKind.PATH, Derived("the model's URDF", lambda source: None),
          "", (), "Robot description, relative to the scenario file."),
    Field("robot", "radius", FieldKind.NUMBER, Derived("URDF footprint", lambda source: None),
          "m", _above(0), "Footprint radius the planner plans for, overriding the URDF's; "
          "contacts and clearance in the simulation still come from the URDF's body."),
    Field("robot", "regulate", FieldKind.NUMBER, 0.0, "m", _at_least(0), "Within this "
          "clearance of an obstacle the speed scales down with the clearance, as nav2's "
          "Regulated Pure Pursuit does (never below 0.25 m/s); 0 turns it off."),
    Field("robot", "max_urdf_mb", FieldKind.NUMBER, DEFAULT_MAX_URDF_MB, "MB", _at_least(1),
          "Largest URDF file read: a larger one is refused before it is parsed."),
    Field("goal", "position", FieldKind.POINT, REQUIRED, "m", (), "Goal position [x, y]."),
    Field("goal", "tolerance", FieldKind.NUMBER, 0.05, "m", _above(0),
          "Distance to the goal within which the robot may arrive."),
    Field("goal", "settle_speed", FieldKind.NUMBER, 0.01, "m/s", _above(0),
          "Speed the robot must stay below, within the tolerance, to have arrived."),
    Field("goal", "settle_yaw_rate", FieldKind.NUMBER, 0.05, "rad/s", _above(0),
          "Yaw rate the robot must stay below, within the tolerance, to have arrived."),
    Field("goal", "settle_time", FieldKind.NUMBER, 0.1, "s", _at_least(0),
          "How long it must stay settled; the arrival time is the start of that hold."),
    Field("goal", "rule", FieldKind.CHOICE, "settle", "", (),
          "How arrival is judged: settled within the tolerance, or as BARN's run.py judges "
          "it (the clock starts after 0.1 m of motion; entering the tolerance succeeds).",
          choices=GOAL_RULES),
    Field("planner", "method", FieldKind.METHOD, "exact", "", (), "Planning method."),
    Field("planner", "clearance", FieldKind.NUMBER, 0.02, "m", _at_least(0),
          "Margin kept beyond the robot radius: obstacles grow by radius + clearance. At 0 "
          "the path is tangent to the robot's footprint and the physics reports contacts."),
    Field("planner", "turn_radius", FieldKind.NUMBER, _TURN_RADIUS, "m", _above(0),
          "Turning radius of `shortest-distance`'s avoidance arcs."),
    Field("planner", "resolution", FieldKind.NUMBER, DEFAULT_RESOLUTION, "m",
          _at_least(0.0005) + _at_most(0.05), "DDA step of the controller's reference."),
    Field("planner", "max_reference_points", FieldKind.INTEGER, DEFAULT_MAX_REFERENCE_POINTS,
          "", _at_least(2), "Most DDA points of the controller's reference: a longer path is "
          "refused before its reference is built."),
    Field("obstacles", "center", FieldKind.POINT, REQUIRED, "m", (),
          "Cylinder axis position [x, y]."),
    Field("obstacles", "radius", FieldKind.NUMBER, REQUIRED, "m", _above(0), "Cylinder radius."),
    Field("obstacles", "height", FieldKind.NUMBER, 0.3, "m", _above(0), "Cylinder height."),
    Field("sim", "timestep", FieldKind.NUMBER, Fraction(1, 240), "s", _above(0) + _at_most(0.02),
          "Fixed physics time step; longer steps make the contact physics unstable."),
    Field("sim", "max_time", FieldKind.NUMBER, 60.0, "s", _above(0),
          "Simulated time after which a run times out."),
    Field("sim", "max_steps", FieldKind.INTEGER, DEFAULT_MAX_STEPS, "", _at_least(1),
          "Most physics steps of a run, whatever sim.max_time allows: a run that reaches them "
          "is refused, as is one whose ideal time needs more; its trace keeps 144 bytes a step."),
    Field("field", "bounds", FieldKind.BOUNDS, Derived("none (open field)", lambda source: None),
          "m", (), "Walls around the field, [xmin, ymin, xmax, ymax]: every method keeps "
          "the inflated robot inside and the simulation builds the four walls."),
    Field("metric", "reference_length", FieldKind.NUMBER, REQUIRED, "m", _above(0),
          "Length of a reference path from start to goal (BARN's path file)."),
    Field("metric", "reference_speed", FieldKind.NUMBER, 2.0, "m/s", _above(0),
          "Speed that turns the reference length into the optimal time t_opt."),
    Field("metric", "clip_factor", FieldKind.NUMBER, 8.0, "1", _at_least(4),
          "Arrival times are scored against t_opt/clip(t, lower t_opt, clip_factor t_opt), "
          "as BARN's run.py does with 8."),
    Field("metric", "version", FieldKind.CHOICE, 2024, "", (),
          "The challenge's formula: its lower clip is 2 t_opt since 2024, 4 t_opt in 2022.",
          choices=tuple(METRIC_LOWER_CLIP)),
    Field("lidar", "beams", FieldKind.INTEGER, 720, "", _at_least(1),
          "Beams per scan, spread evenly over the field of view."),
    Field("lidar", "fov", FieldKind.NUMBER, round(math.radians(270), 12), "rad",
          _above(0) + _at_most(round(2 * math.pi, 12)), "Field of view, centred ahead."),
    Field("lidar", "range_min", FieldKind.NUMBER, 0.1, "m", _at_least(0),
          "Nearest range measured; a nearer surface reads as out of range."),
    Field("lidar", "range_max", FieldKind.NUMBER, 30.0, "m", _above(0),
          "Farthest range measured; a beam that hits nothing nearer reads infinity."),
    Field("lidar", "rate", FieldKind.NUMBER, 50.0, "Hz", _above(0), "Scans per second."),
    Field("lidar", "noise", FieldKind.NUMBER, 0.001, "m", _at_least(0),
          "Standard deviation of the Gaussian range noise, seeded."),
    Field("lidar", "seed", FieldKind.INTEGER, 0, "", _at_least(0), "Seed of the noise."),
    Field("lidar", "mount", FieldKind.POINT, (0.0, 0.0), "m", (),
          "Position of the scan's centre in the robot's frame [x, y]."),
    Field("lidar", "mount_yaw", FieldKind.NUMBER, 0.0, "rad", (),
          "Direction of the scan's centre beam in the robot's frame."),
    Field("lidar", "height", FieldKind.NUMBER, 0.2, "m", _above(0),
          "Height of the scan plane above the ground, for the pybullet caster."),
    Field("lidar", "caster", FieldKind.CHOICE, "exact", "", (),
          "How rays are cast: exactly in 2-D against the disks and walls, or by PyBullet's "
          "rayTestBatch against every body.", choices=("exact", "pybullet")),
    Field("compare", "targets", FieldKind.POINTS, REQUIRED, "m", (),
          "Goal positions to compare the methods at."),
    Field("compare", "methods", FieldKind.METHODS, Derived("all", lambda source: planner.METHODS),
          "", (), "Methods to compare."),
)  # fmt: skip


def fields_of(section: str) -> tuple[Field, ...]:
    """The keys of `section` (``""`` for the top level), in table order."""
    return tuple(f for f in FIELDS if f.section == section)


# --- validation of one value by its kind -----------------------------------------------------


def _check_number(field: Field, value: Any, where: str, base: Path) -> float:
    number = finite_number(value, where)
    for limit in field.limits:
        if not limit.comparison.holds(number, limit.value):
            raise FieldError(where, f"must be {field.bound}, got {show(value)}")
    return number


def _check_integer(field: Field, value: Any, where: str, base: Path) -> int:
    # A whole float (2e6) is an integer too: TOML has no integer exponents.
    whole = isinstance(value, float) and math.isfinite(value) and value.is_integer()
    if not (whole or (is_number(value) and isinstance(value, int))):
        raise FieldError(where, f"must be an integer, got {show(value)}")
    number = int(value)
    for limit in field.limits:
        if not limit.comparison.holds(number, limit.value):
            raise FieldError(where, f"must be {field.bound}, got {show(value)}")
    return number


def _check_point(field: Field, value: Any, where: str, base: Path) -> Point:
    return as_point(value, where)


def _check_points(field: Field, value: Any, where: str, base: Path) -> tuple[Point, ...]:
    items = non_empty_list(value, where, "points [x, y]")
    return tuple(as_point(item, f"{where}[{index}]") for index, item in enumerate(items))


def _check_bounds(
    field: Field, value: Any, where: str, base: Path
) -> tuple[float, float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 4:
        raise FieldError(where, f"must be [xmin, ymin, xmax, ymax], 4 numbers, got {show(value)}")
    xmin, ymin, xmax, ymax = (coordinate(v, f"{where}[{i}]") for i, v in enumerate(value))
    if not (xmin < xmax and ymin < ymax):
        raise FieldError(where, f"must have xmin < xmax and ymin < ymax, got {show(value)}")
    return (xmin, ymin, xmax, ymax)


def _check_string(field: Field, value: Any, where: str, base: Path) -> str:
    if not isinstance(value, str) or not value.strip():
        raise FieldError(where, f"must be a non-empty string, got {show(value)}")
    if printable(value) != value:  # a name is printed on one line, in reports and titles
        raise FieldError(where, f"must not hold control characters, got {printable(show(value))}")
    return value


def _check_path(field: Field, value: Any, where: str, base: Path) -> Path:
    path = base / _check_string(field, value, where, base)
    try:
        found, kind = path.is_file(), path.exists()
    except OSError as err:  # a name too long for the file system
        raise FieldError(where, f"not a file name: {err.strerror}") from err
    if kind and not found:
        raise FieldError(where, f"not a regular file: {show(value)}")
    if not found:
        raise FieldError(where, f"file not found: {show(value)}")
    return path


def _check_method(field: Field, value: Any, where: str, base: Path) -> str:
    return as_method(value, where)


def _check_model(field: Field, value: Any, where: str, base: Path) -> str:
    if isinstance(value, str) and value in ROBOT_MODEL_NAMES:
        return value
    choices = ", ".join(show(m) for m in ROBOT_MODEL_NAMES)
    raise FieldError(where, f"unknown robot model {show(value)}; choose one of {choices}")


def _check_choice(field: Field, value: Any, where: str, base: Path) -> Any:
    if not isinstance(value, bool) and value in field.choices:
        return value
    choices = ", ".join(show(c) for c in field.choices)
    raise FieldError(where, f"must be one of {choices}, got {show(value)}")


def _check_methods(field: Field, value: Any, where: str, base: Path) -> tuple[str, ...]:
    items = non_empty_list(value, where, "method names")
    methods = tuple(as_method(item, f"{where}[{index}]") for index, item in enumerate(items))
    for index, method in enumerate(methods):
        if method in methods[:index]:
            raise FieldError(f"{where}[{index}]", f"{show(method)} is listed twice")
    return methods


_JSON_COORDINATE: dict[str, Any] = {
    "type": "number",
    "minimum": -MAX_COORDINATE,
    "maximum": MAX_COORDINATE,
}
_JSON_POINT: dict[str, Any] = {
    "type": "array",
    "items": _JSON_COORDINATE,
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
    schema: dict[str, Any] = {"type": "integer" if field.kind is FieldKind.INTEGER else "number"}
    for limit in field.limits:
        schema[limit.comparison.json_keyword] = limit.value
    return schema


class Kind(NamedTuple):
    """How the values of one `FieldKind` are named, checked and described."""

    label: str  # the type as the README and `testbed schema` name it
    check: Callable[[Field, Any, str, Path], Any]  # validates and converts a value from TOML
    json: Callable[[Field], dict[str, Any]]  # the value's JSON Schema


KINDS: dict[FieldKind, Kind] = {
    FieldKind.NUMBER: Kind("number", _check_number, _json_number),
    FieldKind.INTEGER: Kind("integer", _check_integer, _json_number),
    FieldKind.POINT: Kind("[x, y]", _check_point, lambda f: _JSON_POINT),
    FieldKind.POINTS: Kind("list of [x, y]", _check_points,
                           lambda f: {"type": "array", "items": _JSON_POINT, "minItems": 1}),
    FieldKind.BOUNDS: Kind("[xmin, ymin, xmax, ymax]", _check_bounds, lambda f: {
        "type": "array", "items": _JSON_COORDINATE, "minItems": 4, "maxItems": 4}),
    FieldKind.STRING: Kind("string", _check_string,
                           lambda f: {"type": "string", "minLength": 1}),
    FieldKind.PATH: Kind("path", _check_path, lambda f: {"type": "string", "minLength": 1}),
    FieldKind.METHOD: Kind("string", _check_method, lambda f: _JSON_METHOD),
    FieldKind.MODEL: Kind("string", _check_model, lambda f: {"enum": list(ROBOT_MODEL_NAMES)}),
    FieldKind.CHOICE: Kind("choice", _check_choice, lambda f: {"enum": list(f.choices)}),
    FieldKind.METHODS: Kind("list of strings", _check_methods, lambda f: {
        "type": "array", "items": _JSON_METHOD, "minItems": 1, "uniqueItems": True}),
}  # fmt: skip
