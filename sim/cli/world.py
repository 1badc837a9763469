"""``testbed world generate``: write one generated world (a sweep's random world, or a BARN-like
cellular-automaton world) as a scenario file, to plot, run or film it."""

from __future__ import annotations

import argparse

from sim.cli._common import ExitCode, add_force_argument, add_output_argument, check_outputs
from sim.cli.sweep import add_random_world_arguments, random_world_spec

__all__ = ["register"]

_DESCRIPTION = """\
Write world INDEX of a generator as a scenario file (TOML) that runs it again.

  random  the worlds of 'testbed sweep --generate': give the same --seed, --disks, ... as
          the sweep, and the world's index (the last number of its name, gen-...-s1-00042);
  barn    BARN-like worlds: a grid of cells filled at random with --fill and smoothed
          --smoothing times by a cellular automaton, one cylinder per cell, inside walls
          ([field] bounds), the start below the grid and the goal above it.

A world a sweep ran can also be written from its results: --from RESULTS.jsonl --world NAME
(generated worlds keep their generator's options in each result line)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``world`` command and its ``generate`` subcommand."""
    parser = subparsers.add_parser(
        "world", help="write a generated world as a scenario file", description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    actions = parser.add_subparsers(title="actions", metavar="ACTION", required=True)
    generate = actions.add_parser(
        "generate", help="write world INDEX of a generator", description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    generate.add_argument("kind", nargs="?", choices=("random", "barn"), default="random",
                          help="the generator (default: random)")  # fmt: skip
    generate.add_argument("--index", type=int, default=0, metavar="K", help="world index (0)")
    add_output_argument(generate, "--out", help="the scenario file to write", required=True,
                        suffix=".toml")  # fmt: skip
    add_random_world_arguments(generate)
    barn = generate.add_argument_group("barn worlds")
    barn.add_argument("--fill", type=float, metavar="P", help="initial fill probability (0.4)")
    barn.add_argument("--smoothing", type=int, metavar="N", help="automaton iterations (2)")
    results = generate.add_argument_group("from a sweep's results")
    results.add_argument("--from", dest="results", metavar="RESULTS", help="a results file")
    results.add_argument("--world", metavar="NAME", help="a generated world's name in it")
    add_force_argument(generate)
    generate.set_defaults(handler=handle)


def _spec_and_index(args: argparse.Namespace):
    from sim.errors import BadInputError
    from sim.experiments.results import read_results
    from sim.experiments.sweep import world_of
    from sim.experiments.worlds.generate import CellularSpec, spec_from_params

    if args.results is not None:
        if args.world is None:
            raise BadInputError("--from: name the world with --world NAME")
        for record in read_results(args.results, max_disks=args.max_disks):
            if world_of(record) == args.world and record.get("generator"):
                params = dict(record["generator"])
                index = params.pop("index")
                return spec_from_params(params), int(index)
        raise BadInputError(f"{args.results}: no generated world named {args.world!r} in it")
    if args.kind == "barn":
        given = {"fill": args.fill, "smoothing": args.smoothing, "seed": args.seed}
        spec = CellularSpec(**{k: v for k, v in given.items() if v is not None})
        spec.check_size(args.max_disks)
        return spec, args.index
    return random_world_spec(args), args.index


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed world generate``."""
    from sim.core.output import atomic_write_text
    from sim.core.scenario.write import SCENARIO_FILE

    check_outputs(args, [(args.out, SCENARIO_FILE)], [args.results])
    spec, index = _spec_and_index(args)
    spec.scenario(index)  # validated as it will be read
    atomic_write_text(args.out, spec.toml(index))
    print(f"wrote {spec.name(index)} to {args.out}")
    return ExitCode.OK
