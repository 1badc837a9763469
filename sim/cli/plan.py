"""``testbed plan``: plan a scenario's path; print a one-line summary or the plan's JSON."""

from __future__ import annotations

import argparse
import json
from typing import Any

import planner
from sim.cli._common import (
    ExitCode,
    add_force_argument,
    add_method_argument,
    add_output_argument,
    add_scenario_argument,
    check_outputs,
    print_warnings,
    require_path,
)
from sim.core.output import JSON_DOCUMENT, atomic_write_text
from sim.core.scenario import Scenario, load_scenario
from sim.core.text import plural

__all__ = ["plan_document", "register", "summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plan`` command."""
    parser = subparsers.add_parser(
        "plan",
        help="plan the path and print a summary or its JSON",
        description="Plan a collision-free line/arc path for the scenario and print a "
        "one-line summary, or with --json the plan: method, status, length [m], inflation "
        "[m], segments, tree counts, plan_time_s and the scenario name. Exit code 3 if no "
        "path reaches the goal; no file is written then.",
    )
    add_scenario_argument(parser)
    add_method_argument(parser)
    parser.add_argument("--json", action="store_true", help="print the plan as JSON")
    add_output_argument(parser, "--out", help="also write the plan's JSON to FILE")
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def plan_document(scenario: Scenario, plan: planner.Plan) -> dict[str, Any]:
    """The JSON of `plan` (see `planner.Plan.to_json`) with the scenario's name."""
    return {"scenario": scenario.name, **plan.to_json()}


def summary(scenario: Scenario, plan: planner.Plan) -> str:
    """One line on a found plan: length [m], segments, tree counts and planning time."""
    arcs = sum(isinstance(s, planner.Arc) for s in plan.trajectory.segments)
    lines = len(plan.trajectory.segments) - arcs
    tree = plan.tree
    return (
        f"{scenario.name}: {plan.method} path of {plan.length:.3f} m "
        f"({plural(lines, 'line')}, {plural(arcs, 'arc')}); tree of {plural(tree.paths, 'path')}, "
        f"{plural(tree.nodes, 'node')}, {plural(tree.edges, 'edge')}; "
        f"planned in {plan.plan_time * 1e3:.1f} ms"
        + (f"; search cut: {plan.cut}" if plan.cut else "")
    )


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed plan``."""
    scenario = load_scenario(args.scenario)
    check_outputs(args, [(args.out, JSON_DOCUMENT)], [scenario.path, scenario.robot.urdf])
    plan = scenario.plan(args.method)
    require_path(scenario, plan)
    scenario.check_reference_size(plan.trajectory)  # the warnings build the reference
    from sim.core.limits import planned_warnings

    print_warnings("plan", scenario.path, planned_warnings(scenario, plan))
    text = json.dumps(plan_document(scenario, plan), indent=2, allow_nan=False) + "\n"
    if args.out is not None:
        atomic_write_text(args.out, text)
    print(text if args.json else summary(scenario, plan), end="" if args.json else "\n")
    return ExitCode.OK
