"""The fixed regression set: realistic one-line bugs that once passed the test suite, each
applied alone to a copy of the repository, where the tests named for it must fail."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from _workspace import environment, pytest_command, repository_copy


@dataclass(frozen=True, slots=True)
class KnownBug:
    """One bug: `original` (a whole line, stripped) of `path` becomes `mutated`."""

    name: str
    path: str
    original: str
    mutated: str
    tests: tuple[str, ...]


BUGS: tuple[KnownBug, ...] = (
    KnownBug(
        "free-sweep-slack",
        "planner/exact.py",
        "reachable = sweep <= self.boundary.walk(circle, angle, side).sweep + 1e-12",
        "reachable = sweep <= self.boundary.walk(circle, angle, side).sweep + 1e-3",
        ("tests/planner",),
    ),
    KnownBug(
        "dda-arc-steps-from-sweep",
        "planner/dda.py",
        "steps = max(math.ceil(arc.length / resolution - 1e-9), 1)",
        "steps = max(math.ceil(abs(arc.sweep) / resolution - 1e-9), 1)",
        ("tests/planner/test_trajectory.py",),
    ),
    KnownBug(
        "regress-relative-change-inverted",
        "sim/experiments/regress.py",
        "return new / baseline - 1.0",
        "return 1.0 - baseline / new",
        ("tests/sim/experiments/test_regress.py", "-k", "change or tolerance or edges"),
    ),
    KnownBug(
        "resume-skips-the-first-jobs",
        "sim/experiments/sweep.py",
        "return [job for job in jobs if job.id not in finished]",
        "return list(jobs[len(finished) :])",
        ("tests/sim/experiments/test_sweep.py", "-k", "resume_runs_only"),
    ),
    KnownBug(
        "temporary-file-in-tmpdir",
        "sim/core/output.py",
        "dir=None if self.in_place else self.target.parent,",
        "dir=None,",
        ("tests/sim/cli/test_cli.py", "-k", "atomic"),
    ),
    KnownBug(
        "upper-bound-made-exclusive",
        "sim/core/scenario/schema.py",
        "Comparison.AT_MOST: operator.le,",
        "Comparison.AT_MOST: operator.lt,",
        ("tests/sim/core/test_scenario.py", "-k", "bound"),
    ),
    KnownBug(
        "contact-episodes-never-end",
        "sim/core/observers.py",
        "self._closed.append((obstacle, open_.pop(obstacle)))",
        "self._closed.append((obstacle, open_.get(obstacle)))",
        ("tests/sim/core/test_runner.py",),
    ),
    KnownBug(
        "speed-profile-full-track",
        "sim/core/drive.py",
        "return self.rim_speed / (1.0 + self.turn_half_track * np.abs(curvature))",
        "return self.rim_speed / (1.0 + 2.0 * self.turn_half_track * np.abs(curvature))",
        ("tests/sim/core/test_controller.py",),
    ),
    KnownBug(
        "reference-runs-on-the-clock",
        "sim/core/controller.py",
        "clock = min(clock, self.reference.time_at(progress + self._lookahead))",
        "clock = min(clock, math.inf)",
        ("tests/sim/core/test_controller.py",),
    ),
    KnownBug(
        "speed-up-beyond-the-torque-line",
        "sim/core/controller.py",
        "allowed = min(torque, traction)",
        "allowed = traction",
        ("tests/sim/core/test_drive.py",),
    ),
    KnownBug(
        "wheels-clipped-alone",
        "sim/core/controller.py",
        "peak = max(abs(left), abs(right))",
        "left, right, peak = (max(-self._limit, min(s, self._limit)) for s in (left, right, 0.0))",
        ("tests/sim/core/test_controller.py",),
    ),
)


def _apply(bug: KnownBug, copy: Path) -> bool:
    """Put `bug` into `copy`; False if its original line is no longer there exactly once."""
    file = copy / bug.path
    lines = file.read_text().splitlines(keepends=True)
    found = [k for k, line in enumerate(lines) if line.strip() == bug.original]
    if len(found) != 1:
        return False
    line = lines[found[0]]
    lines[found[0]] = line[: len(line) - len(line.lstrip())] + bug.mutated + "\n"
    file.write_text("".join(lines))
    return True


def check(bug: KnownBug, repeat: int) -> tuple[str, float, set[str]]:
    """("caught" | "SURVIVED k/n" | "NOT APPLICABLE", seconds, failing tests) of `bug`, its
    tests run `repeat` times."""
    started = time.monotonic()
    failing: set[str] = set()
    with repository_copy() as copy:
        if not _apply(bug, copy):
            return "NOT APPLICABLE: original line not found once", 0.0, failing
        survived = 0
        for _ in range(repeat):
            tests = pytest_command(bug.tests)
            done = subprocess.run(
                tests, cwd=copy, env=environment(copy), capture_output=True, check=False
            )
            # Exit code 1 is "tests failed"; 2-5 (an import error, no tests) do not count.
            survived += done.returncode != 1
            lines = done.stdout.decode(errors="replace").splitlines()
            failing.update(line.split()[1] for line in lines if line.startswith("FAILED "))
    verdict = "caught" if survived == 0 else f"SURVIVED {survived}/{repeat}"
    return verdict, time.monotonic() - started, failing


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__
        + "\n\nExit code 0 if every bug is caught, 1 otherwise. Runs niced, one test run at "
        "a time; not part of the default test command.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("names", nargs="*", help="bugs to check (default: all)", metavar="BUG")
    parser.add_argument(
        "--repeat", type=int, default=1, help="test runs per bug; all must fail (default 1)"
    )
    parser.add_argument("--list", action="store_true", help="list the bugs and exit")
    parser.add_argument(
        "--verbose", "-v", action="store_true", help="name the tests that failed on each bug"
    )
    args = parser.parse_args(argv)
    chosen = [bug for bug in BUGS if not args.names or bug.name in args.names]
    unknown = set(args.names) - {bug.name for bug in BUGS}
    if unknown:
        parser.error(f"unknown bug {sorted(unknown)}; choose from {[b.name for b in BUGS]}")
    if args.list:
        for bug in chosen:
            print(f"{bug.name}: {bug.path}\n  - {bug.original}\n  + {bug.mutated}")
        return 0
    os.nice(19)
    # SIGTERM unwinds like Ctrl-C, so that the repository copy is removed on the way out.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    width = max(len(bug.name) for bug in chosen)
    print(f"{'bug':<{width}}  {'file':<28}  {'result':<12}  time [s]")
    missed = 0
    for bug in chosen:
        verdict, seconds, failing = check(bug, args.repeat)
        missed += verdict != "caught"
        print(f"{bug.name:<{width}}  {bug.path:<28}  {verdict:<12}  {seconds:8.1f}", flush=True)
        if args.verbose:
            for test in sorted(failing):
                print(f"    failed: {test}", flush=True)
    print(f"{len(chosen) - missed} of {len(chosen)} caught")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
