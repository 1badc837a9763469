"""``testbed plot``: the searched tree of candidate paths and the chosen one, as the paper's
Figs. 5-7 draw them."""

from __future__ import annotations

import argparse

from sim.cli._common import (
    ExitCode,
    add_force_argument,
    add_method_argument,
    add_output_argument,
    add_scenario_argument,
    check_outputs,
    require_path,
)
from sim.core.output import PNG_IMAGE, atomic_write_bytes
from sim.core.scenario import load_scenario

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plot`` command."""
    parser = subparsers.add_parser(
        "plot",
        help="draw the tree of candidate paths and the chosen path to a PNG",
        description="Plan the scenario and draw the real and inflated obstacles, every "
        "candidate path the method searched, and the chosen path in bold, as the paper's "
        "Figs. 5-7; --trace adds what the robot drove. If no path exists the figure still "
        "shows the searched tree, and the exit code is 3.",
    )
    add_scenario_argument(parser)
    add_output_argument(parser, "--out", help="the PNG file to write", required=True, suffix=".png")
    add_method_argument(parser)
    add_force_argument(parser)
    parser.add_argument(
        "--trace", metavar="FILE",
        help="also draw the trajectory the robot drove, from a trace file of 'testbed run "
        "--trace' (.csv or .json; any CSV with x and y columns [m] will do)",
    )  # fmt: skip
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed plot``."""
    from sim.media.figures import render_plan

    trace = None
    if args.trace is not None:
        from sim.core.trace_file import read_trace

        columns = read_trace(args.trace)
        trace = list(zip(columns["x"], columns["y"], strict=True))
    scenario = load_scenario(args.scenario)
    check_outputs(args, [(args.out, PNG_IMAGE)], [scenario.path, scenario.robot.urdf])
    plan = scenario.plan(args.method)
    figure = render_plan(scenario, plan, walls=scenario.field.bounds, trace=trace)
    atomic_write_bytes(args.out, figure)
    print(f"wrote {args.out}" + ("" if trace is None else f" with the trace of {args.trace}"))
    require_path(scenario, plan)
    return ExitCode.OK
