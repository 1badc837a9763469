"""Reading a scenario file: TOML in, every key checked against the schema, a `Scenario` out.

The whole file is validated before anything uses it; the first problem is one
`ScenarioError` that names the file, the key and what is wrong.
"""

from __future__ import annotations

import copy
import difflib
import os
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import planner
from sim.core.fields import FieldError
from sim.core.resources import MAX_SCENARIO_MB, FileTooLargeError, megabytes, read_bounded
from sim.core.scenario.schema import KINDS, SECTIONS, Derived, Section, fields_of
from sim.core.scenario.specs import PlannerSpec, Scenario, ScenarioError, scenario_problem
from sim.core.scenario.values import as_method, show
from sim.data import folder

__all__ = ["builtin_scenarios", "load_scenario", "parse_override", "parse_scenario"]


# --- parsing a whole file ----------------------------------------------------------------------


def _refuse_unknown_keys(table: Mapping[str, Any], known: list[str], prefix: str) -> None:
    for key in table:
        if key in known:
            continue
        where = f"{prefix}{key}"
        close = difflib.get_close_matches(key, known, n=1)
        if close:
            raise FieldError(where, f"unknown key (did you mean {show(close[0])}?)")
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
    fields = fields_of(section)
    known = [f.key for f in fields]
    if not section:
        known += list(dict.fromkeys(s.within or s.name for s in SECTIONS))
    _refuse_unknown_keys(table, known + list(extra), prefix)
    values = {}
    for field in fields:
        where = f"{prefix}{field.key}"
        if field.key in table:
            check = KINDS[field.kind].check
            values[field.key] = check(field, table[field.key], where, base)
        elif field.required:
            raise FieldError(where, "missing required key")
        elif isinstance(field.default, Derived):
            values[field.key] = field.default.compute(source)
        else:
            values[field.key] = field.default_value
    return values


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise FieldError(where, f"must be a table, got {show(value)}")
    return value


def _read_section(data: Mapping[str, Any], section: Section, source: str, base: Path) -> Any:
    name = section.key
    if section.within:
        outer = _table(data.get(section.within, {}), section.within)
        inner = [s.name for s in SECTIONS if s.within == section.within]
        _refuse_unknown_keys(outer, inner, f"{section.within}.")
        data = outer
    if section.name not in data and section.optional:
        return None
    raw = data.get(section.name, [] if section.array else {})
    if section.array:
        if not isinstance(raw, list):
            raise FieldError(name, f"must be an array of tables [[{name}]], got {show(raw)}")
        specs = []
        for index, item in enumerate(raw):
            where = f"{name}[{index}]"
            table = _table(item, where)
            specs.append(section.spec(**_read_fields(table, name, f"{where}.", source, base)))
        return tuple(specs)
    table = _table(raw, name)
    if section.spec is PlannerSpec:
        return _read_planner(table, source, base)
    return section.spec(**_read_fields(table, section.name, f"{name}.", source, base))


def _read_planner(table: Mapping[str, Any], source: str, base: Path) -> PlannerSpec:
    """The ``[planner]`` table: the schema's keys, and any option of its method, checked by
    the method (a plugin is loaded for it)."""
    fields = {f.key: f for f in fields_of("planner")}
    method = as_method(table.get("method", fields["method"].default), "planner.method")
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


def parse_scenario(
    data: Mapping[str, Any],
    path: str | os.PathLike[str],
    overrides: Mapping[str, Any] | None = None,
) -> Scenario:
    """Validate the parsed TOML `data` of the scenario file at `path`.

    Parameters
    ----------
    data : mapping
        The TOML document as `tomllib` returns it.
    path : str or path-like
        Where it came from: relative paths in it (``robot.urdf``) are resolved from its
        folder, its stem is the default name, and error messages name it as given.
    overrides : mapping, optional
        Values in place of `data`'s, by dotted key (see `load_scenario`); `data` itself is
        left as it is.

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
    if overrides:
        data = copy.deepcopy(dict(data))
        for key, value in overrides.items():
            _override(data, key, value, source)
    try:
        values = _read_fields(_table(data, ""), "", "", source, base)
        sections = {s.name: _read_section(data, s, source, base) for s in SECTIONS}
    except FieldError as err:
        raise ScenarioError(source, err.field, err.reason) from err.__cause__
    scenario = Scenario(
        path=Path(source), **values, **sections, overrides=tuple((overrides or {}).items())
    )
    _check_reachable(scenario, source)
    return scenario


# tomllib (3.11) puts the position only in its message: "Reason (at line 3, column 9)".
_TOML_POSITION = re.compile(
    r"^(?P<reason>.*?)\s*\(at (?:line (?P<line>\d+), column (?P<column>\d+)|end of document)\)$"
)


def load_scenario(
    path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None
) -> Scenario:
    """Read and validate the scenario file at `path`.

    Parameters
    ----------
    path : str or path-like
        A TOML scenario file; error messages name it as given here.
    overrides : mapping, optional
        Values that replace the file's, by dotted key (``{"robot.speed": 1.5}``), as
        `parse_override` reads them from ``--set KEY=VALUE``; they are validated with the
        rest of the file, and the scenario records them (`Scenario.overrides`).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        If the file cannot be read, is larger than `sim.core.resources.MAX_SCENARIO_MB`, is
        not valid TOML (with its line and column), or fails validation (see
        `parse_scenario`).
    """
    source = os.fspath(path)
    try:
        data = tomllib.loads(read_bounded(source, megabytes(MAX_SCENARIO_MB)).decode("utf-8"))
    except FileNotFoundError as err:
        raise ScenarioError(source, None, "file not found") from err
    except IsADirectoryError as err:
        raise ScenarioError(source, None, "is a directory, not a scenario file") from err
    except OSError as err:
        raise ScenarioError(source, None, f"cannot read: {err.strerror or err}") from err
    except UnicodeDecodeError as err:
        raise ScenarioError(source, None, f"not UTF-8 text: {err.reason}") from err
    except FileTooLargeError as err:
        raise ScenarioError(source, None, f"not a scenario file: it {err}") from err
    except RecursionError as err:
        raise ScenarioError(
            source, None, "invalid TOML: arrays or tables nested too deeply"
        ) from err
    except tomllib.TOMLDecodeError as err:
        match = _TOML_POSITION.match(str(err))
        if match is None:
            raise ScenarioError(source, None, f"invalid TOML: {err}") from err
        where = (
            f"line {match['line']}, column {match['column']}" if match["line"] else "end of file"
        )
        raise ScenarioError(source, where, f"invalid TOML: {match['reason']}") from err
    except ValueError as err:  # a NUL in the name: no file can have it
        raise ScenarioError(source, None, f"not a file name: {err}") from err
    return parse_scenario(data, source, overrides)


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` as (key, value): the value read as a TOML value (``1.5``, ``[1, 2]``,
    ``"x"``), or as a bare string if it is not one (``jackal``).

    Examples
    --------
    >>> parse_override("robot.speed=1.5"), parse_override("robot.model=jackal")
    (('robot.speed', 1.5), ('robot.model', 'jackal'))

    Raises
    ------
    ValueError
        If `text` has no ``=`` or an empty key.
    """
    key, equals, value = text.partition("=")
    key = key.strip()
    if not equals or not key:
        raise ValueError(f"must be KEY=VALUE, such as robot.speed=1.5, got {text!r}")
    try:
        parsed = tomllib.loads(f"value = {value}")["value"]
    except tomllib.TOMLDecodeError:
        return key, value.strip()
    # A TOML date or time has no JSON form for the results: it stays the text given.
    return key, parsed if isinstance(parsed, bool | int | float | str | list) else value.strip()


def _override(data: dict[str, Any], key: str, value: Any, source: str) -> None:
    """Set dotted `key` of the TOML document `data` to `value`: a top-level key or a key of
    a table; the keys of an array of tables (``obstacles``) cannot be overridden."""
    section, _, name = key.rpartition(".")
    table = data
    if section:
        table_of = next((s for s in SECTIONS if s.key == section), None)
        if table_of is None:
            names = ", ".join(s.key for s in SECTIONS)
            raise ScenarioError(source, key, f"--set: unknown table {section!r}; tables: {names}")
        if table_of.array:
            raise ScenarioError(source, key, f"--set cannot change [[{section}]] entries")
        for part in section.split("."):
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                raise ScenarioError(source, section, "must be a table")
    table[name] = value


def _check_reachable(scenario: Scenario, source: str) -> None:
    """Refuse a start, goal or comparison target inside an inflated obstacle."""
    radius = scenario.robot_radius()
    _check_inside_walls(scenario, radius + scenario.planner.clearance, source)
    scenario_problem(scenario, radius, source, "goal.position")
    if scenario.compare is not None:
        for index, target in enumerate(scenario.compare.targets):
            where = f"compare.targets[{index}]"
            scenario_problem(scenario.with_goal(target), radius, source, where)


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
                f"{name} {show(list((x, y)))} is not inside the walls "
                f"by the robot's inflated radius {inflation:.3g} m",
            )
    for index, obstacle in enumerate(scenario.obstacles):
        x, y = obstacle.center
        if not (xmin < x < xmax and ymin < y < ymax):
            raise ScenarioError(
                source,
                "field.bounds",
                f"obstacles[{index}].center {show(list((x, y)))} is outside the walls",
            )


def builtin_scenarios() -> Path:
    """The folder of the scenarios shipped with the package (``paper/``, ``barn/``,
    ``baselines.json``), found from any working folder (`sim.data.folder`).

    Examples
    --------
    >>> (builtin_scenarios() / "paper" / "shortest_path.toml").is_file()
    True
    """
    return folder("scenarios")
