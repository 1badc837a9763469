"""The BARN challenge as the field runs it: its worlds, its robot, its protocol and its score.

Each job is one run of one world: the world's cylinders under `BarnProtocol` (the Jackal at
2 m/s, ``run.py``'s clock, goal rule and time limit, the metric of a stated version), run as
a sweep runs its jobs, so the same JSON Lines file resumes, reports and feeds Planner Arena.
Repeated runs of a world differ by a seeded start-pose jitter of stated size.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.core.scenario import Scenario, parse_scenario
from sim.core.status import RunStatus
from sim.core.text import TABLE_WIDTH, Column, column_table, text_table
from sim.errors import BadInputError
from sim.experiments.sweep import ERROR, FileWorld, Job, make_jobs
from sim.experiments.worlds.barn import (
    METRIC_VERSIONS,
    TEST_SPLIT,
    BarnProtocol,
    BarnWorld,
)

__all__ = [
    "BUNDLED",
    "REQUIRED_KEYS",
    "BarnRun",
    "BarnSummary",
    "ChallengeError",
    "StartJitter",
    "barn_jobs",
    "check_record",
    "navigation_table",
    "row_scenario",
    "select_worlds",
    "summarize",
    "summary_table",
    "world_table",
]

#: The source a row records for the worlds that ship with the package.
BUNDLED = "bundled"

#: What every BARN results row must name, so that no two kinds of run merge in a report.
REQUIRED_KEYS: tuple[str, ...] = ("robot", "speed", "navigator", "metric_version")


class ChallengeError(BadInputError):
    """A selection of worlds, runs or jitter that the challenge cannot run."""


@dataclass(frozen=True, slots=True)
class StartJitter:
    """A start pose moved by up to `distance` [m] in a uniformly drawn direction and turned
    by up to `angle` [rad] either way, drawn from a generator seeded with (`seed`, world,
    run), so that run k of a world is the same every time."""

    distance: float = 0.0
    angle: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("distance", "angle"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ChallengeError(f"start jitter: {name} must be finite and >= 0, got {value}")

    @property
    def active(self) -> bool:
        return self.distance > 0 or self.angle > 0

    def offset(self, world: int, run: int) -> tuple[float, float, float]:
        """(dx [m], dy [m], dθ [rad]) of run `run` of world `world`."""
        if not self.active:
            return (0.0, 0.0, 0.0)
        rng = np.random.default_rng([self.seed, world, run])
        # Uniform over the disk: the radius as the square root of a uniform draw.
        radius = self.distance * math.sqrt(rng.random())
        direction = rng.uniform(0.0, 2.0 * math.pi)
        turn = rng.uniform(-self.angle, self.angle) if self.angle > 0 else 0.0
        return (radius * math.cos(direction), radius * math.sin(direction), turn)


@dataclass(frozen=True, slots=True)
class BarnRun(FileWorld):
    """Run `run` of BARN world `world` under `protocol`: a sweep world named
    ``world_N/run_K`` whose scenario travels with the job, as a file's does."""

    world: BarnWorld = dataclasses.field(kw_only=True)
    run: int = dataclasses.field(kw_only=True)
    protocol: BarnProtocol = dataclasses.field(kw_only=True)
    jitter: tuple[float, float, float] = dataclasses.field(kw_only=True)
    source: str = dataclasses.field(kw_only=True, default=BUNDLED)

    def origin(self) -> dict[str, Any]:
        robot = self.scenario.robot
        return {
            "barn": {
                "world": self.world.index,
                "run": self.run,
                "start_jitter": list(self.jitter),
                "source": self.source,
            },
            "robot": robot.name,
            "speed": robot.speed,
            "metric_version": self.protocol.metric_version,
        }


def select_worlds(selection: str, available: Iterable[int]) -> list[int]:
    """The world indices that `selection` names: ``test`` (the challenge's split, 0, 6, ...,
    294), ``all``, or a list such as ``0,6,10-19``; each must be `available`.

    Examples
    --------
    >>> select_worlds("0,6,10-12", range(300))
    [0, 6, 10, 11, 12]
    """
    have = sorted(set(available))
    if selection == "all":
        return have
    if selection == "test":
        wanted = list(TEST_SPLIT)
    else:
        wanted = []
        for part in selection.split(","):
            match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
            if match is None:
                raise ChallengeError(
                    f"--worlds: must be test, all or indices such as 0,6,10-19; got {selection!r}"
                )
            low = int(match[1])
            high = int(match[2]) if match[2] else low
            if high < low:
                raise ChallengeError(f"--worlds: the range {part.strip()} runs backwards")
            wanted += range(low, high + 1)
        wanted = list(dict.fromkeys(wanted))
    missing = [k for k in wanted if k not in set(have)]
    if missing:
        shown = ", ".join(map(str, missing[:8])) + (" ..." if len(missing) > 8 else "")
        raise ChallengeError(
            f"--worlds: {len(missing)} of the {len(wanted)} worlds asked for are not in this "
            f"set (worlds {shown}); it holds {len(have)}: give --source with the challenge's "
            "jackal_helper/worlds/BARN for all 300"
        )
    return wanted


def barn_jobs(
    worlds: Mapping[int, BarnWorld],
    indices: Sequence[int],
    method: str,
    *,
    runs: int = 1,
    protocol: BarnProtocol | None = None,
    jitter: StartJitter | None = None,
    overrides: Mapping[str, Any] | None = None,
    source: str = BUNDLED,
    navigator: str | None = None,
    navigator_options: Mapping[str, Any] | None = None,
) -> list[Job]:
    """One job per world of `indices` and run, planned with `method` by its oracle, or
    driven by `navigator` (a name of `sim.core.navigators`) with `navigator_options`;
    `source` is where `worlds` were read (a folder, or `BUNDLED`), which each row records so
    that a report can draw the world again (`row_scenario`).

    Raises
    ------
    ChallengeError
        If `runs` > 1 while nothing makes the runs differ (no start jitter): they would be
        one run counted `runs` times.
    sim.core.scenario.ScenarioError
        If an override is invalid, or a jittered start lies in an obstacle.
    sim.core.navigators.NavigatorError
        If `navigator` is unknown.
    """
    if navigator is not None:
        from sim.core.navigators import navigator_info

        info = navigator_info(navigator)
        if info.oracle:
            if navigator_options:
                raise ChallengeError(f"navigator {navigator!r} takes no options")
            method, navigator = str(info.method), None
        else:
            method = info.method or navigator
    protocol = protocol or BarnProtocol()
    jitter = jitter or StartJitter()
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ChallengeError(f"--runs: must be an integer >= 1, got {runs!r}")
    if runs > 1 and not jitter.active:
        raise ChallengeError(
            f"--runs {runs}: every run of a world would be the same (the physics and the "
            "oracle navigator are deterministic); give --start-jitter DISTANCE,ANGLE so that "
            "runs differ, seeded"
        )
    barn_runs = []
    for index in indices:
        world = worlds[index]
        for run in range(runs):
            offset = jitter.offset(index, run)
            scenario = _scenario(world, protocol, offset, overrides)
            barn_runs.append(BarnRun(
                f"{world.name}/run_{run}", scenario, world=world, run=run, protocol=protocol,
                jitter=offset, source=source,
            ))  # fmt: skip
    if navigator is None:
        return make_jobs(barn_runs, [method])
    from sim.core.navigators import make_navigator, navigator_info, with_lidar

    if navigator_info(navigator).senses:  # BARN's Jackal carries its UST-10
        barn_runs = [
            dataclasses.replace(run, scenario=with_lidar(run.scenario)) for run in barn_runs
        ]
    options = tuple(sorted((navigator_options or {}).items()))
    if barn_runs:  # refuse unknown options now, not in every run
        make_navigator(navigator, with_lidar(barn_runs[0].scenario), **dict(options))
    return [Job(barn_run, method, navigator, options) for barn_run in barn_runs]


def _scenario(
    world: BarnWorld,
    protocol: BarnProtocol,
    offset: Sequence[float],
    overrides: Mapping[str, Any] | None,
) -> Scenario:
    data = world.scenario_data(protocol)
    robot = data["robot"]
    robot["start"] = [robot["start"][0] + offset[0], robot["start"][1] + offset[1]]
    robot["heading"] = robot["heading"] + offset[2]
    return parse_scenario(data, f"{world.name}.toml", overrides)


def row_scenario(record: Mapping[str, Any], worlds: Callable[[str], Any]) -> Scenario | None:
    """The scenario a BARN results row ran: its world from ``worlds(source).get(index)``
    (a mapping of worlds by index, or anything with such a ``get``; the source
    its row records, `BUNDLED` for rows that name none), under its metric version, start
    jitter and ``--set`` values; None if the world is not there.

    Raises
    ------
    sim.errors.BadInputError
        If the row's world or values cannot be read.
    """
    barn = record["barn"]
    found = worlds(str(barn.get("source", BUNDLED)))
    world = found.get(int(barn["world"]))
    if world is None:
        return None
    protocol = BarnProtocol(int(record.get("metric_version") or METRIC_VERSIONS[0]))
    offset = [float(v) for v in barn.get("start_jitter") or (0.0, 0.0, 0.0)]
    return _scenario(world, protocol, offset, record.get("overrides") or None)


def check_record(record: Mapping[str, Any]) -> None:
    """Refuse a BARN results row that does not name its robot, speed, navigator and metric
    version (see `REQUIRED_KEYS`); an error row need not name its navigator.

    Raises
    ------
    ValueError
        Naming the missing keys.
    """
    required = REQUIRED_KEYS if record.get("status") != ERROR else ("robot", "metric_version")
    missing = [key for key in required if record.get(key) in (None, "")]
    if "barn" not in record:
        missing.append("barn")
    if missing:
        raise ValueError(f"a BARN row must name {', '.join(missing)}: {record.get('id')!r}")
    if record["metric_version"] not in METRIC_VERSIONS:
        raise ValueError(f"unknown metric version {record['metric_version']!r}")


# --- the challenge's tables ---------------------------------------------------------------


def _outcome(record: Mapping[str, Any]) -> tuple[bool, bool, bool]:
    """(success, collided, timeout) of a row as ``run.py`` counts them: a run that found no
    path or raised never reaches the goal, which the script sees as a timeout."""
    status = record.get("status")
    return (
        status == RunStatus.ARRIVED,
        status == RunStatus.COLLIDED,
        status not in (RunStatus.ARRIVED, RunStatus.COLLIDED),
    )


def _mean(values: Sequence[float]) -> float | None:
    return float(np.mean(values)) if values else None


def world_table(records: Iterable[Mapping[str, Any]]) -> str:
    """BARN's per-world table: world, runs, success, collided, timeout (rates over the
    runs), time (mean over the successes [s]) and metric (mean over the runs)."""
    by_world: dict[int, list[Mapping[str, Any]]] = {}
    for record in records:
        by_world.setdefault(int(record["barn"]["world"]), []).append(record)
    rows = []
    for world in sorted(by_world):
        group = by_world[world]
        outcomes = np.array([_outcome(r) for r in group], dtype=float)
        times = [r["arrival_time"] for r in group if _outcome(r)[0]]
        metrics = [r.get("nav_metric") or 0.0 for r in group]
        time = _mean(times)
        rows.append((
            f"world_{world}", str(len(group)), *(f"{v:.2f}" for v in outcomes.mean(axis=0)),
            "-" if time is None else f"{time:.2f}", f"{np.mean(metrics):.4f}",
        ))  # fmt: skip
    header = ("world", "runs", "success", "collided", "timeout", "time [s]", "metric")
    return text_table([header, *rows], right_aligned=range(1, len(header)))


@dataclass(frozen=True, slots=True)
class BarnSummary:
    """The challenge's summary of a set of runs, of one robot, navigator and metric version.

    Attributes
    ----------
    robot, navigator : str
        What ran.
    speed : float or None
        The robot's cruise speed [m/s].
    metric_version : int
        The metric's version (2024 or 2022).
    worlds, runs : int
        Distinct worlds, and runs over them.
    success_rate, collision_rate, timeout_rate : float
        Shares of the runs.
    average_time : float or None
        Mean time [s] of the successful runs on BARN's clock; None without one.
    average_metric : float
        Mean navigation metric over all the runs (0 for a failed run).
    cycle_time, cycle_time_p99 : float or None
        Means over the runs of each run's mean and 99th-percentile navigator cycle time [s].
    near_obstacle_share, speed_smoothness, replans : float or None
        Means over the runs of the share of time near an obstacle, the speed's mean
        |Δv|/Δt [m/s²] and the replans.
    map_missed, map_invented : float or None
        Means over the runs of a mapping navigator's missed and invented disks
        (`sim.core.metrics.MapError`); None for other navigators.
    """

    robot: str
    navigator: str
    speed: float | None
    metric_version: int
    worlds: int
    runs: int
    success_rate: float
    collision_rate: float
    timeout_rate: float
    average_time: float | None
    average_metric: float
    cycle_time: float | None = None
    cycle_time_p99: float | None = None
    near_obstacle_share: float | None = None
    speed_smoothness: float | None = None
    replans: float | None = None
    map_missed: float | None = None
    map_invented: float | None = None


def _map_mean(group: Sequence[Mapping[str, Any]], key: str) -> float | None:
    return _mean([r["map_error"][key] for r in group if r.get("map_error")])


def _mean_of(group: Sequence[Mapping[str, Any]], key: str) -> float | None:
    return _mean([r[key] for r in group if r.get(key) is not None])


def summarize(records: Iterable[Mapping[str, Any]]) -> list[BarnSummary]:
    """One `BarnSummary` per robot, navigator, speed and metric version, in the order they
    first appear: rows of different kinds are never merged."""
    groups: dict[tuple, list[Mapping[str, Any]]] = {}
    for record in records:
        key = (
            record.get("robot"), record.get("navigator") or f"oracle:{record.get('method')}",
            record.get("speed"), record.get("metric_version"),
        )  # fmt: skip
        groups.setdefault(key, []).append(record)
    summaries = []
    for (robot, navigator, speed, version), group in groups.items():
        outcomes = np.array([_outcome(r) for r in group], dtype=float)
        rates = outcomes.mean(axis=0)
        times = [r["arrival_time"] for r in group if _outcome(r)[0]]
        summaries.append(
            BarnSummary(
                robot=str(robot), navigator=str(navigator), speed=speed,
                metric_version=int(version), worlds=len({r["barn"]["world"] for r in group}),
                runs=len(group), success_rate=float(rates[0]), collision_rate=float(rates[1]),
                timeout_rate=float(rates[2]), average_time=_mean(times),
                average_metric=float(np.mean([r.get("nav_metric") or 0.0 for r in group])),
                cycle_time=_mean_of(group, "cycle_time_mean"),
                cycle_time_p99=_mean_of(group, "cycle_time_p99"),
                near_obstacle_share=_mean_of(group, "near_obstacle_share"),
                speed_smoothness=_mean_of(group, "speed_smoothness"),
                replans=_mean_of(group, "replans"),
                map_missed=_map_mean(group, "missed"),
                map_invented=_map_mean(group, "invented"),
            )
        )  # fmt: skip
    return summaries


def summary_table(summaries: Sequence[BarnSummary], *, width: int | None = TABLE_WIDTH) -> str:
    """The summaries as BARN reports them: success, collision and timeout rates, average
    time over the successes and average metric, one row per robot and navigator.

    The table fits `width` characters (the worlds, the runs and the metric version are
    left out first, and a last line names them); None shows every column.
    """

    def column(head: str, values, group: str = "") -> Column:
        return Column(head, tuple(values), group)

    columns = [
        Column("robot", tuple(s.robot for s in summaries), right=False),
        Column("navigator", tuple(s.navigator for s in summaries), right=False),
        column("m/s", ("-" if s.speed is None else f"{s.speed:g}" for s in summaries)),
        column("metric", (str(s.metric_version) for s in summaries)),
        column("worlds", (str(s.worlds) for s in summaries)),
        column("runs", (str(s.runs) for s in summaries)),
        column("success", (f"{s.success_rate:.3f}" for s in summaries), "rate"),
        column("collision", (f"{s.collision_rate:.3f}" for s in summaries), "rate"),
        column("timeout", (f"{s.timeout_rate:.3f}" for s in summaries), "rate"),
        column(
            "time [s]",
            ("-" if s.average_time is None else f"{s.average_time:.2f}" for s in summaries),
            "average",
        ),
        column("metric", (f"{s.average_metric:.4f}" for s in summaries), "average"),
    ]
    priority = [0, 1, 2, 6, 7, 8, 10, 9, 3, 5, 4]
    # The navigator's cycle time, for the navigators that measured one (not the oracle's).
    if any(s.cycle_time is not None for s in summaries):
        columns.append(column("cycle [ms]", (_milliseconds(s.cycle_time) for s in summaries)))
        priority.insert(8, len(columns) - 1)
    table, left_out = column_table(columns, width=width, priority=priority, keep=2)
    if left_out:
        heads = ", ".join(f"{c.group} {c.head}".strip() for c in left_out)
        table += f"left out to fit {width} characters: {heads}; --wide shows them\n"
    return table


def _milliseconds(seconds: float | None) -> str:
    return "-" if seconds is None else f"{1e3 * seconds:.3g}"


def navigation_table(summaries: Sequence[BarnSummary]) -> str:
    """What the runs' navigation measured, one row per robot and navigator: the cycle time
    (mean and 99th percentile [ms]), the share of time within `NEAR_OBSTACLE` of an
    obstacle, the speed's mean |Δv|/Δt [m/s²], the replans and a map's missed and invented
    disks, each a mean over the runs."""
    from sim.core.metrics import NEAR_OBSTACLE

    near = f"near {NEAR_OBSTACLE:g} m"
    header = (
        "robot", "navigator", "m/s", "cycle [ms]", "p99 [ms]", near, "|dv|/dt [m/s²]",
        "replans", "missed", "invented",
    )  # fmt: skip
    rows = [
        (
            s.robot, s.navigator, "-" if s.speed is None else f"{s.speed:g}",
            _milliseconds(s.cycle_time), _milliseconds(s.cycle_time_p99),
            "-" if s.near_obstacle_share is None else f"{s.near_obstacle_share:.3f}",
            "-" if s.speed_smoothness is None else f"{s.speed_smoothness:.3f}",
            "-" if s.replans is None else f"{s.replans:.1f}",
            "-" if s.map_missed is None else f"{s.map_missed:.1f}",
            "-" if s.map_invented is None else f"{s.map_invented:.1f}",
        )
        for s in summaries
    ]  # fmt: skip
    return text_table([header, *rows], right_aligned=range(2, len(header)))
