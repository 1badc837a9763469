"""``testbed import``: Gazebo SDF worlds of cylinders to scenario files, one per world, with the
BARN challenge's protocol on request."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.cli._common import ExitCode, add_force_argument, number_at_least, number_pair
from sim.core.resources import DEFAULT_MAX_SDF_MB, megabytes
from sim.experiments.worlds.barn import METRIC_VERSIONS

__all__ = ["register"]

_DESCRIPTION = """\
Read Gazebo SDF worlds (.world or .sdf files, or folders of them) and write one scenario file
per world into --out, named after it (world_0.world becomes world_0.toml).

Every upright cylinder becomes an obstacle, at the pose the world gives it: a world's <state>
block wins over the model's own <pose>, as in Gazebo. The ground plane and the sun are
skipped. Any other shape is refused, naming its model, unless --cover-shapes covers boxes and
spheres by disks: a sphere by the disk of its radius, a box by a row of disks, each the
circle through the corners of one near-square cell of the box's footprint. A world with
moving obstacles (actors, or models driven by plugins, as in DynaBARN) is refused.

--barn applies the BARN challenge's protocol: the Jackal at 2 m/s, start (-2.25, 3) facing
1.57 rad, goal 10 m further along +y, run.py's goal rule (the clock starts after 0.1 m of
motion, success on entering 1 m of the goal), timeout 100 s, and the navigation metric
(nav_metric in each run's results) with the reference length of the world's path_N.npy,
beside the world or in a path_files folder beside it. Without --barn, give --start and --goal.

Every world is read and checked before the first file is written: a refused world leaves
nothing behind, and the exit code is 2."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``import`` command."""
    parser = subparsers.add_parser(
        "import",
        help="convert Gazebo SDF cylinder worlds (BARN) to scenario files",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("sources", nargs="+", metavar="FILE_OR_DIR", help="SDF worlds or folders")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    parser.add_argument("--barn", action="store_true", help="apply the BARN challenge's protocol")
    parser.add_argument(
        "--metric",
        type=int,
        choices=METRIC_VERSIONS,
        default=METRIC_VERSIONS[0],
        help="with --barn: the challenge's metric, t_opt / clip(t, k t_opt, 8 t_opt) with "
        "k = 2 since 2024 (the default) or 4 in 2022",
    )
    parser.add_argument(
        "--start", type=number_pair("X,Y"), metavar="X,Y", help="start position [m]"
    )
    parser.add_argument("--goal", type=number_pair("X,Y"), metavar="X,Y", help="goal position [m]")
    parser.add_argument(
        "--cover-shapes", action="store_true", help="cover boxes and spheres by disks"
    )
    parser.add_argument(
        "--max-sdf-mb",
        type=number_at_least(0.001),
        default=DEFAULT_MAX_SDF_MB,
        metavar="MB",
        help=f"the largest SDF file read (default: {DEFAULT_MAX_SDF_MB:g} MB)",
    )
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def _reading(path) -> None:
    print(f"reading {path}", file=sys.stderr)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed import``."""
    from sim.experiments.worlds.barn import BarnProtocol
    from sim.experiments.worlds.gazebo import import_worlds

    protocol = BarnProtocol(args.metric) if args.barn else None
    written = import_worlds(
        args.sources,
        args.out,
        barn=protocol,
        start=args.start,
        goal=args.goal,
        cover=args.cover_shapes,
        progress=_reading if sys.stderr.isatty() else None,
        max_bytes=megabytes(args.max_sdf_mb),
        force=args.force,
    )
    print(f"wrote {len(written)} scenario files to {args.out}")
    return ExitCode.OK
