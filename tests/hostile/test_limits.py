"""The inputs that used to exhaust the machine, each in a child process whose peak memory is
measured: every one ends in one line and exit code 2 that names the limit, within a bound;
and the README's table of limits is the code's."""

from __future__ import annotations

import re

import pytest

from benchmarks._hostile import commented_urdf, huge_generator_line, never_arriving, scenario
from sim.cli import ExitCode
from sim.core.resources import limits_markdown
from tests import ROOT
from tests.hostile.harness import (
    RUN_BASE_MB,
    RUN_BYTES_PER_STEP,
    assert_refused,
    child,
    snapshot,
)

STEPS = 30_000


@pytest.mark.parametrize("max_time", [1e3, 1e9], ids=["max_time-1e3", "max_time-1e9"])
def test_a_run_that_never_arrives_ends_at_the_step_limit_within_its_memory_bound(
    max_time, tmp_path
):
    text = never_arriving(STEPS).replace("max_time = 1000000000.0", f"max_time = {max_time!r}")
    (tmp_path / "never.toml").write_text(text)
    before = snapshot(tmp_path)
    outcome = child(["run", "never.toml", "--out", "run.json"], tmp_path)
    line = assert_refused(
        outcome, ExitCode.BAD_INPUT,
        rf"never\.toml: sim\.max_steps: the run reached the limit of {STEPS} steps \(125 s of "
        rf"simulated time\) before sim\.max_time {re.escape(f'{max_time:g}')} s; raise "
        r"sim\.max_steps",
        before, tmp_path,
    )  # fmt: skip
    # Whatever max_time allows, the memory is the steps': the stated bound, and under 500 MB.
    assert outcome.peak_mb < RUN_BASE_MB + RUN_BYTES_PER_STEP * STEPS / 1e6 < 500, line


URDF_200_MB = 200_000_000

# (case, files, the command's arguments, what the refusal says)
CASES = [
    ("a-timestep-of-1e-9", {"w.toml": scenario(sim={"timestep": 1e-9})}, ["run", "w.toml"],
     r"w\.toml: sim\.max_steps: the ideal time 4\.5 s takes 4\.5e\+09 steps"),
    ("a-goal-100-km-away", {"w.toml": scenario(100_000.0)}, ["run", "w.toml"],
     r"w\.toml: planner\.max_reference_points: the path of 100000 m takes 2e\+07 DDA points"),
    ("a-results-line-asking-for-a-million-disks", {"r.jsonl": huge_generator_line()},
     ["report", "r.jsonl", "--out", "r.html"], r"r\.jsonl: --max-disks: line 1: a random world"),
    ("world-generate-1e8-disks", {},
     ["world", "generate", "--disks", "100000000", "100000000", "--out", "w.toml"],
     r"--max-disks: a random world of up to 1e\+08 disks is beyond the limit of 10000"),
    ("a-urdf-of-one-200-mb-comment", {"w.toml": scenario(robot={"urdf": "big.urdf"}),
     "big.urdf": URDF_200_MB}, ["run", "w.toml"],
     r"w\.toml: robot\.max_urdf_mb: the URDF big\.urdf holds 200 MB, beyond the limit of 10 MB"),
    ("the-scenario-is-dev-zero", {}, ["run", "/dev/zero"],
     r"/dev/zero: not a scenario file: it holds more than the limit of 64 MB"),
    ("the-results-are-dev-zero", {}, ["report", "/dev/zero", "--out", "r.html"],
     r"/dev/zero: line 1: longer than 16000000 bytes: not a line of results"),
]  # fmt: skip


@pytest.mark.parametrize(("files", "argv", "message"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])  # fmt: skip
def test_an_input_that_exhausted_memory_is_refused_within_its_bound(files, argv, message,
                                                                   tmp_path):  # fmt: skip
    for name, content in files.items():
        if content == URDF_200_MB:  # a real comment, written at test time, never committed
            with (tmp_path / name).open("wb") as handle:
                handle.write(commented_urdf(content))
        else:
            (tmp_path / name).write_text(content)
    before = snapshot(tmp_path)
    assert_refused(child(argv, tmp_path), ExitCode.BAD_INPUT, message, before, tmp_path)


def test_the_readme_lists_every_limit_with_its_default_and_what_raises_it():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- limits:start -->\n(.*?)<!-- limits:end -->", readme, re.S)
    assert block is not None and block[1] == limits_markdown()
