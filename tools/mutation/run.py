"""Mutation testing of the critical modules with cosmic-ray: each module of modules.toml is
mutated in a copy of the repository, one mutant at a time, and its own tests run against
every mutant; prints killed/survived/timeout per module, the score and the survivors."""

from __future__ import annotations

import argparse
import ast
import hashlib
import importlib.util
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from _workspace import ROOT, environment, pytest_command, repository_copy

HERE = Path(__file__).resolve().parent
MODULES = HERE / "modules.toml"
EQUIVALENT = HERE / "equivalent.toml"
#: Where finished sessions are kept, so that --report reprints them without a run.
SESSIONS = ROOT / ".mutation"


@dataclass(frozen=True, slots=True)
class Module:
    name: str
    path: str
    tests: tuple[str, ...]
    functions: tuple[str, ...]
    timeout: float
    stable: bool


@dataclass(frozen=True, slots=True)
class Mutant:
    """One mutant's outcome; `original` and `mutated` are its changed source line, stripped."""

    module: str
    position: tuple[int, int]
    operator: str
    original: str
    mutated: str
    outcome: str  # killed, timeout, survived, skipped, unsampled, incompetent, pending


def load_modules() -> dict[str, Module]:
    table = tomllib.loads(MODULES.read_text())
    return {
        name: Module(
            name,
            entry["path"],
            tuple(entry["tests"]),
            tuple(entry.get("functions", ())),
            float(entry["timeout"]),
            bool(entry.get("stable", False)),
        )
        for name, entry in table.items()
    }


def load_equivalents() -> dict[tuple[str, str, str], str]:
    """(module name, original line, mutated line) -> why that mutant is equivalent."""
    entries = tomllib.loads(EQUIVALENT.read_text()).get("equivalent", [])
    return {(e["module"], e["original"], e["mutated"]): e["reason"] for e in entries}


# --- which lines are mutated --------------------------------------------------------------------


def _line_ranges(source: str, names: Sequence[str]) -> list[tuple[int, int]]:
    """Line ranges of the top-level definitions, ``Class.method``s and assignments `names`."""
    ranges = []
    found = set()
    for node in ast.parse(source).body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            candidates = [(node.name, node)]
            if isinstance(node, ast.ClassDef):
                candidates += [
                    (f"{node.name}.{item.name}", item)
                    for item in node.body
                    if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef)
                ]
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            candidates = [(t.id, node) for t in targets if isinstance(t, ast.Name)]
        else:
            continue
        for name, item in candidates:
            if name in names:
                found.add(name)
                ranges.append((item.lineno, item.end_lineno or item.lineno))
    missing = set(names) - found
    if missing:
        raise SystemExit(f"modules.toml: no definition named {sorted(missing)}")
    return ranges


#: Operators left out, to keep a run within hours on two shared cores: arithmetic is
#: replaced only by the other three of + - * /. Turned into a bitwise or shift operator it
#: only raises a TypeError on the floats these modules compute with, which any test running
#: the line catches; //, % and ** mostly repeat what / and * show.
_LEFT_OUT = re.compile(
    r"ReplaceBinaryOperator_\w+_(BitOr|BitAnd|BitXor|LShift|RShift|FloorDiv|Mod|Pow)$"
)


def _annotation_spans(source: str) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """(start, end) positions of every annotation, if the module never evaluates them
    (``from __future__ import annotations``): a mutant there is equivalent."""
    tree = ast.parse(source)
    postponed = any(
        isinstance(node, ast.ImportFrom) and node.module == "__future__"
        and any(alias.name == "annotations" for alias in node.names)
        for node in tree.body
    )  # fmt: skip
    if not postponed:
        return []
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            found.append(node.returns)
            arguments = node.args
            every = [*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs]
            every += [a for a in (arguments.vararg, arguments.kwarg) if a is not None]
            found += [a.annotation for a in every]
        elif isinstance(node, ast.AnnAssign):
            found.append(node.annotation)
    return [
        ((n.lineno, n.col_offset), (n.end_lineno or n.lineno, n.end_col_offset or 0))
        for n in found
        if n is not None
    ]


def _in_annotation(position: tuple[int, int], spans) -> bool:
    return any(start <= tuple(position) < end for start, end in spans)


#: The output a mutant left out of a sample is marked with, to tell it from the skipped.
UNSAMPLED = "not in the sample"


def _sampled(spec, fraction: float) -> bool:
    """Whether the mutant `spec` is in a sample of `fraction` of a module's mutants: decided by
    a hash of where and how it mutates, so one fraction always picks the same mutants."""
    if fraction >= 1:
        return True
    key = f"{spec.operator_name}:{spec.occurrence}:{spec.start_pos}:{spec.end_pos}".encode()
    draw = int.from_bytes(hashlib.sha256(key).digest()[:8], "big") / 2**64
    return draw < fraction


def _skip_outside(
    session: Path, ranges: list[tuple[int, int]] | None, annotations, fraction: float = 1.0
) -> tuple[int, int]:
    """Mark the mutants of `session` outside `ranges` (None: the whole module), of a left
    out operator or in an annotation, as skipped, and those left out of a sample of
    `fraction` of the rest as unsampled; how many remain to test, and how many were eligible."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    remaining = eligible = 0
    with use_db(str(session), WorkDB.Mode.open) as db:
        for item in db.pending_work_items:
            spec = item.mutations[0]
            line = spec.start_pos[0]
            inside = ranges is None or any(first <= line <= last for first, last in ranges)
            left_out = _LEFT_OUT.search(spec.operator_name)
            if not inside or left_out or _in_annotation(spec.start_pos, annotations):
                db.set_result(item.job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED))
                continue
            eligible += 1
            if _sampled(spec, fraction):
                remaining += 1
            else:
                skipped = WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output=UNSAMPLED)
                db.set_result(item.job_id, skipped)
    return remaining, eligible


# --- running a module ---------------------------------------------------------------------------


def _cosmic_ray(*args: str, cwd: Path) -> None:
    command = [sys.executable, "-m", "cosmic_ray.cli", *args]
    subprocess.run(command, cwd=cwd, env=environment(cwd), check=True)


def _check_baseline(module: Module, copy: Path) -> None:
    """Exit if the tests of `module` fail in `copy` without a mutant."""
    baseline = subprocess.run(
        pytest_command(module.tests), cwd=copy, env=environment(copy), check=False,
        capture_output=True,
    )  # fmt: skip
    if baseline.returncode != 0:
        tail = baseline.stdout.decode(errors="replace")[-3000:]
        raise SystemExit(f"{tail}\n{module.name}: the tests fail without a mutant")


def run_module(module: Module, fraction: float = 1.0) -> Path:
    """Mutate `module`, or a sample of `fraction` of its mutants, in a copy of the
    repository; the path of the kept session."""
    SESSIONS.mkdir(exist_ok=True)
    kept = SESSIONS / f"{module.name}.sqlite"
    with repository_copy() as copy:
        _check_baseline(module, copy)
        config = copy / "cosmic-ray.toml"
        config.write_text(
            "[cosmic-ray]\n"
            f"module-path = {module.path!r}\n"
            f"timeout = {module.timeout}\n"
            "excluded-modules = []\n"
            f"test-command = {shlex.join(pytest_command(module.tests))!r}\n"
            "[cosmic-ray.distributor]\n"
            'name = "local"\n'
        )
        session = copy / "session.sqlite"
        _cosmic_ray("init", str(config), str(session), cwd=copy)
        source = (copy / module.path).read_text()
        ranges = _line_ranges(source, module.functions) if module.functions else None
        remaining, eligible = _skip_outside(session, ranges, _annotation_spans(source), fraction)
        print(
            f"{module.name}: {remaining} of {eligible} mutants to test", file=sys.stderr,
            flush=True,
        )  # fmt: skip
        _cosmic_ray("exec", str(config), str(session), cwd=copy)
        shutil.copy2(session, kept)
    return kept


def recheck_survivors(module: Module) -> Path:
    """Test the survivors of the kept session of `module` that are not judged equivalent
    again, against the tests as they are now, in a fresh copy of the repository; their new
    outcomes replace the old ones.

    Mutants that were killed stay killed while tests are only added, so this is how a
    session catches up with tests written for its survivors without a whole new run."""
    from cosmic_ray.mutating import mutate_and_test
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome

    kept = SESSIONS / f"{module.name}.sqlite"
    if not kept.exists():
        raise SystemExit(f"{module.name}: no kept session to recheck; run the module first")
    command = shlex.join(pytest_command(module.tests))
    with repository_copy() as copy, use_db(str(kept), WorkDB.Mode.open) as db:
        _check_baseline(module, copy)
        results = dict(db.results)
        equivalents = load_equivalents()
        survivors = [
            item for item in db.work_items
            if item.job_id in results and results[item.job_id].test_outcome == TestOutcome.SURVIVED
            and (module.name, *_changed_lines(results[item.job_id].diff)) not in equivalents
        ]  # fmt: skip
        print(
            f"{module.name}: {len(survivors)} survivors to test again (those judged equivalent"
            " are left as they are)", file=sys.stderr,
        )  # fmt: skip
        # cosmic-ray mutates the module path relative to the working directory and runs the
        # tests with this process's environment.
        saved = (Path.cwd(), dict(os.environ))
        os.chdir(copy)
        os.environ.update(environment(copy))
        try:
            for item in survivors:
                result = mutate_and_test(item.mutations, command, module.timeout)
                if result.diff != results[item.job_id].diff:
                    raise SystemExit(
                        f"{module.name}: {module.path} changed since the session; run it again"
                    )
                db.set_result(item.job_id, result)
        finally:
            os.chdir(saved[0])
            os.environ.clear()
            os.environ.update(saved[1])
    return kept


# --- the report ---------------------------------------------------------------------------------


def _changed_lines(diff: str | None) -> tuple[str, str]:
    if not diff:
        return "", ""
    lines = diff.splitlines()
    removed = [ln[1:].strip() for ln in lines if ln.startswith("-") and not ln.startswith("---")]
    added = [ln[1:].strip() for ln in lines if ln.startswith("+") and not ln.startswith("+++")]
    return " / ".join(removed), " / ".join(added)


def read_session(module: Module, session: Path) -> list[Mutant]:
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    with use_db(str(session), WorkDB.Mode.open) as db:
        results = dict(db.results)
        mutants = []
        for item in db.work_items:
            spec = item.mutations[0]
            result = results.get(item.job_id)
            if result is None:
                outcome, diff = "pending", None
            elif result.worker_outcome == WorkerOutcome.SKIPPED:
                outcome = "unsampled" if result.output == UNSAMPLED else "skipped"
                diff = None
            elif result.test_outcome == TestOutcome.INCOMPETENT:
                outcome, diff = "incompetent", result.diff
            elif result.test_outcome == TestOutcome.SURVIVED:
                outcome, diff = "survived", result.diff
            elif (result.output or "").strip() == "timeout":
                outcome, diff = "timeout", result.diff
            else:
                outcome, diff = "killed", result.diff
            original, mutated = _changed_lines(diff)
            mutants.append(
                Mutant(module.name, tuple(spec.start_pos), spec.operator_name.rsplit("/", 1)[-1],
                       original, mutated, outcome)
            )  # fmt: skip
    return sorted(mutants, key=lambda m: (m.position, m.operator, m.mutated))


def _wilson_interval(caught: int, scored: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of the score of a whole module, from a random sample of
    `scored` mutants of which `caught` were killed (95 % for z = 1.96)."""
    if scored == 0:
        return 0.0, 1.0
    share = caught / scored
    shrink = 1 + z * z / scored
    middle = (share + z * z / (2 * scored)) / shrink
    half = z * math.sqrt(share * (1 - share) / scored + z * z / (4 * scored**2)) / shrink
    return max(0.0, middle - half), min(1.0, middle + half)


def report(modules: Iterable[Module]) -> bool:
    """Print the table and the survivors of every module with a kept session; True if the
    score of each is at least 90 %."""
    equivalents = load_equivalents()
    heads = ("module", "mutants", "killed", "timeout", "survived", "equivalent", "score")
    rows, survivors, judged, passed = [heads], [], [], True
    totals = [0] * 5
    for module in modules:
        session = SESSIONS / f"{module.name}.sqlite"
        if not session.exists():
            rows.append((module.name, "-", "-", "-", "-", "-", "not run"))
            continue
        annotations = _annotation_spans((ROOT / module.path).read_text())
        mutants = [m for m in read_session(module, session) if m.outcome != "skipped"]
        unsampled = sum(m.outcome == "unsampled" for m in mutants)
        mutants = [m for m in mutants if m.outcome != "unsampled"]
        counts = {key: 0 for key in ("killed", "timeout", "survived", "equivalent", "other")}
        for mutant in mutants:
            reason = equivalents.get((module.name, mutant.original, mutant.mutated))
            if _in_annotation(mutant.position, annotations):
                reason = "an annotation, never evaluated (from __future__ import annotations)"
            if mutant.outcome == "survived" and reason:
                counts["equivalent"] += 1
                judged.append((mutant, reason))
            elif mutant.outcome == "survived":
                counts["survived"] += 1
                survivors.append(mutant)
            elif mutant.outcome in ("killed", "timeout"):
                counts[mutant.outcome] += 1
            else:
                counts["other"] += 1
        caught = counts["killed"] + counts["timeout"]
        scored = caught + counts["survived"]
        score = caught / scored if scored else 1.0
        passed &= score >= 0.9 and counts["other"] == 0
        pending = f" ({counts['other']} pending)" if counts["other"] else ""
        if unsampled:
            low, high = _wilson_interval(caught, scored)
            pending += (
                f" (sample of {len(mutants)}/{len(mutants) + unsampled};"
                f" 95% CI {100 * low:.1f}-{100 * high:.1f}%)"
            )
        rows.append(
            (module.name, str(len(mutants)), str(counts["killed"]), str(counts["timeout"]),
             str(counts["survived"]), str(counts["equivalent"]), f"{100 * score:.1f}%{pending}")
        )  # fmt: skip
        for k, key in enumerate(("killed", "timeout", "survived", "equivalent")):
            totals[k] += counts[key]
        totals[4] += len(mutants)
    caught, scored = totals[0] + totals[1], totals[0] + totals[1] + totals[2]
    rows.append(
        ("all", str(totals[4]), *map(str, totals[:4]),
         f"{100 * caught / scored:.1f}%" if scored else "-")
    )  # fmt: skip
    widths = [max(len(row[k]) for row in rows) for k in range(len(heads))]
    for row in rows:
        print("  ".join(c.ljust(w) if k == 0 else c.rjust(w) for k, (c, w) in
                        enumerate(zip(row, widths, strict=True))).rstrip())  # fmt: skip
    print("\nscore = (killed + timeout) / (killed + timeout + survived); equivalent excluded")
    print(f"\nsurvivors ({len(survivors)}):")
    for m in survivors:
        line = m.position[0]
        print(f"  {m.module} line {line} [{m.operator}]\n    - {m.original}\n    + {m.mutated}")
    print(f"\njudged equivalent ({len(judged)}):")
    for m, reason in judged:
        print(f"  {m.module} line {m.position[0]}: {m.original}  ->  {m.mutated}\n    {reason}")
    return passed


def _fraction(text: str) -> float:
    value = float(text)
    if not 0 < value <= 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1], got {text}")
    return value


def main(argv: list[str] | None = None) -> int:
    modules = load_modules()
    listing = "\n".join(
        f"  {'*' if m.stable else ' '} {m.name:<28} {m.path}" for m in modules.values()
    )
    parser = argparse.ArgumentParser(
        description=f"{__doc__}\n\nmodules (* = stable, measured by --stable):\n{listing}\n\n"
        "Runs niced (19), one test run at a time; sessions are kept in .mutation/. "
        "Exit code 0 if every module reported scores at least 90 %.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("names", nargs="*", metavar="MODULE", help="modules to mutate")
    parser.add_argument("--stable", action="store_true", help="mutate the stable modules")
    parser.add_argument("--all", action="store_true", help="mutate every module")
    parser.add_argument(
        "--report", action="store_true", help="only print the kept sessions' results"
    )
    parser.add_argument(
        "--sample",
        type=_fraction,
        default=1.0,
        metavar="FRACTION",
        help="mutate only this share (0 < FRACTION <= 1) of each module's mutants, picked by "
        "a hash of each mutant so that one share always picks the same ones; the report "
        "gives the score's 95%% confidence interval (default: 1, every mutant)",
    )
    parser.add_argument(
        "--recheck", action="store_true",
        help="test only the kept sessions' survivors again, against the current tests",
    )  # fmt: skip
    args = parser.parse_args(argv)
    unknown = set(args.names) - set(modules)
    if unknown:
        parser.error(f"unknown module {sorted(unknown)}; choose from {sorted(modules)}")
    chosen = [modules[name] for name in dict.fromkeys(args.names)]  # in the order named
    chosen += [
        m for m in modules.values()
        if m not in chosen and (args.all or (args.stable and m.stable))
    ]  # fmt: skip
    if not chosen:
        chosen = list(modules.values()) if args.report else []
    if not chosen:
        parser.error("name modules, or pass --stable, --all or --report")
    if importlib.util.find_spec("cosmic_ray") is None:
        parser.exit(2, f"{parser.prog}: cosmic-ray is not installed: pip install '.[mutation]'\n")
    if not args.report:
        os.nice(19)
        # SIGTERM unwinds like Ctrl-C, so that the repository copy is removed on the way out.
        signal.signal(signal.SIGTERM, signal.default_int_handler)
        for module in chosen:
            if args.recheck:
                recheck_survivors(module)
            else:
                run_module(module, args.sample)
    return 0 if report(chosen) else 1


if __name__ == "__main__":
    sys.exit(main())
