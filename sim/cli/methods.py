"""``testbed methods``: every planning method (built-in, OMPL's, plugins') with its origin,
how its corners are driven, and its options."""

from __future__ import annotations

import argparse
import inspect
import json
import re
from typing import Any

import planner
from planner.registry import FILLET_DOC, FILLET_OPTION, REQUIRED, MethodInfo
from sim.cli._common import ExitCode, method_name

__all__ = ["describe", "option_docs", "options_markdown", "register"]

_DESCRIPTION = """\
List every planning method: the built-ins, OMPL's planners (ompl:NAME, with the [ompl]
extra) and the plugins installed in the entry-point group diffbot_testbed.planners, each
with where it comes from, how its corners are driven (none: G1 paths; stop-and-turn: the
robot stops and turns in place at each corner, unless the fillet option rounds them off),
and its options with their defaults. A scenario's [planner] table and 'planner.plan' take
those options. With METHOD, describe that method's options one by one. A plugin that
cannot be loaded is listed with its error."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``methods`` command."""
    parser = subparsers.add_parser(
        "methods",
        help="list every planning method, its origin, corners and options",
        description=_DESCRIPTION,
    )
    parser.add_argument(
        "method", nargs="?", type=method_name, metavar="METHOD", help="describe one method"
    )
    parser.add_argument("--json", action="store_true", help="print the list as JSON")
    parser.set_defaults(handler=handle)


def option_docs(info: MethodInfo) -> dict[str, str]:
    """Each option's description from the numpydoc ``Attributes`` or ``Parameters`` section
    of the options dataclass (or of the solve function), joined into one line; the
    ``fillet`` option of a ``stop-and-turn`` method is described by the registry."""
    source = info.method.options or info.method.solve
    text = inspect.getdoc(source) or ""
    docs: dict[str, list[str]] = {}
    current = None
    for line in text.splitlines():
        match = re.match(r"^(\w+) : .+$", line)
        if match and match[1] in info.options:
            current = match[1]
            docs[current] = []
        elif current is not None and line.startswith("    "):
            docs[current].append(line.strip())
        elif line.strip() and not line.startswith(" "):
            current = None
    found = {name: " ".join(words) for name, words in docs.items()}
    if FILLET_OPTION in info.options:
        found.setdefault(FILLET_OPTION, FILLET_DOC)
    return found


def describe(name: str) -> dict[str, Any]:
    """One method as JSON: name, origin, corners, options and their defaults, description;
    or name and the error that keeps it from loading."""
    try:
        info = planner.registry.method_info(name)
    except planner.PlannerError as err:
        return {"name": name, "error": str(err)}
    return {
        "name": name,
        "origin": info.origin,
        "corners": info.corners,
        "options": {k: None if v is REQUIRED else v for k, v in info.options.items()},
        "required": [k for k, v in info.options.items() if v is REQUIRED],
        "description": info.description,
    }


def options_markdown() -> str:
    """Every method's options as a Markdown table: the keys a scenario's ``[planner]`` table
    may add for that method, with defaults and descriptions."""
    lines = ["| Method | Option | Default | Description |", "| --- | --- | --- | --- |"]
    for name in planner.methods():
        entry = describe(name)
        if "error" in entry:
            lines.append(f"| `{name}` | – | – | cannot be loaded: {entry['error']} |")
            continue
        docs = option_docs(planner.registry.method_info(name))
        for key, value in entry["options"].items():
            default = "required" if key in entry["required"] else f"`{value!r}`"
            lines.append(f"| `{name}` | `planner.{key}` | {default} | {docs.get(key, '')} |")
    return "\n".join(lines) + "\n"


def _options_text(entry: dict[str, Any]) -> str:
    if not entry["options"]:
        return "-"
    return ", ".join(
        f"{k} (required)" if k in entry["required"] else f"{k}={v!r}"
        for k, v in entry["options"].items()
    )


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed methods``."""
    names = [args.method] if args.method else list(planner.methods())
    entries = [describe(name) for name in names]
    if args.json:
        print(json.dumps(entries if not args.method else entries[0], indent=2))
        return ExitCode.OK
    if args.method:
        _print_one(entries[0])
        return ExitCode.OK
    width = max(len(e["name"]) for e in entries) + 2
    for entry in entries:
        if "error" in entry:
            print(f"{entry['name']:<{width}}error: {entry['error']}")
            continue
        print(f"{entry['name']:<{width}}{entry['description']}")
        print(f"{'':<{width}}  from: {entry['origin']}; corners: {entry['corners']}")
        print(f"{'':<{width}}  options: {_options_text(entry)}")
    return ExitCode.OK


def _print_one(entry: dict[str, Any]) -> None:
    if "error" in entry:
        raise planner.PluginError(entry["error"])
    print(f"{entry['name']}: {entry['description']}")
    print(f"from: {entry['origin']}")
    print(f"corners: {entry['corners']}")
    docs = option_docs(planner.registry.method_info(entry["name"]))
    print("options:" if entry["options"] else "options: none")
    for key, value in entry["options"].items():
        default = "required" if key in entry["required"] else f"default {value!r}"
        print(f"  {key} ({default}): {docs.get(key, '')}".rstrip(": "))
