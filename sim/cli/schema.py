"""``testbed schema``: print the scenario file's keys as a Markdown table or a JSON Schema,
each rendered here from the one schema table, `sim.core.scenario.FIELDS`."""

from __future__ import annotations

import argparse
import json
from typing import Any

from sim.cli._common import ExitCode
from sim.core.controller import WHEEL_SPEED_HEADROOM
from sim.core.drive import DriveModel
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.scenario.schema import (
    FIELDS,
    KINDS,
    ROBOT_MODEL_NAMES,
    SECTIONS,
    Derived,
    fields_of,
)

__all__ = ["json_schema", "register", "robots_markdown", "schema_markdown"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``schema`` command."""
    parser = subparsers.add_parser(
        "schema",
        help="print the scenario file's keys, types, defaults, units and ranges",
        description="Print every key a scenario file may hold, with its type, default, "
        "unit and allowed range: a Markdown table (as in the README) or a JSON Schema.",
    )
    parser.add_argument(
        "--format",
        choices=("markdown", "json"),
        default="markdown",
        help="markdown table (default) or JSON Schema",
    )
    parser.add_argument(
        "--methods",
        action="store_true",
        help="print instead the options each planning method adds to [planner] (markdown)",
    )
    parser.add_argument(
        "--robots",
        action="store_true",
        help="print instead the bundled robots (robot.model) and their limits: wheels, "
        "mass, top and cruise speed, motor torques, acceleration (markdown)",
    )
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed schema``."""
    if args.robots:
        print(robots_markdown(), end="")
    elif args.methods:
        from sim.cli.methods import options_markdown

        print(options_markdown(), end="")
    elif args.format == "json":
        print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    else:
        print(schema_markdown(), end="")
    return ExitCode.OK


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
            KINDS[field.kind].label,
            field.default_text,
            field.unit or "–",
            field.range_text or "–",
            field.doc,
        )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def robots_markdown() -> str:
    """The bundled robots (`robot.model`) and their limits as a Markdown table, as
    ``testbed schema --robots`` prints them; every figure is read from the model's URDF, the
    accelerations as the speed profile takes them (`sim.core.drive.DriveModel`, within its
    headroom)."""
    lines = [
        "| `robot.model` | Wheel radius [m] | Track [m] | Footprint [m] | Mass [kg] "
        "| Top speed [m/s] | Cruise at most [m/s] | Motor torque [N m] | Stall torque [N m] "
        "| No-load speed [rad/s] | Acceleration from rest [m/s²] | Lateral acceleration [m/s²] |",
        "| --- |" + " --- |" * 11,
    ]
    for name in ROBOT_MODEL_NAMES:
        g = load_robot_geometry(ROBOT_MODELS[name])
        model = DriveModel.of(g)
        # As the speed profile bounds them: the motors' and the grip's, within the headroom.
        from_rest = min(model.torque_acceleration(0.0, 0.0), model.traction_acceleration(0.0, 0.0))
        cells = (
            f"`{name}`", f"{g.wheel_radius:.4g}", f"{g.track_width:.4g}",
            f"{g.footprint_radius:.3g}", f"{g.mass:.3g}", f"{g.max_wheel_rim_speed:.3g}",
            f"{WHEEL_SPEED_HEADROOM * g.max_wheel_rim_speed:.3g}", f"{g.motor_force:.3g}",
            f"{g.stall_torque:.3g}", f"{g.no_load_speed:.3g}", f"{from_rest:.3g}",
            f"{model.lateral_acceleration:.3g}",
        )  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _json_object(section: str) -> dict[str, Any]:
    properties = {}
    for field in fields_of(section):
        described = f"{field.doc} [{field.unit}]" if field.unit else field.doc
        prop = {**KINDS[field.kind].json(field), "description": described}
        if not field.required and not isinstance(field.default, Derived):
            default = field.default_value
            prop["default"] = list(default) if isinstance(default, tuple) else default
        properties[field.key] = prop
    required = [f.key for f in fields_of(section) if f.required]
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
        parent = schema
        if section.within:
            parent = schema["properties"].setdefault(
                section.within,
                {"type": "object", "properties": {}, "additionalProperties": False},
            )
        parent["properties"][section.name] = table
    schema["required"] = [
        s.name
        for s in SECTIONS
        if not (s.optional or s.array) and any(f.required for f in fields_of(s.name))
    ]
    return schema
