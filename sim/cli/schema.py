"""``testbed schema``: print the scenario file's keys as a Markdown table or a JSON Schema."""

from __future__ import annotations

import argparse
import json

from sim.cli._common import ExitCode
from sim.core.scenario import json_schema, robots_markdown, schema_markdown

__all__ = ["register"]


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
