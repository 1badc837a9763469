"""``testbed barn``: the BARN challenge in one command, run and scored as its ``run.py`` does."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import planner
from sim.cli._common import (
    ExitCode,
    add_executor_arguments,
    add_media_arguments,
    add_navigator_arguments,
    add_output_argument,
    add_set_argument,
    integer_at_least,
    method_name,
    navigator_options,
    number_pair,
    overrides,
)
from sim.cli.sweep import fail_on_errors, run_sweep
from sim.errors import BadInputError

__all__ = ["register"]

_DESCRIPTION = """\
Run BARN worlds as the challenge's run.py runs them, and print its per-world table and its
summary. The robot is the Jackal at 2 m/s (change it with --robot or --set robot.speed=...),
starting at (-2.25, 3) facing 1.57 rad; the clock starts once it has moved 0.1 m, a run
succeeds on entering 1 m of the goal 10 m ahead, any contact with the robot's body is a
collision, and a run times out after 100 s on the clock. State is read at run.py's rate (every
0.01 s before the clock starts, every 0.1 s after). The metric is
success * t_opt / clip(t, k t_opt, 8 t_opt), t_opt the reference path's length over 2 m/s,
with k = 2 (--metric 2024, the default) or 4 (--metric 2022).

The worlds are the bundled ones, or those of --source, a folder laid out as the challenge's
jackal_helper/worlds/BARN. Each run is one line of --out, as 'testbed sweep' writes them
(report and --resume read it), naming the robot, its speed, the navigator and the metric
version. Runs of one world differ only by --start-jitter, seeded: without it --runs must be 1.

--navigator picks what drives: oracle:M plans once on the known map; replan:M, dwa and
dwa-fast see the world only through the Jackal's lidar (the UST-10: 720 beams over 270
degrees, 0.1-30 m, 50 Hz). The per-world and summary tables are followed by what the
navigation measured: the navigator's cycle time, the share of time the footprint was within
0.1 m of an obstacle, the speed's mean |dv|/dt, the replans and a map's errors."""

_EXAMPLES = """\
examples:
  testbed barn --out barn.jsonl
  testbed barn --source the-barn-challenge/jackal_helper/worlds/BARN --worlds test --out test.jsonl
  testbed barn --worlds 0,6,12 --runs 10 --start-jitter 0.05,0.05 --out jitter.jsonl
  testbed barn --metric 2022 --set robot.speed=1.5 --out slower.jsonl
  testbed barn --policy examples.gap_follow:policy --worlds 0-9 --out gap.jsonl
  testbed barn --worlds test --navigator replan:exact --out replan.jsonl
  testbed barn --worlds test --navigator dwa --navigator-option pose=odometry --out dwa.jsonl"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``barn`` command."""
    from sim.experiments.worlds.barn import METRIC_VERSIONS, ROBOT

    parser = subparsers.add_parser(
        "barn",
        help="run BARN worlds with the challenge's protocol and score them as it does",
        description=_DESCRIPTION,
        epilog=_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--worlds",
        default="all",
        metavar="test|all|LIST",
        help="the challenge's test split (0, 6, ..., 294), all worlds of the set, or indices "
        "such as 0,6,10-19 (default: all)",
    )
    parser.add_argument(
        "--source",
        type=Path,
        metavar="DIR",
        help="read the worlds from DIR (world_N.world and path_files/path_N.npy) instead of "
        "the bundled ones",
    )
    parser.add_argument(
        "--runs", type=integer_at_least(1), default=1, metavar="N", help="runs of each world"
    )
    parser.add_argument(
        "--start-jitter",
        type=number_pair("DISTANCE,ANGLE"),
        default=(0.0, 0.0),
        metavar="DISTANCE,ANGLE",
        help="move each run's start by up to DISTANCE m and turn it by up to ANGLE rad, drawn "
        "seeded by (--seed, world, run) (default: 0,0)",
    )
    parser.add_argument("--seed", type=integer_at_least(0), default=0, help="of the jitter")
    parser.add_argument(
        "--robot", default=ROBOT, metavar="MODEL", help=f"robot.model (default: {ROBOT})"
    )
    driver = parser.add_mutually_exclusive_group()
    driver.add_argument(
        "--method",
        type=_method,
        metavar="M",
        help="planning method of the navigator oracle:M, which plans once on the known map "
        "(default: exact, unless --navigator or --policy is given); oracle:M is accepted as "
        "well",
    )
    add_navigator_arguments(parser, driver)
    driver.add_argument(
        "--policy",
        metavar="MODULE:FUNCTION",
        help="drive with a policy instead, observation -> action as the gymnasium "
        "environment has them (sim.gym), at 10 Hz; the navigator is policy:MODULE:FUNCTION",
    )
    parser.add_argument(
        "--metric",
        type=int,
        choices=METRIC_VERSIONS,
        default=METRIC_VERSIONS[0],
        help="the challenge's metric version (default: %(default)s)",
    )
    add_output_argument(parser, "--out", required=True, help="JSON Lines results file")
    parser.add_argument(
        "--resume", action="store_true", help="skip the runs already in --out, as sweep does"
    )
    parser.add_argument(
        "--no-progress", action="store_true",
        help="no progress bar on stderr (it is shown only when stderr is a terminal anyway)",
    )  # fmt: skip
    parser.add_argument(
        "--wide", action="store_true",
        help="print every column of the summary (by default it fits 100 characters)",
    )  # fmt: skip
    add_executor_arguments(parser, f"the number of cores, {os.cpu_count()}")
    add_media_arguments(parser)
    add_set_argument(parser)
    parser.set_defaults(handler=handle)


def _method(value: str) -> str:
    kind, colon, method = value.partition(":")
    if colon and kind == "oracle":
        value = method
    elif colon and kind not in ("ompl",) and value not in planner.methods():
        raise argparse.ArgumentTypeError(
            f"unknown method {value!r}: --method takes a planning method; give other "
            "navigators with --navigator"
        )
    return method_name(value)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed barn``."""
    from sim.core.text import TABLE_WIDTH, plural
    from sim.experiments.challenge import (
        BUNDLED,
        StartJitter,
        barn_jobs,
        check_record,
        navigation_table,
        select_worlds,
        summarize,
        summary_table,
        world_table,
    )
    from sim.experiments.worlds.barn import BarnProtocol, bundled_worlds, read_world_folder

    worlds = read_world_folder(args.source) if args.source is not None else bundled_worlds()
    indices = select_worlds(args.worlds, worlds)
    jitter = StartJitter(*args.start_jitter, seed=args.seed)
    given = {"robot.model": args.robot, **overrides(args)}
    if args.navigator_options and args.navigator is None:
        raise BadInputError("--navigator-option needs --navigator")
    source = BUNDLED if args.source is None else args.source.resolve().as_posix()
    jobs = barn_jobs(
        worlds, indices, args.method or "exact", runs=args.runs,
        protocol=BarnProtocol(args.metric), jitter=jitter, overrides=given, source=source,
        navigator=args.navigator, navigator_options=navigator_options(args),
    )  # fmt: skip
    runner = None
    if args.policy is not None:
        from sim.experiments.sweep import Job
        from sim.gym import PolicyRunner, load_policy

        load_policy(args.policy)  # a policy that does not import is refused here, not per run
        runner = PolicyRunner(args.policy)
        jobs = [Job(job.world, runner.name) for job in jobs]
    report = run_sweep(jobs, args, check=check_record, runner=runner)
    print(world_table(report.records), end="")
    print()
    summaries = summarize(report.records)
    print(summary_table(summaries, width=None if args.wide else TABLE_WIDTH), end="")
    print()
    print(navigation_table(summaries), end="")
    print(
        f"{plural(len(indices), 'world')}, {plural(report.jobs, 'run')} "
        f"({report.resumed} from an earlier run); results in {args.out}"
    )
    fail_on_errors(report, args.out)
    return ExitCode.OK
