"""Every benchmark script starts and explains itself (they are run by hand, not by CI)."""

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
    done = subprocess.run(
        [sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage:")
