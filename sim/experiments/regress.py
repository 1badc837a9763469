"""Regression of arrival times: run scenarios with their methods and compare status, arrival
time and contact count against a baseline file, one verdict per scenario and method."""

from __future__ import annotations

import json
import math
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from planner.checks import is_integer_at_least
from sim.core.fields import FieldError, is_number
from sim.core.output import atomic_write_text
from sim.core.scenario import Scenario, ScenarioError, load_scenario
from sim.core.status import STATUSES, RunStatus
from sim.core.text import plural, text_table
from sim.errors import InputFileError
from sim.experiments.executor import Executor, execute
from sim.versions import DISTRIBUTION
from sim.versions import versions as _all_versions

__all__ = [
    "BASELINE_FORMAT",
    "DEFAULT_REL_TOL",
    "FAILING_VERDICTS",
    "Baseline",
    "BaselineError",
    "Case",
    "Outcome",
    "Row",
    "Verdict",
    "baseline_json",
    "cases_for",
    "compare_with_baseline",
    "junit_xml",
    "methods_of",
    "read_baseline",
    "run_cases",
    "scenario_files",
    "stale_keys",
    "summary",
    "table",
    "updated_baseline",
    "version_differences",
    "versions",
    "write_baseline",
]

#: Version of the baseline file's layout.
BASELINE_FORMAT = 1

#: Default tolerance on the relative change of arrival time: 2 % (a run is deterministic on
#: one set of versions; the slack absorbs the drift of another pybullet or numpy).
DEFAULT_REL_TOL = 0.02


class Verdict(StrEnum):
    """What a run says against its baseline."""

    OK = "ok"
    SLOWER = "slower"
    NEW_CONTACT = "new contact"
    NOT_ARRIVING = "not arriving"
    NOT_IN_BASELINE = "not in baseline"
    IMPROVED = "improved"
    CHANGED = "changed"


#: Verdicts that fail the check; every other verdict (``ok``, ``improved``, ``changed``) passes.
FAILING_VERDICTS: tuple[Verdict, ...] = (
    Verdict.SLOWER, Verdict.NEW_CONTACT, Verdict.NOT_ARRIVING, Verdict.NOT_IN_BASELINE,
)  # fmt: skip


class BaselineError(InputFileError):
    """A baseline file that cannot be used (see `sim.errors.InputFileError`), such as
    ``runs["paper/compare.toml"]["exact"].contacts`` holding a negative count."""


# --- what is compared ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Outcome:
    """What a baseline records of one run: the part of a `sim.core.runner.RunResult` that is
    compared.

    Attributes
    ----------
    status : str
        ``arrived``, ``collided``, ``timeout`` or ``no_path``.
    arrival_time : float or None
        Simulated time [s] of arrival; None unless ``arrived``.
    contacts : int
        Number of robot-obstacle contacts.
    """

    status: str
    arrival_time: float | None
    contacts: int

    @property
    def arrived(self) -> bool:
        return self.status == RunStatus.ARRIVED

    @classmethod
    def of(cls, result: Any) -> Outcome:
        """The outcome of the `sim.core.runner.RunResult` `result`."""
        return cls(result.status, result.arrival_time, len(result.contacts))

    def to_json(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "arrival_time": self.arrival_time,
            "contacts": self.contacts,
        }


#: A baseline entry's key: scenario key (its path relative to the baseline's folder) and method.
Key = tuple[str, str]


@dataclass(frozen=True, slots=True)
class Baseline:
    """Recorded outcomes and the versions they were recorded with.

    Attributes
    ----------
    outcomes : dict
        `Outcome` by (scenario key, method). A scenario key is the scenario file's path
        relative to the baseline file's folder, with ``/`` separators, so it stays the same
        whatever folder the command runs from.
    made_with : dict
        Versions of python, numpy and pybullet, by name.
    """

    outcomes: dict[Key, Outcome] = field(default_factory=dict)
    made_with: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Case:
    """One run to check: a scenario file and one of its methods.

    Attributes
    ----------
    key : str
        The scenario's path relative to the baseline's folder, ``/``-separated.
    method : str
        Planning method.
    scenario : sim.core.scenario.Scenario
        The loaded scenario.
    """

    key: str
    method: str
    scenario: Scenario


@dataclass(frozen=True, slots=True)
class Row:
    """The verdict on one run.

    Attributes
    ----------
    key, method : str
        The run's scenario key and method.
    baseline : Outcome or None
        What the baseline recorded; None if it has no entry.
    outcome : Outcome
        What this run gave.
    change : float or None
        Relative change of arrival time, ``new / baseline - 1``; None unless both arrived.
    verdict : Verdict
        ``ok``, ``improved`` (faster beyond the tolerance, or arriving where the baseline did
        not), ``changed`` (another non-arriving status), or one of `FAILING_VERDICTS`.
    cause : str
        The verdict in words, naming what changed; ``""`` for ``ok``.
    wall_time : float
        Wall-clock time [s] of the simulation.
    """

    key: str
    method: str
    baseline: Outcome | None
    outcome: Outcome
    change: float | None
    verdict: Verdict
    cause: str
    wall_time: float

    @property
    def failed(self) -> bool:
        return self.verdict in FAILING_VERDICTS


# --- which runs ------------------------------------------------------------------------------


def methods_of(scenario: Scenario) -> tuple[str, ...]:
    """The methods a scenario is checked with: those of its ``[compare]`` table if it has one,
    else its own ``planner.method``.

    A ``[compare]`` table's targets are not expanded: the runs use the scenario's own goal.
    """
    if scenario.compare is not None:
        return scenario.compare.methods
    return (scenario.planner.method,)


def scenario_files(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The scenario files named by `paths`: files as given, folders searched recursively for
    ``*.toml``; sorted, each once.

    Raises
    ------
    ScenarioError
        If a path does not exist, or a folder holds no ``*.toml``.
    """
    found: dict[Path, Path] = {}
    for given in paths:
        path = Path(given)
        if path.is_dir():
            inside = sorted(path.rglob("*.toml"))
            if not inside:
                raise ScenarioError(os.fspath(given), None, "folder holds no *.toml scenario")
            candidates = inside
        elif path.exists():
            candidates = [path]
        else:
            raise ScenarioError(os.fspath(given), None, "no such file or folder")
        for candidate in candidates:
            found.setdefault(candidate.resolve(), candidate)
    return sorted(found.values(), key=lambda p: p.as_posix())


def _key(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path.resolve(), root.resolve())).as_posix()


def cases_for(paths: Iterable[str | os.PathLike[str]], root: str | os.PathLike[str]) -> list[Case]:
    """Load the scenario files `paths` and list their runs (see `methods_of`).

    Parameters
    ----------
    paths : iterable of str or path-like
        Scenario files or folders (see `scenario_files`).
    root : str or path-like
        The baseline's folder: scenario keys are paths relative to it.

    Returns
    -------
    list of Case
        By scenario key, then in the order of the scenario's methods.

    Raises
    ------
    ScenarioError
        If a path does not exist or a scenario file is invalid; nothing has been run then.
    """
    root = Path(root)
    cases = [
        Case(_key(path, root), method, scenario)
        for path in scenario_files(paths)
        for scenario in (load_scenario(path),)
        for method in methods_of(scenario)
    ]
    return sorted(cases, key=lambda case: case.key)


def run_cases(
    cases: Sequence[Case], progress: bool = True, executor: Executor | None = None
) -> list[Any]:
    """Simulate every case on `executor` (default: one after the other in this process);
    `progress` shows a bar on stderr (on a terminal only).

    Returns
    -------
    list of sim.core.runner.RunResult
        In the order of `cases`.
    """
    from tqdm import tqdm

    results: list[Any] = [None] * len(cases)
    with tqdm(
        total=len(cases), desc="regress", unit="run", file=sys.stderr,
        disable=None if progress else True,
    ) as bar:  # fmt: skip

        def record(index: int, result: Any) -> None:
            results[index] = result
            case = cases[index]
            bar.set_postfix_str(f"{case.key} {case.method}", refresh=False)
            bar.update()

        execute(_run_case, cases, record, executor)
    return results


def _run_case(case: Case) -> Any:
    from sim.core.runner import run

    return run(case.scenario, case.method)


# --- verdicts --------------------------------------------------------------------------------


def _verdict(
    baseline: Outcome | None, outcome: Outcome, contacts: Sequence[Any], rel_tol: float
) -> tuple[Verdict, str, float | None]:
    """(verdict, cause, relative change) of `outcome`, whose contacts are `contacts`, against
    `baseline`."""
    if baseline is None:
        return Verdict.NOT_IN_BASELINE, "not in the baseline (record it with --update)", None
    if outcome.contacts > baseline.contacts:
        first = contacts[0]
        return (
            Verdict.NEW_CONTACT,
            f"new contact: {outcome.contacts} (baseline {baseline.contacts}), first with "
            f"obstacle {first.obstacle} at {first.time:.3f} s",
            None,
        )
    if baseline.arrived and not outcome.arrived:
        return Verdict.NOT_ARRIVING, f"no longer arrives: {outcome.status}", None
    if not baseline.arrived:
        if outcome.arrived:
            return Verdict.IMPROVED, f"arrives now (baseline {baseline.status})", None
        if outcome.status != baseline.status:
            return Verdict.CHANGED, f"{outcome.status} (baseline {baseline.status})", None
        return Verdict.OK, "", None
    change = _relative_change(baseline.arrival_time, outcome.arrival_time)
    if change > rel_tol:
        return Verdict.SLOWER, f"slower by {change:.1%} (tolerance {rel_tol:.1%})", change
    if change < -rel_tol:
        return Verdict.IMPROVED, f"faster by {-change:.1%}", change
    return Verdict.OK, "", change


def _relative_change(baseline: float, new: float) -> float:
    if baseline > 0:
        return new / baseline - 1.0
    # A robot that started at its goal: any later arrival is infinitely slower.
    return 0.0 if new <= baseline else math.inf


def compare_with_baseline(
    cases: Sequence[Case], results: Sequence[Any], baseline: Baseline, rel_tol: float
) -> list[Row]:
    """The verdict on each run against `baseline`.

    Parameters
    ----------
    cases : sequence of Case
        The runs.
    results : sequence of sim.core.runner.RunResult
        Their results, in the same order.
    baseline : Baseline
        What they are compared against.
    rel_tol : float
        Largest relative increase of arrival time that is not a regression (0.02 is 2 %);
        a decrease beyond it is an improvement.

    Returns
    -------
    list of Row
        In the order of `cases`. A run fails if it is slower beyond `rel_tol`, touches more
        obstacles than recorded, no longer arrives, or has no baseline entry.

    Raises
    ------
    ValueError
        If `rel_tol` is negative or not finite, or the lengths differ.
    """
    if not (math.isfinite(rel_tol) and rel_tol >= 0):
        raise ValueError(f"rel_tol: must be finite and >= 0, got {rel_tol}")
    if len(cases) != len(results):
        raise ValueError(f"results: {len(results)} for {len(cases)} cases")
    rows = []
    for case, result in zip(cases, results, strict=True):
        recorded = baseline.outcomes.get((case.key, case.method))
        outcome = Outcome.of(result)
        verdict, cause, change = _verdict(recorded, outcome, result.contacts, rel_tol)
        rows.append(
            Row(
                key=case.key,
                method=case.method,
                baseline=recorded,
                outcome=outcome,
                change=change,
                verdict=verdict,
                cause=cause,
                wall_time=result.wall_time,
            )
        )
    return rows


def stale_keys(
    baseline: Baseline, cases: Sequence[Case], root: str | os.PathLike[str]
) -> list[Key]:
    """Baseline entries that no run checks although they should: a scenario file that no
    longer exists, or a method its checked file no longer runs."""
    checked = {(case.key, case.method) for case in cases}
    files = {case.key for case in cases}
    return sorted(
        key
        for key in baseline.outcomes
        if key not in checked and (key[0] in files or not (Path(root) / key[0]).is_file())
    )


def updated_baseline(
    baseline: Baseline, cases: Sequence[Case], results: Sequence[Any], root: str | os.PathLike[str]
) -> Baseline:
    """`baseline` with the entries of every scenario file in `cases` replaced by `results`.

    Entries of scenario files that were not run are kept if the file still exists under
    `root` (the baseline's folder), and dropped otherwise; the versions are this process's.
    """
    files = {case.key for case in cases}
    kept = {
        key: outcome
        for key, outcome in baseline.outcomes.items()
        if key[0] not in files and (Path(root) / key[0]).is_file()
    }
    fresh = {
        (case.key, case.method): Outcome.of(result)
        for case, result in zip(cases, results, strict=True)
    }
    return Baseline({**kept, **fresh}, versions())


# --- versions --------------------------------------------------------------------------------


def versions() -> dict[str, str]:
    """Versions of python, numpy and pybullet in this process: those of `sim.versions` but
    the testbed's own, whose changes are what a baseline is there to judge.

    Examples
    --------
    >>> sorted(versions())
    ['numpy', 'pybullet', 'python']
    """
    return {name: value for name, value in _all_versions().items() if name != DISTRIBUTION}


def version_differences(made_with: Mapping[str, str], current: Mapping[str, str]) -> list[str]:
    """Each package whose version differs, as ``"numpy 1.26.4 -> 2.0.0"``.

    Examples
    --------
    >>> version_differences({"numpy": "1.26.4", "python": "3.11.9"},
    ...                     {"numpy": "2.0.0", "python": "3.11.9"})
    ['numpy 1.26.4 -> 2.0.0']
    """
    names = sorted(set(made_with) | set(current))
    return [
        f"{name} {made_with.get(name, 'unrecorded')} -> {current.get(name, 'not installed')}"
        for name in names
        if made_with.get(name) != current.get(name)
    ]


# --- the baseline file -----------------------------------------------------------------------


def baseline_json(baseline: Baseline) -> str:
    """The text of a baseline file: keys sorted, two-space indent, a final newline, so that
    a change reads as a small diff."""
    runs: dict[str, dict[str, Any]] = {}
    for (key, method), outcome in baseline.outcomes.items():
        runs.setdefault(key, {})[method] = outcome.to_json()
    document = {"format": BASELINE_FORMAT, "made_with": dict(baseline.made_with), "runs": runs}
    return json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_baseline(path: str | os.PathLike[str], baseline: Baseline) -> None:
    """Write `baseline` to `path` whole or not at all (see `baseline_json`).

    Raises
    ------
    sim.errors.OutputError
        If the file cannot be written.
    """
    atomic_write_text(path, baseline_json(baseline))


def read_baseline(path: str | os.PathLike[str]) -> Baseline:
    """Read and validate the baseline file at `path`.

    Raises
    ------
    BaselineError
        If the file cannot be read, is not JSON, or an entry is malformed; the message names
        the file, the entry and the problem.
    """
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as handle:
            document = json.load(handle)
    except FileNotFoundError as err:
        raise BaselineError(
            source, None, "file not found (record one with 'testbed regress --update')"
        ) from err
    except OSError as err:
        raise BaselineError(source, None, f"cannot read: {err.strerror}") from err
    except UnicodeDecodeError as err:
        raise BaselineError(source, None, f"not UTF-8 text: {err.reason}") from err
    except json.JSONDecodeError as err:
        raise BaselineError(
            source, f"line {err.lineno}, column {err.colno}", f"invalid JSON: {err.msg}"
        ) from err
    return _parse_baseline(document, source)


def _parse_baseline(document: Any, source: str) -> Baseline:
    def invalid(where: str | None, reason: str) -> BaselineError:
        return BaselineError(source, where, reason)

    if not isinstance(document, dict):
        raise invalid(None, f"must be a JSON object, got {type(document).__name__}")
    unknown = sorted(set(document) - {"format", "made_with", "runs"})
    if unknown:
        raise invalid(unknown[0], "unknown key (expected format, made_with, runs)")
    if document.get("format") != BASELINE_FORMAT:
        raise invalid("format", f"must be {BASELINE_FORMAT}, got {document.get('format')!r}")
    made_with = document.get("made_with", {})
    if not isinstance(made_with, dict) or not all(
        isinstance(value, str) for value in made_with.values()
    ):
        raise invalid("made_with", "must map package names to version strings")
    runs = document.get("runs")
    if not isinstance(runs, dict):
        raise invalid("runs", "must be an object of scenario keys")
    outcomes: dict[Key, Outcome] = {}
    for key, methods in runs.items():
        if not isinstance(methods, dict):
            raise invalid(f"runs[{key!r}]", "must be an object of methods")
        for method, entry in methods.items():
            where = f"runs[{key!r}][{method!r}]"
            try:
                outcomes[(key, method)] = _parse_outcome(entry)
            except FieldError as err:
                raise invalid(f"{where}{err.field}", err.reason) from None
    return Baseline(outcomes, dict(made_with))


def _parse_outcome(entry: Any) -> Outcome:
    if not isinstance(entry, dict):
        raise FieldError("", "must be an object with status, arrival_time and contacts")
    unknown = sorted(set(entry) - {"status", "arrival_time", "contacts"})
    if unknown:
        raise FieldError(f".{unknown[0]}", "unknown key")
    status = entry.get("status")
    if status not in STATUSES:
        raise FieldError(".status", f"must be one of {', '.join(STATUSES)}, got {status!r}")
    arrival = entry.get("arrival_time")
    if status == RunStatus.ARRIVED:
        if not is_number(arrival) or not (math.isfinite(arrival) and arrival >= 0):
            raise FieldError(".arrival_time", f"must be a number >= 0, got {arrival!r}")
        arrival = float(arrival)
    elif arrival is not None:
        raise FieldError(".arrival_time", f"must be null for status {status}")
    contacts = entry.get("contacts")
    if not is_integer_at_least(contacts, 0):
        raise FieldError(".contacts", f"must be an integer >= 0, got {contacts!r}")
    return Outcome(status, arrival, contacts)


# --- reports ---------------------------------------------------------------------------------

_TABLE_HEADER = ("scenario", "method", "baseline [s]", "new [s]", "change", "verdict")


def _arrival_cell(outcome: Outcome | None) -> str:
    if outcome is None:
        return "-"
    return f"{outcome.arrival_time:.3f}" if outcome.arrived else outcome.status


def _verdict_cell(row: Row, mark_failures: bool) -> str:
    if row.failed and mark_failures:
        return f"FAIL {row.cause}"
    return row.cause if row.verdict is not Verdict.OK else "ok"


def table(rows: Sequence[Row], mark_failures: bool = True) -> str:
    """The rows as a plain-text table: scenario, method, baseline and new arrival time [s]
    (or the status of a run that did not arrive), relative change and verdict.

    A failing verdict starts with ``FAIL`` if `mark_failures`; an update that accepts the
    runs leaves it out.
    """
    cells = [
        (
            row.key,
            row.method,
            _arrival_cell(row.baseline),
            _arrival_cell(row.outcome),
            f"{row.change:+.2%}" if row.change is not None else "",
            _verdict_cell(row, mark_failures),
        )
        for row in rows
    ]
    return text_table([_TABLE_HEADER, *cells], right_aligned={2, 3, 4})


def summary(rows: Sequence[Row], rel_tol: float) -> str:
    """One line: how many runs passed and, if any failed, how many and why."""
    failed = [row for row in rows if row.failed]
    improved = sum(row.verdict is Verdict.IMPROVED for row in rows)
    extra = f", {improved} improved" if improved else ""
    if not failed:
        return f"OK: {plural(len(rows), 'run')}, no regression (rel-tol {rel_tol:.1%}){extra}"
    causes = {
        verdict: sum(row.verdict == verdict for row in failed) for verdict in FAILING_VERDICTS
    }
    named = ", ".join(f"{count} {verdict}" for verdict, count in causes.items() if count)
    runs = plural(len(rows), "run")
    return f"FAIL: {len(failed)} of {runs} regressed: {named} (rel-tol {rel_tol:.1%})"


def junit_xml(rows: Sequence[Row], made_with: Mapping[str, str] | None = None) -> bytes:
    """The rows as JUnit XML: one test suite, one test case per run (class name the scenario
    key, name the method, time its simulation's wall time [s]), a ``failure`` on each
    regressed run whose message is its cause; `made_with` versions become properties."""
    failures = sum(row.failed for row in rows)
    total_time = f"{sum(row.wall_time for row in rows):.3f}"
    counts = {"tests": str(len(rows)), "failures": str(failures), "errors": "0"}
    suites = ET.Element("testsuites", {**counts, "time": total_time})
    suite = ET.SubElement(
        suites,
        "testsuite",
        {"name": "testbed regress", **counts, "skipped": "0", "time": total_time},
    )
    if made_with:
        properties = ET.SubElement(suite, "properties")
        for name, version in sorted(made_with.items()):
            ET.SubElement(properties, "property", {"name": name, "value": version})
    for row in rows:
        case = ET.SubElement(
            suite,
            "testcase",
            {"classname": row.key, "name": row.method, "time": f"{row.wall_time:.3f}"},
        )
        if row.failed:
            failure = ET.SubElement(
                case, "failure", {"type": row.verdict.value, "message": row.cause}
            )
            recorded_contacts = row.baseline.contacts if row.baseline else "-"
            failure.text = (
                f"arrival time [s]: baseline {_arrival_cell(row.baseline)}, new "
                f"{_arrival_cell(row.outcome)}; contacts: baseline {recorded_contacts}, new "
                f"{row.outcome.contacts}"
            )
    ET.indent(suites)
    return ET.tostring(suites, encoding="utf-8", xml_declaration=True) + b"\n"
