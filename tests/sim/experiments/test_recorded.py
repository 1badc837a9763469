"""What a sweep's rows record beyond the run: when and by which command they were written, the
planner's settings, and the trace and video each run writes when asked."""

from __future__ import annotations

import csv
import itertools
import json
import math
import shlex
from datetime import UTC, datetime

import imageio.v3 as iio
import pytest

from sim.cli import main
from sim.experiments.recorded import media_stem
from sim.experiments.worlds.generate import WorldSpec

SPEC = WorldSpec(seed=11, disks=(1, 3), radius=(0.1, 0.2), field=1.6)
FLAGS = ["--generate", "2", "--seed", "11", "--disks", "1", "3", "--radius", "0.1", "0.2",
         "--field", "1.6", "--workers", "1"]  # fmt: skip


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    folder = tmp_path_factory.mktemp("swept")
    argv = ["sweep", *FLAGS, "--out", str(folder / "out" / "results.jsonl"), "--traces",
            str(folder / "out" / "traces"), "--videos", str(folder / "media"),
            "--video-format", "gif", "--method", "exact", "tangent-graph"]  # fmt: skip
    before = datetime.now(UTC).replace(microsecond=0)
    assert main(argv) == 0
    after = datetime.now(UTC)
    lines = (folder / "out" / "results.jsonl").read_text().splitlines()
    return folder, argv, [json.loads(line) for line in lines], (before, after)


def test_every_row_records_when_and_by_which_command_it_was_written(swept):
    _, argv, records, (before, after) = swept
    assert len(records) == 4
    for record in records:
        written = datetime.fromisoformat(record["date"])
        assert written.tzinfo is not None and written.utcoffset().total_seconds() == 0
        assert before <= written <= after
        assert shlex.split(record["command"]) == ["testbed", *argv]


def test_every_row_records_the_planner_settings_it_planned_with(swept):
    _, _, records, _ = swept
    for record in records:
        index = int(record["world"].rsplit("-", 1)[1])
        scenario = SPEC.scenario(index)
        settings = record["planner"]
        assert settings["clearance"] == scenario.planner.clearance == 0.02
        assert settings["inflation"] == pytest.approx(scenario.robot_radius() + 0.02, abs=1e-12)
        assert (settings["resolution"], settings["turn_radius"]) == (0.005, 0.3)


def test_each_run_writes_its_trace_where_its_row_says(swept):
    folder, _, records, _ = swept
    for record in records:
        trace = folder / "out" / record["trace"]
        assert record["trace"].startswith("traces/") and trace.is_file()
        rows = list(csv.DictReader(trace.open()))
        assert len(rows) == record["steps"] + 1
        xy = [(float(r["x"]), float(r["y"])) for r in rows]
        driven = sum(math.dist(a, b) for a, b in itertools.pairwise(xy))
        assert driven == pytest.approx(record["driven_length"], rel=1e-9)
        assert max(float(r["cross_track"]) for r in rows) == pytest.approx(
            record["max_cross_track_error"], rel=1e-12
        )
        if record["status"] == "arrived":
            goal = SPEC.scenario(int(record["world"].rsplit("-", 1)[1])).goal
            assert math.dist(xy[-1], goal.position) <= goal.tolerance


def test_each_run_writes_its_video_where_its_row_says(swept):
    folder, _, records, _ = swept
    for record in records:
        video = (folder / "out" / record["video"]).resolve()
        assert record["video"].startswith("../media/") and video.suffix == ".gif"
        frames = iio.imread(video, index=None)
        # 20 frames a second of simulated time, the first at 0.
        assert len(frames) == math.floor(record["steps"] / 240 * 20 + 1e-9) + 1


def test_two_robots_runs_of_one_job_get_two_file_names():
    jackal = SPEC.scenario(0, {"robot.model": "jackal"})
    diffbot = SPEC.scenario(0)
    faster = SPEC.scenario(0, {"robot.speed": 0.7})
    names = {media_stem("w#exact", s) for s in (jackal, diffbot, faster)}
    assert len(names) == 3
    assert all(name.startswith("w_exact_") for name in names)


def test_a_trace_folder_that_is_a_file_is_refused_before_any_run(tmp_path, capsys):
    taken = tmp_path / "taken"
    taken.write_text("")
    code = main(["sweep", *FLAGS, "--out", str(tmp_path / "r.jsonl"), "--traces", str(taken)])
    assert code == 2
    assert capsys.readouterr().err == f"testbed: --traces: {taken} is a file, not a folder\n"
    assert not (tmp_path / "r.jsonl").exists()
