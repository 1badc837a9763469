"""The paper's comparison of planners over target locations (Fig. 8): every method of a
scenario's ``[compare]`` table planned, and driven in the simulation, to every target."""

from __future__ import annotations

import csv
import io
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import planner
from planner.checks import is_integer_at_least
from planner.trajectory import Trajectory
from sim.core.limits import drive_warnings, planned_reference
from sim.core.scenario import Scenario, ScenarioError
from sim.core.status import STATUSES as RUN_STATUSES
from sim.core.status import RunStatus
from sim.experiments.executor import Executor, execute

__all__ = [
    "CSV_COLUMNS",
    "PAPER_METHODS",
    "STATUSES",
    "Comparison",
    "ComparisonRow",
    "PaperFinding",
    "compare",
    "findings_markdown",
    "paper_findings",
]

#: The paper's two algorithms, as (tangent visibility graph, its shortest-distance modification).
PAPER_METHODS: tuple[str, str] = ("tangent-graph", "shortest-distance")

#: A row's status: the run's (see `sim.core.status.RunStatus`), or ``planned`` for a path that was
#: found but not simulated.
STATUSES: tuple[str, ...] = (*RUN_STATUSES, "planned")

#: Header of ``comparison.csv``, one row per target and method; units are in the names.
CSV_COLUMNS: tuple[str, ...] = (
    "target",
    "x_m",
    "y_m",
    "method",
    "status",
    "path_length_m",
    "arrival_time_s",
    "ideal_time_s",
    "tree_paths",
    "tree_nodes",
    "tree_edges",
    "plan_time_s",
    "contacts",
)


@dataclass(frozen=True, slots=True)
class ComparisonRow:
    """One method planned, and driven, to one target.

    Attributes
    ----------
    target : int
        Number of the target, counting from 1 in the order of ``compare.targets``.
    position : tuple of float
        The target (x, y) [m].
    method : str
        Planning method.
    status : str
        One of `STATUSES`.
    path_length : float or None
        Length [m] of the planned path; None if no path was found.
    arrival_time : float or None
        Simulated time [s] at which the robot arrived; None unless ``arrived``.
    ideal_time : float or None
        Time [s] the controller's speed profile takes along the path; None if not simulated.
    tree_paths, tree_nodes, tree_edges : int
        Size of the searched tree: start-to-goal paths, nodes and edges.
    plan_time : float
        Planning time [s], the fastest of the comparison's repeats.
    contacts : int or None
        Robot-obstacle contacts in the run; None if not simulated.
    trajectory : planner.Trajectory or None
        The planned path, for drawing; None if no path was found.
    warnings : tuple of str
        Limits that cut what the scenario asks of the robot on this path (see
        `sim.core.limits.drive_warnings`): the run's, or, not simulated, the plan's.
    cruise_speed : float or None
        The cruise speed [m/s] driven: ``robot.speed``, or less where the wheels cap it;
        None if no path was found.
    """

    target: int
    position: tuple[float, float]
    method: str
    status: str
    path_length: float | None
    arrival_time: float | None
    ideal_time: float | None
    tree_paths: int
    tree_nodes: int
    tree_edges: int
    plan_time: float
    contacts: int | None
    trajectory: Trajectory | None
    warnings: tuple[str, ...] = ()
    cruise_speed: float | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: must be one of {', '.join(STATUSES)}, got {self.status!r}")

    def csv_values(self) -> tuple[object, ...]:
        """The row's values in the order of `CSV_COLUMNS`; None for a missing value."""
        return (
            self.target,
            *self.position,
            self.method,
            self.status,
            self.path_length,
            self.arrival_time,
            self.ideal_time,
            self.tree_paths,
            self.tree_nodes,
            self.tree_edges,
            self.plan_time,
            self.contacts,
        )


@dataclass(frozen=True, slots=True)
class PaperFinding:
    """The paper's findings at one target, `tangent-graph` against `shortest-distance`.

    Attributes
    ----------
    target : int
        Number of the target, counting from 1.
    shorter_path : bool
        tangent-graph's path is no longer than shortest-distance's.
    earlier_arrival : bool or None
        tangent-graph's robot arrived no later than shortest-distance's; None unless both
        were simulated and arrived.
    fewer_paths, fewer_nodes : bool
        shortest-distance's tree has fewer start-to-goal paths, fewer nodes.
    """

    target: int
    shorter_path: bool
    earlier_arrival: bool | None
    fewer_paths: bool
    fewer_nodes: bool


@dataclass(frozen=True, slots=True)
class Comparison:
    """The result of `compare`: one row per target and method, targets first.

    Attributes
    ----------
    scenario : Scenario
        The compared scenario (its own goal is not one of the targets unless listed).
    targets : tuple of tuple of float
        The target positions (x, y) [m], in order; target number ``i`` is ``targets[i - 1]``.
    methods : tuple of str
        The methods, in the order of the rows.
    rows : tuple of ComparisonRow
        For each target in turn, one row per method.
    simulated : bool
        Whether the robot was driven; without it there are no arrival or ideal times.
    """

    scenario: Scenario
    targets: tuple[tuple[float, float], ...]
    methods: tuple[str, ...]
    rows: tuple[ComparisonRow, ...]
    simulated: bool

    @property
    def cruise_speed(self) -> float:
        """The cruise speed [m/s] the robot drives: the scenario's, or less where the wheels
        cap it (the same on every path)."""
        speeds = [row.cruise_speed for row in self.rows if row.cruise_speed is not None]
        return min(speeds) if speeds else self.scenario.robot.speed

    def row(self, target: int, method: str) -> ComparisonRow:
        """The row of `method` at target number `target` (from 1).

        Raises
        ------
        KeyError
            If there is no such row.
        """
        for row in self.rows:
            if row.target == target and row.method == method:
                return row
        raise KeyError(f"no row for target {target} and method {method!r}")

    def to_csv(self) -> str:
        """The rows as CSV with the header `CSV_COLUMNS`; missing values are empty and
        floats are written in full (``repr``) precision."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for row in self.rows:
            writer.writerow("" if value is None else value for value in row.csv_values())
        return buffer.getvalue()

    def to_markdown(self) -> str:
        """The rows as a Markdown table: lengths in m, times in s, planning time in ms."""
        header = (
            "| Target | x [m] | y [m] | Method | Path [m] | Arrival [s] | Ideal [s] "
            "| Paths | Nodes | Plan [ms] | Status |"
        )
        lines = [header, "|" + " --- |" * (header.count("|") - 1)]
        for row in self.rows:
            cells = (
                f"T{row.target}",
                f"{row.position[0]:g}",
                f"{row.position[1]:g}",
                row.method,
                _fixed(row.path_length, 4),
                _fixed(row.arrival_time, 3),
                _fixed(row.ideal_time, 3),
                str(row.tree_paths),
                str(row.tree_nodes),
                f"{row.plan_time * 1e3:.2f}",
                row.status,
            )
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"


def _fixed(value: float | None, digits: int) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def paper_findings(comparison: Comparison) -> tuple[PaperFinding, ...]:
    """The paper's findings at each target of `comparison` (§V, Fig. 8).

    At every target the paper finds tangent-graph's path no longer, and its arrival no later,
    than shortest-distance's, and shortest-distance's tree of paths smaller.

    Parameters
    ----------
    comparison : Comparison
        A comparison that holds both of `PAPER_METHODS`.

    Returns
    -------
    tuple of PaperFinding
        One per target, in order.

    Raises
    ------
    ValueError
        If the comparison lacks one of `PAPER_METHODS`.
    """
    missing = [m for m in PAPER_METHODS if m not in comparison.methods]
    if missing:
        raise ValueError(f"the comparison has no {missing[0]!r} rows")
    findings = []
    for target in range(1, len(comparison.targets) + 1):
        graph, modified = (comparison.row(target, m) for m in PAPER_METHODS)
        earlier = None
        if graph.arrival_time is not None and modified.arrival_time is not None:
            earlier = graph.arrival_time <= modified.arrival_time
        findings.append(
            PaperFinding(
                target=target,
                shorter_path=_length(graph) <= _length(modified),
                earlier_arrival=earlier,
                fewer_paths=modified.tree_paths < graph.tree_paths,
                fewer_nodes=modified.tree_nodes < graph.tree_nodes,
            )
        )
    return tuple(findings)


def _length(row: ComparisonRow) -> float:
    return math.inf if row.path_length is None else row.path_length


def compare(
    scenario: Scenario,
    methods: Sequence[str] | None = None,
    *,
    simulate: bool = True,
    repeats: int = 3,
    progress: bool = False,
    executor: Executor | None = None,
) -> Comparison:
    """Plan every method to every target of `scenario`'s ``[compare]`` table, and drive it.

    Each target replaces the scenario's goal (`Scenario.with_goal`); everything else (start,
    obstacles, planner options, speed, physics) stays as the scenario says.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a ``[compare]`` table.
    methods : sequence of str, optional
        The methods to compare, in order; default ``compare.methods``. A repeated name counts
        once.
    simulate : bool
        Drive each path in the PyBullet simulation (`sim.core.runner.run`) for the arrival and
        ideal times; without it only the plans are compared.
    repeats : int
        Plan each target and method this many times and report the fastest planning time
        [s], so that one-off costs of the first call do not count; the plans are identical.
    progress : bool
        Show a progress bar on stderr (when it is a terminal).
    executor : sim.experiments.executor.Executor, optional
        Where the rows run: default one after the other in this process.

    Returns
    -------
    Comparison

    Raises
    ------
    ScenarioError
        If the scenario has no ``[compare]`` table, or its robot's URDF cannot be read.
    planner.PlannerError
        If a method is unknown.
    ValueError
        If `repeats` is less than 1.

    Examples
    --------
    One disk across the line to the goal: each method goes around it on either side.

    >>> from sim.core.scenario import parse_scenario
    >>> data = {"robot": {"start": [0, 0], "radius": 0.15}, "goal": {"position": [4, 0]},
    ...         "obstacles": [{"center": [2, 0.1], "radius": 0.5}],
    ...         "compare": {"targets": [[4, 0], [4, 1]]}}
    >>> comparison = compare(parse_scenario(data, "world.toml"), simulate=False)
    >>> comparison.methods
    ('tangent-graph', 'shortest-distance', 'exact')
    >>> [(r.target, round(r.path_length, 3), r.tree_paths, r.status)
    ...  for r in comparison.rows if r.method == "shortest-distance"]
    [(1, 4.31, 2, 'planned'), (2, 4.217, 2, 'planned')]
    """
    spec = scenario.compare
    if spec is None:
        raise ScenarioError(
            str(scenario.path),
            "compare",
            "missing table: add [compare] with targets = [[x, y], ...] to compare methods",
        )
    chosen = tuple(dict.fromkeys(spec.methods if methods is None else methods))
    if not chosen:
        raise planner.PlannerError("no method to compare")
    for method in chosen:
        planner.method_options(method)
    if not is_integer_at_least(repeats, 1):
        raise ValueError(f"repeats: must be an integer >= 1, got {repeats!r}")
    tasks = [
        _RowTask(scenario.with_goal(position), number, method, repeats, simulate)
        for number, position in enumerate(spec.targets, start=1)
        for method in chosen
    ]
    rows: list[ComparisonRow | None] = [None] * len(tasks)
    from tqdm import tqdm

    with tqdm(
        total=len(tasks),
        desc=f"compare {scenario.name}",
        unit="run" if simulate else "plan",
        disable=None if progress else True,
        file=sys.stderr,
    ) as bar:

        def record(index: int, row: ComparisonRow) -> None:
            rows[index] = row
            bar.update()

        execute(_compare_row, tasks, record, executor)
    return Comparison(
        scenario=scenario,
        targets=spec.targets,
        methods=chosen,
        rows=tuple(row for row in rows if row is not None),
        simulated=simulate,
    )


@dataclass(frozen=True, slots=True)
class _RowTask:
    """One row of a comparison: `method` planned (`repeats` times) to target `number` of
    `scenario`, whose goal is that target, and driven if `simulate`."""

    scenario: Scenario
    number: int
    method: str
    repeats: int
    simulate: bool


def _compare_row(task: _RowTask) -> ComparisonRow:
    scenario, method = task.scenario, task.method
    problem = scenario.problem(scenario.robot_radius())
    options = scenario.planner.options_for(method)
    plan = planner.plan(problem, method, **options)
    plan_time = plan.plan_time
    for _ in range(1, task.repeats):
        plan_time = min(plan_time, planner.plan(problem, method, **options).plan_time)
    counts = plan.tree.counts()
    status = "planned" if plan.found else RunStatus.NO_PATH.value
    arrival = ideal = contacts = cruise = None
    warnings: tuple[str, ...] = ()
    if plan.trajectory is not None:
        scenario.check_reference_size(plan.trajectory)
    planned = planned_reference(scenario, plan)
    if planned is not None:
        geometry, reference = planned
        warnings = drive_warnings(scenario, geometry, reference, scenario.sim.max_time)
        cruise = reference.profile.cruise_speed
    if task.simulate:
        # pybullet is imported only when a robot is driven.
        from sim.core.runner import run

        result = run(scenario, plan=plan)
        status, arrival, ideal = result.status, result.arrival_time, result.ideal_time
        contacts = len(result.contacts)
        warnings = result.warnings
    return ComparisonRow(
        target=task.number,
        position=problem.goal,
        method=method,
        status=status,
        path_length=plan.length if plan.found else None,
        arrival_time=arrival,
        ideal_time=ideal,
        tree_paths=counts["paths"],
        tree_nodes=counts["nodes"],
        tree_edges=counts["edges"],
        plan_time=plan_time,
        contacts=contacts,
        trajectory=plan.trajectory,
        warnings=warnings,
        cruise_speed=cruise,
    )


def findings_markdown(findings) -> str:
    """The paper's findings per target (`PaperFinding`) as a Markdown table."""

    def mark(value: bool | None) -> str:
        return "–" if value is None else ("yes" if value else "**no**")

    lines = [
        "| Target | TG path ≤ SD | TG arrival ≤ SD | SD fewer paths | SD fewer nodes |",
        "| --- | --- | --- | --- | --- |",
    ]
    for finding in findings:
        cells = (
            f"T{finding.target}",
            mark(finding.shorter_path),
            mark(finding.earlier_arrival),
            mark(finding.fewer_paths),
            mark(finding.fewer_nodes),
        )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
