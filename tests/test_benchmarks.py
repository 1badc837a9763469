"""Every benchmark script starts and explains itself (they are run by hand, not by CI)."""

import os
import subprocess
import sys

import pytest

from tests import ROOT

BENCHMARKS = sorted((ROOT / "benchmarks").glob("[!_]*.py"))


def test_the_benchmarks_are_there():
    names = {path.stem for path in BENCHMARKS}
    assert {"plan_scaling", "sim_throughput", "render", "sweep"} <= names


@pytest.mark.parametrize("script", BENCHMARKS, ids=lambda path: path.stem)
def test_a_benchmark_prints_its_help(script):
    # The checkout's packages, not whichever copy is installed: a script's own folder comes
    # first on its path, not the working folder.
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, str(script), "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage:")


def test_the_drive_benchmark_runs_the_jackal_over_barn_worlds():
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "barn_drive.py"), "--worlds",
         str(ROOT / "tests" / "data" / "barn"), "--count", "2", "--robots", "jackal"],
        capture_output=True, text=True, timeout=300, cwd=ROOT,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    header, row = done.stdout.splitlines()[1:3]
    assert header.split()[:6] == ["robot", "speed", "runs", "arrived", "collided", "other"]
    cells = row.split()
    assert cells[0] == "jackal" and float(cells[1]) == pytest.approx(2.0, abs=0.005)
    assert cells[2:5] == ["2", "2", "0"]  # the first two worlds, 0 and 49, both arrived
