"""Wall time of `testbed compare` and `testbed regress` on each executor: in this process
(the default), on one spawned worker and on two.

Each command runs as a user runs it, in its own process, so that the time includes the
workers' start-up (each imports pybullet and the planner). The table gives the least of the
repeats and the speed-up of two workers over one and over the default.

Usage::

    python benchmarks/parallel_runs.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "compare comparison.toml": ["compare", "scenarios/paper/comparison.toml", "--out", "{out}"],
    "regress": ["regress"],
}
EXECUTORS = {"in process": [], "1 worker": ["--workers", "1"], "2 workers": ["--workers", "2"]}


def wall_time(arguments: list[str]) -> float:
    """Seconds one `testbed` command takes, start-up included."""
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-m", "sim", *(a.format(out=out) for a in arguments)]
        started = time.perf_counter()
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
        return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each (least is kept)")
    args = parser.parse_args()
    header = f"{'command':26}" + "".join(f"{name:>13}" for name in EXECUTORS)
    print(header + f"{'2 vs 1':>9}{'2 vs in':>9}")
    print("-" * (len(header) + 18))
    for name, arguments in COMMANDS.items():
        times = {}
        # Rounds over the executors, so that a burst of other work slows one of each.
        for _ in range(args.repeat):
            for executor, flags in EXECUTORS.items():
                seconds = wall_time(arguments + flags)
                times[executor] = min(times.get(executor, seconds), seconds)
        cells = "".join(f"{times[e]:>11.2f} s" for e in EXECUTORS)
        one, two, serial = times["1 worker"], times["2 workers"], times["in process"]
        print(f"{name:26}{cells}{one / two:>8.2f}x{serial / two:>8.2f}x")


if __name__ == "__main__":
    main()
