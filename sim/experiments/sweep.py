"""Sweeps: every world run with every method, in a local process pool or on a Dask cluster,
each result streamed as one JSON line to a file that a stopped sweep resumes from.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import glob
import json
import os
import signal
import sys
import textwrap
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from tqdm import tqdm

import planner
from planner.checks import is_integer_at_least, is_number
from sim.core.metrics import TIMING_KEYS as RESULT_TIMING_KEYS
from sim.core.scenario import FIELDS, Scenario, load_scenario
from sim.core.status import STATUSES, RunStatus
from sim.core.text import TABLE_WIDTH, Column, column_table
from sim.errors import FailureError
from sim.experiments.executor import ExecutionError, Executor, describe_error, execute
from sim.experiments.recorded import RunMedia, planner_settings, run_with_media, stamped
from sim.experiments.results import ERROR, SourceError, read_results
from sim.experiments.worlds.generate import CellularSpec, WorldSpec
from sim.versions import versions

__all__ = [
    "ERROR",
    "REFERENCE_METHOD",
    "TIMING_KEYS",
    "FileWorld",
    "GeneratedWorld",
    "Job",
    "MethodSummary",
    "RunTimeoutError",
    "SourceError",
    "SweepError",
    "SweepReport",
    "expand_sources",
    "generated_worlds",
    "length_ratio_list",
    "length_ratios",
    "make_jobs",
    "read_results",
    "run_job",
    "run_kind",
    "run_kinds",
    "summarize",
    "summary_table",
    "sweep",
    "world_of",
    "world_origin",
]

#: Result keys that measure the machine or the moment rather than the run (``date`` is when
#: the sweep wrote the row); all others are deterministic.
TIMING_KEYS: tuple[str, ...] = (*RESULT_TIMING_KEYS, "date")

_DEFAULT_METHOD = next(f for f in FIELDS if f.name == "planner.method").default_value


class SweepError(FailureError):
    """A sweep that cannot go on, such as a results file that cannot be written."""


class RunTimeoutError(Exception):
    """A run that took longer than the sweep's per-run time limit; its record is an error."""


# --- worlds and jobs ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class FileWorld:
    """A scenario read from a file; `name` is its path as given, with ``/`` separators.

    The scenario travels with the job, so workers need not see the file.
    """

    name: str
    scenario: Scenario

    @property
    def default_method(self) -> str:
        return self.scenario.planner.method

    @property
    def overrides(self) -> tuple[tuple[str, Any], ...]:
        return self.scenario.overrides

    def load(self) -> Scenario:
        return self.scenario

    def origin(self) -> dict[str, Any]:
        """Nothing: a file's path is its name."""
        return {}


@dataclass(frozen=True, slots=True)
class GeneratedWorld:
    """World `index` of `spec`; workers draw it themselves, so the job stays small."""

    spec: WorldSpec | CellularSpec
    index: int
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def name(self) -> str:
        return self.spec.name(self.index)

    @property
    def default_method(self) -> str:
        return _DEFAULT_METHOD

    def load(self) -> Scenario:
        return self.spec.scenario(self.index, dict(self.overrides))

    def origin(self) -> dict[str, Any]:
        """``{"generator": {**params, "index": k}}``, to draw the world again (see
        `sim.experiments.worlds.generate.spec_from_params`)."""
        return {"generator": {**self.spec.params(), "index": self.index}}


class SweepWorld(Protocol):
    """A world a sweep runs: its `name` (the job id's first half), the method it runs
    without ``--method``, the scenario it loads in the worker (`load`), and what a record keeps
    of its `origin` beyond the name."""

    @property
    def name(self) -> str: ...

    @property
    def default_method(self) -> str: ...

    @property
    def overrides(self) -> tuple[tuple[str, Any], ...]: ...

    def load(self) -> Scenario: ...

    def origin(self) -> dict[str, Any]: ...


@dataclass(frozen=True, slots=True)
class Job:
    """One run: `world` planned with `method`, or driven by `navigator` (a name of
    `sim.core.navigators`, with its options) when one is given. `id` is
    ``<world name>#<method>``, or ``<world name>#<navigator>`` for a navigator other than
    an oracle."""

    world: SweepWorld
    method: str
    navigator: str | None = None
    navigator_options: tuple[tuple[str, Any], ...] = ()

    @property
    def id(self) -> str:
        if self.navigator is None or self.navigator.startswith("oracle:"):
            return f"{self.world.name}#{self.method}"
        return f"{self.world.name}#{self.navigator}"


def expand_sources(
    sources: Iterable[str], overrides: Mapping[str, Any] | None = None
) -> list[FileWorld]:
    """The scenario files that `sources` name, each read and validated once.

    Parameters
    ----------
    sources : iterable of str
        Scenario files; folders, searched recursively for ``*.toml``; and glob patterns
        (``**`` matches any depth). A file named twice is kept once, where first named.

    Returns
    -------
    list of FileWorld
        Folders and patterns in sorted order.

    Raises
    ------
    SourceError
        If a folder holds no scenario or a pattern matches no file.
    sim.core.scenario.ScenarioError
        If a file is missing or invalid.
    """
    paths: dict[str, None] = {}
    for source in sources:
        if any(char in source for char in "*?["):
            found = sorted(p for p in glob.glob(source, recursive=True) if os.path.isfile(p))
            if not found:
                raise SourceError(f"{source}: no file matches this pattern")
        elif os.path.isdir(source):
            found = sorted(str(p) for p in Path(source).rglob("*.toml") if p.is_file())
            if not found:
                raise SourceError(f"{source}: folder holds no .toml scenario file")
        else:
            found = [source]
        paths.update((Path(os.path.normpath(p)).as_posix(), None) for p in found)
    return [FileWorld(path, load_scenario(path, overrides)) for path in paths]


def generated_worlds(
    spec: WorldSpec, count: int, overrides: Mapping[str, Any] | None = None
) -> list[GeneratedWorld]:
    """Worlds 0 to `count` - 1 of `spec`, with `overrides` in place of their generated
    values; the first is drawn now, to refuse a bad spec or override early.

    Raises
    ------
    sim.experiments.worlds.generate.GenerateError
        If the first world cannot be drawn (later ones that fail become error results).
    SourceError
        If `count` is not a positive integer.
    """
    if not is_integer_at_least(count, 1):
        raise SourceError(f"generate: must be a number of worlds >= 1, got {count!r}")
    spec.scenario(0, overrides)
    fixed = tuple((overrides or {}).items())
    return [GeneratedWorld(spec, index, fixed) for index in range(count)]


def make_jobs(worlds: Sequence[SweepWorld], methods: Sequence[str] | None = None) -> list[Job]:
    """Every world with every method, world by world.

    Parameters
    ----------
    worlds : sequence of FileWorld or GeneratedWorld
        The worlds.
    methods : sequence of str, optional
        Planning methods from `planner.methods()`; default each world's own
        ``planner.method``. A method named twice runs once.

    Raises
    ------
    SourceError
        On an unknown method, or two jobs with one id (one world given twice).
    """
    chosen = list(dict.fromkeys(methods or ()))
    for method in chosen:
        if method not in planner.methods():
            choices = ", ".join(planner.methods())
            raise SourceError(f"method: unknown method {method!r}; choose one of {choices}")
    jobs = [Job(world, method) for world in worlds for method in (chosen or [world.default_method])]
    seen: set[str] = set()
    for job in jobs:
        if job.id in seen:
            raise SourceError(f"{job.world.name}: world given twice")
        seen.add(job.id)
    return jobs


# --- one job, in a worker ---------------------------------------------------------------------


def _error_record(job: Job, message: str) -> dict[str, Any]:
    return {
        "id": job.id,
        "world": job.world.name,
        **job.world.origin(),
        "method": job.method,
        **({"navigator": job.navigator} if job.navigator is not None else {}),
        "status": ERROR,
        "error": message,
        "versions": versions(),
    }


def run_job(
    job: Job,
    timeout: float | None = None,
    runner: Callable[[Scenario, str], Any] | None = None,
    media: RunMedia | None = None,
) -> dict[str, Any]:
    """Run `job` and return its JSON record: ``id``, ``world``, `RunResult.to_json` and the
    ``planner`` settings it planned with (`sim.experiments.recorded.planner_settings`).

    Never raises for a failing run: the record is then ``{"id", "world", "method",
    "status": "error", "error": "<ExceptionType>: <message>", "versions"}``. With `timeout`
    [s], a run still going after that long is stopped by ``SIGALRM`` and recorded as a
    `RunTimeoutError`; this needs the main thread of the process, as in a local worker.
    `runner(scenario, method)` makes the `RunResult` in place of `sim.core.runner.run`.
    With `media`, the run also writes its trace and video (`RunMedia`), which the record
    names as ``trace`` and ``video``.
    """
    try:
        from sim.core.runner import run  # a worker's first import is not part of a run

        scenario = job.world.load()
        files: dict[str, str] = {}
        with _time_limit(timeout):
            if runner is not None:
                result = runner(scenario, job.method)
            elif job.navigator is not None:
                result = run(
                    scenario, navigator=job.navigator,
                    navigator_options=dict(job.navigator_options),
                )  # fmt: skip
            elif media is not None and media.active:
                result, files = run_with_media(scenario, job.method, job.id, media)
            else:
                result = run(scenario, job.method)
        record = {"id": job.id, "world": job.world.name, **job.world.origin()}
        record |= result.to_json()
        record["planner"] = planner_settings(scenario, result.method)
        record |= files
        json.dumps(record, allow_nan=False)  # refuse NaN here, where the job is known
        return record
    except Exception as error:
        return _error_record(job, describe_error(error))


@contextlib.contextmanager
def _time_limit(seconds: float | None):
    """Raise `RunTimeoutError` in the body once it has run for `seconds` of wall time."""
    if seconds is None:
        yield
        return

    def expire(signum: int, frame: object) -> None:
        raise RunTimeoutError(f"the run took longer than the time limit of {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# --- the results file -----------------------------------------------------------------------


def _finished(path: Path, resume: bool) -> dict[str, dict[str, Any]]:
    """Records already in `path` by id, but for errors, which a resumed sweep runs again;
    refuses to mix a new sweep into an old file. The last line of a job is its record."""
    if not path.exists() or path.stat().st_size == 0:
        return {}
    if not resume:
        read_results(path)  # a file that is not a results file is refused as such
        raise SourceError(
            f"{path}: already holds results; pass --resume to complete that sweep, "
            "or choose another --out"
        )
    # The whole file is checked before a torn last line is cut off.
    last = {record["id"]: record for record in read_results(path, repair=True)}
    return {job_id: record for job_id, record in last.items() if record.get("status") != ERROR}


def _same_settings(path: Path, jobs: Sequence[Job], finished: dict[str, dict[str, Any]]) -> None:
    """Refuses to resume into runs made otherwise: another ``--set``, navigator option, robot,
    speed, start or generator than the job's, which its id does not tell apart. Keys an
    older record lacks are not compared."""
    for job in jobs:
        record = finished.get(job.id)
        if record is None:
            continue
        settings = {
            **job.world.origin(),
            "overrides": dict(job.world.overrides),
            "navigator_options": dict(job.navigator_options),
        }
        for key, value in settings.items():
            if key in record and _as_json(record[key]) != _as_json(value):
                raise SourceError(
                    f"{path}: cannot resume: its run {job.id} was made with {key} "
                    f"{_as_json(record[key])}, this sweep's is {_as_json(value)}; resume with "
                    "the command that made it, or choose another --out"
                )


def _as_json(value: Any) -> Any:
    return json.loads(json.dumps(value, default=str))


def _unfinished(jobs: Sequence[Job], finished: dict[str, dict[str, Any]]) -> list[Job]:
    """The jobs without a record in `finished`, in job order; matched by id, since a parallel
    sweep finishes its jobs out of order."""
    return [job for job in jobs if job.id not in finished]


# --- the summary -------------------------------------------------------------------------------


def world_origin(world: SweepWorld) -> dict[str, Any]:
    """What a record keeps of its world beyond its name (`SweepWorld.origin`)."""
    return world.origin()


@dataclass(frozen=True, slots=True)
class MethodSummary:
    """The results of one method.

    Attributes
    ----------
    method : str
        What ran (`run_kind`): the planning method, or the navigator, and the robot with its
        speed when the results hold several.
    runs : int
        Jobs with a result.
    statuses : dict of str to int
        Runs per status: ``arrived``, ``collided``, ``timeout``, ``no_path``, ``error``.
    contacts : int
        Robot-obstacle contacts over all runs.
    arrival_mean, arrival_median, arrival_p95 : float or None
        Arrival time [s] statistics over the arrived runs; None if none arrived.
    length_ratio_mean, length_ratio_max : float or None
        Planned length over `exact`'s planned length on the same world, over the worlds
        where both found a path; None where there are none (or no `exact` runs).
    plan_time_median, plan_time_p95 : float or None
        Planning time [s] over the runs that planned; None if none did.
    nav_metric_mean : float or None
        Mean BARN navigation metric over the runs that have one; None if none has.
    """

    method: str
    runs: int
    statuses: dict[str, int]
    contacts: int
    arrival_mean: float | None
    arrival_median: float | None
    arrival_p95: float | None
    length_ratio_mean: float | None = None
    length_ratio_max: float | None = None
    plan_time_median: float | None = None
    plan_time_p95: float | None = None
    nav_metric_mean: float | None = None

    @property
    def success_rate(self) -> float:
        """Arrived runs over all runs."""
        return self.statuses.get(RunStatus.ARRIVED, 0) / self.runs if self.runs else 0.0

    def rate(self, status: str) -> float:
        """Runs with `status` over all runs."""
        return self.statuses.get(status, 0) / self.runs if self.runs else 0.0


#: The method every planned length is compared with.
REFERENCE_METHOD = "exact"


def world_of(record: dict[str, Any]) -> str:
    """The world a record ran: its ``world``, or its id up to the ``#``."""
    return record.get("world") or record.get("id", "").rpartition("#")[0]


def _reference_key(record: dict[str, Any]) -> tuple[str, Any, Any]:
    # The same world driven by another robot or at another speed is planned for another
    # footprint: its reference is that robot's exact path.
    return (world_of(record), record.get("robot"), record.get("speed"))


def length_ratio_list(records: Sequence[dict[str, Any]]) -> list[float | None]:
    """Each record's planned length over `exact`'s planned length on its world with the same
    robot and speed, in record order; None where there is no such `exact` path or the
    record found none itself. Records with one id (two robots' runs of a job) stay apart.

    Examples
    --------
    >>> rows = [{"world": "w", "method": "exact", "planned_length": 2.0, "robot": "a"},
    ...         {"world": "w", "method": "exact", "planned_length": 4.0, "robot": "b"},
    ...         {"world": "w", "method": "tangent-graph", "planned_length": 5.0, "robot": "b"}]
    >>> length_ratio_list(rows)
    [1.0, 1.0, 1.25]
    """
    reference = {
        _reference_key(r): r["planned_length"]
        for r in records
        if r.get("method") == REFERENCE_METHOD and r.get("planned_length")
    }
    ratios: list[float | None] = []
    for r in records:
        exact = reference.get(_reference_key(r))
        ratios.append(r["planned_length"] / exact if r.get("planned_length") and exact else None)
    return ratios


def length_ratios(records: Iterable[dict[str, Any]]) -> dict[str, float]:
    """Each record's planned length over `exact`'s planned length on its world (with the
    same robot and speed), by id, for the records whose world has an `exact` path and which
    found one themselves (see `length_ratio_list`, which keeps records of one id apart)."""
    records = list(records)
    return {
        r["id"]: ratio
        for r, ratio in zip(records, length_ratio_list(records), strict=True)
        if ratio is not None and "id" in r
    }


def _stats(values: list[float], *quantiles: float) -> list[float | None]:
    if not values:
        return [None] * len(quantiles)
    array = np.asarray(values, dtype=float)
    return [float(np.percentile(array, q)) for q in quantiles]


def run_kind(record: dict[str, Any], with_robot: bool = True) -> str:
    """What ran, as a summary names it: the method (or the navigator, if it is not the
    method's oracle), and with `with_robot` the robot and its speed, when the record names
    them (``exact``, ``replan:exact · jackal 2 m/s``)."""
    method = str(record.get("method", "?"))
    navigator = record.get("navigator")
    label = method if navigator in (None, "", f"oracle:{method}") else str(navigator)
    robot = record.get("robot")
    if with_robot and robot:
        speed = record.get("speed")
        label += f" · {robot}" + (f" {speed:g} m/s" if isinstance(speed, int | float) else "")
    return label


def run_kinds(records: Sequence[dict[str, Any]]) -> list[str]:
    """`run_kind` of each record, naming the robot only when the records hold runs of more
    than one robot or speed, so that those never merge under one method."""
    robots = {(r.get("robot"), r.get("speed")) for r in records if r.get("status") != ERROR}
    return [run_kind(record, with_robot=len(robots) > 1) for record in records]


def summarize(
    records: Iterable[dict[str, Any]], kinds: Sequence[str] | None = None
) -> list[MethodSummary]:
    """One `MethodSummary` per kind of run, in the order they first appear: `kinds`, one
    label per record, or by default `run_kinds` (the method, or navigator, and the robot
    when there are several)."""
    records = list(records)
    labels = run_kinds(records) if kinds is None else list(kinds)
    if len(labels) != len(records):
        raise ValueError(f"kinds: need one per record, got {len(labels)} for {len(records)}")
    by_method: dict[str, list[tuple[dict[str, Any], float | None]]] = {}
    for record, kind, ratio in zip(records, labels, length_ratio_list(records), strict=True):
        by_method.setdefault(kind, []).append((record, ratio))
    summaries = []
    for method, pairs in by_method.items():
        group = [record for record, _ in pairs]
        times = [r["arrival_time"] for r in group if r.get("status") == RunStatus.ARRIVED]
        median, p95 = _stats(times, 50, 95)
        own_ratios = [ratio for _, ratio in pairs if ratio is not None]
        plan_times = [r["plan_time_s"] for r in group if r.get("plan_time_s") is not None]
        metrics = [r["nav_metric"] for r in group if r.get("nav_metric") is not None]
        summaries.append(
            MethodSummary(
                method=method,
                runs=len(group),
                statuses=dict(Counter(r.get("status", ERROR) for r in group)),
                contacts=sum(len(r.get("contacts") or ()) for r in group),
                arrival_mean=float(np.mean(times)) if times else None,
                arrival_median=median,
                arrival_p95=p95,
                length_ratio_mean=float(np.mean(own_ratios)) if own_ratios else None,
                length_ratio_max=max(own_ratios) if own_ratios else None,
                plan_time_median=_stats(plan_times, 50)[0],
                plan_time_p95=_stats(plan_times, 95)[0],
                nav_metric_mean=float(np.mean(metrics)) if metrics else None,
            )
        )
    return summaries


_SUMMARY_STATUSES = (*STATUSES, ERROR)


def _cell(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def summary_table(summaries: Sequence[MethodSummary], *, width: int | None = TABLE_WIDTH) -> str:
    """The summaries as a fixed-width text table, one row per method; the BARN metric's
    column only when some run has it.

    The table fits `width` characters: the least telling columns are left out until it
    does (the success rate, collisions, timeouts, the metric and the medians stay longest,
    and statuses no run had go first), and a last line names them. None shows them all.
    """
    with_metric = any(s.nav_metric_mean is not None for s in summaries)

    def column(head: str, values, group: str = "") -> Column:
        return Column(head, tuple(values), group)

    counts = {
        status: [s.statuses.get(status, 0) for s in summaries] for status in _SUMMARY_STATUSES
    }
    columns = [
        Column("method", tuple(s.method for s in summaries), right=False),
        column("runs", (str(s.runs) for s in summaries)),
        *(column(status, map(str, counts[status])) for status in _SUMMARY_STATUSES),
        column("success", (f"{100 * s.success_rate:.1f}%" for s in summaries)),
        column("contacts", (str(s.contacts) for s in summaries)),
        column("mean", (_cell(s.arrival_mean) for s in summaries), "arrival [s]"),
        column("median", (_cell(s.arrival_median) for s in summaries), "arrival [s]"),
        column("p95", (_cell(s.arrival_p95) for s in summaries), "arrival [s]"),
        column("mean", (_cell(s.length_ratio_mean) for s in summaries), "length/exact"),
        column("max", (_cell(s.length_ratio_max) for s in summaries), "length/exact"),
        column("median", (_milliseconds(s.plan_time_median) for s in summaries), "plan [ms]"),
        column("p95", (_milliseconds(s.plan_time_p95) for s in summaries), "plan [ms]"),
    ]
    if with_metric:
        columns.append(column("metric", (_cell(s.nav_metric_mean) for s in summaries), "nav"))
    index = {
        name: k
        for k, name in enumerate(["method", "runs", *_SUMMARY_STATUSES, "success", "contacts",
                                  "arrival mean", "arrival median", "arrival p95", "length mean",
                                  "length max", "plan median", "plan p95", "metric"])
    }  # fmt: skip
    seen = [status for status in _SUMMARY_STATUSES[1:] if any(counts[status])]
    unseen = [status for status in _SUMMARY_STATUSES[1:] if status not in seen]
    names = ["method", "runs", "success", "collided", "timeout", *seen]
    names += ["metric"] if with_metric else []
    names += ["arrival median", "length mean", "plan median", *unseen, "contacts", "arrived"]
    names += ["arrival mean", "arrival p95", "length max", "plan p95"]
    priority = list(dict.fromkeys(index[name] for name in names if index[name] < len(columns)))
    table, left_out = column_table(columns, width=width, priority=priority, keep=3)
    if left_out:
        heads = ", ".join(f"{c.group} {c.head}".strip() for c in left_out)
        note = f"left out to fit {width} characters: {heads}; --wide shows them"
        table += "".join(line + "\n" for line in textwrap.wrap(note, width or len(note)))
    return table


def _milliseconds(seconds: float | None) -> str:
    return _cell(seconds if seconds is None else 1000 * seconds, 1)


# --- the sweep ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    jobs : int
        Jobs in the job list.
    resumed : int
        Jobs skipped because their result was already in the file.
    records : tuple of dict
        The record of every job, in job-list order (earlier and new ones).
    """

    jobs: int
    resumed: int
    records: tuple[dict[str, Any], ...]

    @property
    def errors(self) -> int:
        """Jobs whose record is an error."""
        return sum(record.get("status") == ERROR for record in self.records)

    def summary(self) -> list[MethodSummary]:
        return summarize(self.records)


def sweep(
    jobs: Sequence[Job],
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool | None = None,
    run_timeout: float | None = None,
    check: Callable[[dict[str, Any]], None] | None = None,
    runner: Callable[[Scenario, str], Any] | None = None,
    media: RunMedia | None = None,
    command: str | None = None,
) -> SweepReport:
    """Run `jobs` and append one JSON line per result to `out` as each finishes.

    Parameters
    ----------
    jobs : sequence of Job
        The job list, from `make_jobs`.
    out : str or path-like
        JSON Lines results file. Each line is flushed as soon as its run finishes, so a
        killed sweep keeps everything it finished.
    workers : int, optional
        Local worker processes, each with its own PyBullet client; default
        ``os.cpu_count()``. Ignored with `scheduler`. They are spawned, so they import the
        main module: a script must call `sweep` under ``if __name__ == "__main__":``.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``) whose workers run the jobs instead.
        The workers need this package installed, and one thread each.
    resume : bool
        Skip the jobs whose id is already in `out` with a result that is not an error, after
        dropping a truncated last line; the jobs recorded as errors run again, and their new
        line follows the old one. Without it, a non-empty `out` is refused.
    progress : bool or None
        Show a progress bar with an ETA on stderr; None (the default) shows it only when
        stderr is a terminal, so that a CI log gets no carriage returns.
    run_timeout : float, optional
        Time limit [s] of one run on a local worker; a run stopped by it is recorded as an
        error (``RunTimeoutError``), which `resume` retries. Not with `scheduler`.
    check : callable, optional
        ``check(record)`` raises `ValueError` for a record that may not be written (nor
        resumed from): the sweep then stops, with every line before it kept.
    runner : callable, optional
        ``runner(scenario, method)`` returns each job's `RunResult` in place of
        `sim.core.runner.run`, such as a policy's (`sim.gym.PolicyRunner`); it is pickled
        to the workers.
    media : RunMedia, optional
        Folders into which each run writes its trace and its video, which its line names
        (``trace``, ``video``) relative to the folder of `out`. With `scheduler`, the
        folders must be ones the workers can write.
    command : str, optional
        The command line that started the sweep, recorded in each new line as ``command``;
        each line also records the ``date`` it was written (UTC, ISO 8601).

    Returns
    -------
    SweepReport

    Raises
    ------
    SourceError
        If `out` holds results and `resume` is false or cannot be read, if two jobs share
        an id, if `workers` < 1, or if `run_timeout` is not > 0 or comes with `scheduler`.
    SweepError
        If `out` cannot be written, dask is missing or the scheduler cannot be reached.
    """
    if workers is None:
        workers = os.cpu_count() or 1
    if not is_integer_at_least(workers, 1):
        raise SourceError(f"workers: must be an integer >= 1, got {workers!r}")
    if run_timeout is not None:
        number = is_number(run_timeout)
        if not (number and 0 < run_timeout < float("inf")):
            raise SourceError(f"run timeout: must be a number of seconds > 0, got {run_timeout!r}")
        if scheduler is not None:
            raise SourceError("run timeout: applies to local workers only, not to --scheduler")
    if len({job.id for job in jobs}) < len(jobs):
        raise SourceError("jobs: two jobs have one id; build the job list with make_jobs")
    path = Path(out)
    finished = _finished(path, resume)
    if check is not None:
        for record in finished.values():
            try:
                check(record)
            except ValueError as error:
                raise SourceError(f"{path}: cannot resume from it: {error}") from error
    _same_settings(path, jobs, finished)
    todo = _unfinished(jobs, finished)
    new: dict[str, dict[str, Any]] = {}
    statuses: Counter[str] = Counter(
        finished[job.id].get("status", ERROR) for job in jobs if job.id in finished
    )
    created = not path.exists()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle = open(path, "a", encoding="utf-8")  # noqa: SIM115 (closed below)
    except OSError as error:
        raise SweepError(f"cannot write {path}: {error.strerror}") from error
    try:
        with (
            handle,
            tqdm(
                total=len(jobs),
                initial=len(jobs) - len(todo),
                unit="run",
                desc="sweep",
                file=sys.stderr,
                disable=None if progress is None else not progress,
                dynamic_ncols=True,
            ) as bar,
        ):

            def record(result: dict[str, Any]) -> None:
                result = stamped(result, command)
                if check is not None:
                    try:
                        check(result)
                    except ValueError as error:
                        raise SweepError(f"{path}: {error}") from error
                try:
                    handle.write(json.dumps(result, allow_nan=False) + "\n")
                    handle.flush()
                except OSError as error:
                    raise SweepError(f"cannot write {path}: {error.strerror}") from error
                new[result["id"]] = result
                statuses[result["status"]] += 1
                bar.set_postfix_str(
                    ", ".join(f"{k} {n}" for k, n in statuses.items()), refresh=False
                )
                bar.update()

            executor = Executor(workers, scheduler, failed=_error_record, key=lambda job: job.id)
            if media is not None:
                media = dataclasses.replace(media, relative_to=os.fspath(path.resolve().parent))
            work = functools.partial(run_job, timeout=run_timeout, runner=runner, media=media)
            try:
                execute(work, todo, lambda index, result: record(result), executor)
            except ExecutionError as error:
                raise SweepError(str(error)) from error
    except BaseException:
        # A sweep that fails before its first result (a scheduler out of reach) leaves no
        # empty results file behind.
        if created and not new:
            with contextlib.suppress(OSError):
                path.unlink()
        raise
    records = tuple(finished.get(job.id) or new[job.id] for job in jobs)
    return SweepReport(jobs=len(jobs), resumed=len(jobs) - len(todo), records=records)
