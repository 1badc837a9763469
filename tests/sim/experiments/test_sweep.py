"""Sweeps: random worlds, sources and job ids, the local pool and a Dask cluster giving the
same results, streaming and resuming after a kill, errors, and the summary."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import planner
from sim.cli import main
from sim.core.robot import DEFAULT_URDF
from sim.core.scenario import ScenarioError, load_scenario
from sim.experiments.executor import _held as held_while_spawning
from sim.experiments.sweep import (
    ERROR,
    TIMING_KEYS,
    FileWorld,
    GeneratedWorld,
    Job,
    RunTimeoutError,
    SourceError,
    SweepError,
    expand_sources,
    generated_worlds,
    make_jobs,
    read_results,
    run_job,
    summarize,
    summary_table,
    sweep,
)
from sim.experiments.worlds.generate import GenerateError, WorldSpec
from sim.versions import versions
from tests import ROOT

# Small, quick worlds: a few disks and a goal about a metre away (a run takes ~0.1 s).
SMALL = WorldSpec(seed=11, disks=(1, 3), radius=(0.1, 0.2), field=1.6)
SMALL_FLAGS = ["--seed", "11", "--disks", "1", "3", "--radius", "0.1", "0.2", "--field", "1.6"]

WORLD = """\
name = "one disk"
[robot]
start = [0, 0]
[goal]
position = [1.2, 0.1]
[[obstacles]]
center = [0.6, 0.0]
radius = 0.15
"""


def _deterministic(record: dict) -> dict:
    return {key: value for key, value in record.items() if key not in TIMING_KEYS}


def _by_id(records) -> list[dict]:
    return sorted((_deterministic(r) for r in records), key=lambda r: r["id"])


def _ids(path: Path) -> list[str]:
    return [json.loads(line)["id"] for line in path.read_text().splitlines()]


# --- random worlds -------------------------------------------------------------------------------


def test_a_world_depends_only_on_the_parameters_and_its_index():
    again = WorldSpec(seed=11, disks=(1, 3), radius=(0.1, 0.2), field=1.6)
    later = [again.data(index) for index in (7, 3, 0)]
    assert later == [SMALL.data(index) for index in (7, 3, 0)]
    assert SMALL.data(3) != SMALL.data(4)
    assert (
        SMALL.data(3)["obstacles"]
        != WorldSpec(**{**_fields(SMALL), "seed": 12}).data(3)["obstacles"]
    )


def _fields(spec: WorldSpec) -> dict:
    return {name: getattr(spec, name) for name in spec.__slots__}


def test_world_names_change_with_every_parameter_but_not_with_the_number_of_worlds():
    assert SMALL.name(42) == WorldSpec(**_fields(SMALL)).name(42)
    assert SMALL.name(42).endswith("-s11-00042")
    for change in ({"radius": (0.1, 0.25)}, {"overlap": False}, {"clearance": 0.05}):
        assert WorldSpec(**{**_fields(SMALL), **change}).name(42) != SMALL.name(42), change
    assert [w.name for w in generated_worlds(SMALL, 3)] == [
        w.name for w in generated_worlds(SMALL, 30)[:3]
    ]


@pytest.mark.parametrize("overlap", [True, False])
def test_start_and_goal_lie_outside_every_inflated_disk(overlap):
    spec = WorldSpec(seed=5, disks=(4, 12), radius=(0.1, 0.4), density=0.2, overlap=overlap)
    for index in range(40):
        data = spec.data(index)
        start, goal = data["robot"]["start"], data["goal"]["position"]
        for point in (start, goal):
            for disk in data["obstacles"]:
                assert math.dist(point, disk["center"]) > disk["radius"] + spec.inflation
        assert math.isclose(
            data["robot"]["heading"], math.atan2(goal[1] - start[1], goal[0] - start[0])
        )
        scenario = spec.scenario(index)  # validated as a scenario file is
        assert scenario.name == spec.name(index)
        assert scenario.robot_radius() + scenario.planner.clearance == spec.inflation


def test_without_overlap_inflated_disks_keep_apart():
    spec = WorldSpec(seed=2, disks=(8, 15), radius=(0.1, 0.3), density=0.15, overlap=False)
    for index in range(20):
        disks = spec.data(index)["obstacles"]
        for i, a in enumerate(disks):
            for b in disks[:i]:
                gap = math.dist(a["center"], b["center"]) - a["radius"] - b["radius"]
                assert gap > 2 * spec.inflation


def test_disk_counts_radii_and_field_follow_the_parameters():
    spec = WorldSpec(seed=3, disks=(2, 5), radius=(0.15, 0.25), density=0.12)
    counts = set()
    for index in range(40):
        data = spec.data(index)
        radii = [disk["radius"] for disk in data["obstacles"]]
        counts.add(len(radii))
        assert all(0.15 <= r <= 0.25 for r in radii)
        side = math.sqrt(sum(math.pi * r * r for r in radii) / 0.12)
        points = [d["center"] for d in data["obstacles"]]
        points += [data["robot"]["start"], data["goal"]["position"]]
        assert all(0 <= v <= side for point in points for v in point)
        assert math.dist(data["robot"]["start"], data["goal"]["position"]) >= side / 2
    assert counts == {2, 3, 4, 5}


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"seed": -1}, "seed"),
        ({"disks": (4, 2)}, "disks"),
        ({"radius": (0.0, 0.2)}, "radius"),
        ({"density": 1.5}, "density"),
        ({"density": None}, "density"),
        ({"density": None, "field": -1.0}, "field"),
        ({"disks": (0, 2)}, "disks"),
        ({"min_distance": math.inf}, "min_distance"),
    ],
)
def test_bad_parameters_are_refused_by_name(change, field):
    with pytest.raises(GenerateError, match=rf"^{field}: "):
        WorldSpec(**{**_fields(SMALL), "field": None, "density": 0.1, **change})


def test_a_world_that_cannot_be_drawn_says_why():
    crowded = WorldSpec(disks=(10, 10), radius=(0.3, 0.3), density=0.8, overlap=False)
    with pytest.raises(GenerateError, match=r"cannot place disk .* lower the density"):
        crowded.data(0)


# --- sources and jobs ----------------------------------------------------------------------------


@pytest.fixture
def worlds_folder(tmp_path, monkeypatch):
    """``a.toml`` and ``sub/b.toml`` under the current folder ``worlds/``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "worlds" / "sub").mkdir(parents=True)
    (tmp_path / "worlds" / "a.toml").write_text(WORLD)
    (tmp_path / "worlds" / "sub" / "b.toml").write_text(WORLD.replace("one disk", "b"))
    (tmp_path / "worlds" / "notes.txt").write_text("not a scenario")
    return tmp_path / "worlds"


def test_sources_are_files_folders_and_patterns_each_file_once(worlds_folder):
    worlds = expand_sources(["worlds/sub/b.toml", "worlds", "worlds/**/*.toml", "./worlds/a.toml"])
    assert [w.name for w in worlds] == ["worlds/sub/b.toml", "worlds/a.toml"]
    assert worlds[0].scenario.name == "b"


@pytest.mark.parametrize(
    ("source", "message"),
    [("nothing/*.toml", "no file matches"), ("empty", "holds no .toml")],
)
def test_a_source_that_names_no_scenario_is_refused(worlds_folder, source, message):
    (worlds_folder.parent / "empty").mkdir()
    with pytest.raises(SourceError, match=message):
        expand_sources([source])


def test_a_missing_scenario_file_is_refused_by_name(worlds_folder):
    with pytest.raises(ScenarioError, match=r"^worlds/missing\.toml: file not found"):
        expand_sources(["worlds/missing.toml"])


def test_jobs_are_every_world_with_every_method_with_stable_ids(worlds_folder):
    files = expand_sources(["worlds"])
    worlds = files + generated_worlds(SMALL, 2)
    jobs = make_jobs(worlds, ["exact", "tangent-graph", "exact"])
    assert [job.id for job in jobs[:2]] == ["worlds/a.toml#exact", "worlds/a.toml#tangent-graph"]
    assert jobs[-1].id == f"{SMALL.name(1)}#tangent-graph"
    assert len(jobs) == 8 and len({job.id for job in jobs}) == 8
    assert [job.method for job in make_jobs(worlds)] == ["exact"] * 4  # each world's own
    with pytest.raises(SourceError, match="unknown method 'fast'"):
        make_jobs(worlds, ["fast"])
    with pytest.raises(SourceError, match="given twice"):
        make_jobs(files + files)


# --- one job -------------------------------------------------------------------------------------


def test_a_job_returns_the_run_result_with_its_id():
    job = Job(GeneratedWorld(SMALL, 0), "exact")
    record = run_job(job)
    assert record["id"] == job.id and record["world"] == SMALL.name(0)
    assert record["method"] == "exact" and record["status"] == "arrived"
    assert record["arrival_time"] > 0 and record["steps"] > 0
    assert record["versions"] == versions()
    assert _deterministic(run_job(job)) == _deterministic(record)


def test_a_job_that_raises_becomes_an_error_record():
    crowded = WorldSpec(disks=(10, 10), radius=(0.3, 0.3), density=0.8, overlap=False)
    record = run_job(Job(GeneratedWorld(crowded, 4), "exact"))
    assert record["status"] == ERROR
    assert record["error"].startswith("GenerateError: ") and "\n" not in record["error"]
    assert record["id"] == f"{crowded.name(4)}#exact"
    assert record["versions"] == versions()


# --- the results file ----------------------------------------------------------------------------


def test_a_truncated_last_line_is_ignored_and_repaired(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"id": "a", "status": "arrived"}\n{"id": "b", "sta')
    assert [r["id"] for r in read_results(path)] == ["a"]
    assert path.read_text().endswith("sta")
    read_results(path, repair=True)
    assert path.read_text() == '{"id": "a", "status": "arrived"}\n'


def test_a_corrupt_complete_line_is_refused_with_its_number(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"id": "a"}\nnot json\n{"id": "c"}\n')
    with pytest.raises(SourceError, match=r"results\.jsonl: line 2: not JSON"):
        read_results(path)
    path.write_text('{"id": "a"}\n[1, 2]\n')
    with pytest.raises(SourceError, match="line 2: not a result"):
        read_results(path)


def test_a_corrupt_line_is_found_by_its_number_past_blank_lines(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"id": "a"}\n\n  \n{"id": "d"}\n')
    assert [r["id"] for r in read_results(path)] == ["a", "d"]  # blank lines are skipped
    path.write_text('{"id": "a"}\n\n{"id": 3}\n')
    with pytest.raises(SourceError, match=r"results\.jsonl: line 3: id: must be a string, got 3"):
        read_results(path)
    path.write_text('{"id": "a"}\n\n{"world": "w"}\n')
    with pytest.raises(SourceError, match=r"results\.jsonl: line 3: not a result: it has no id"):
        read_results(path)
    with pytest.raises(SourceError, match=r"missing\.jsonl: cannot read: No such file"):
        read_results(tmp_path / "missing.jsonl")


def test_needs_resume_only_when_the_file_holds_results(tmp_path):
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    assert sweep([], empty, progress=False).jobs == 0  # an empty file is a new sweep
    assert empty.read_text() == ""
    held = tmp_path / "held.jsonl"
    held.write_text('{"id": "x#exact", "status": "arrived"}\n')
    with pytest.raises(SourceError, match=r"held\.jsonl: already holds results; pass --resume"):
        sweep([], held, progress=False)
    assert sweep([], held, resume=True, progress=False).resumed == 0


def test_resume_runs_only_jobs_whose_last_line_is_not_an_error(tmp_path):
    jobs = make_jobs(generated_worlds(SMALL, 2), ["exact"])
    first, second = (job.id for job in jobs)
    lines = [
        {"id": first, "status": ERROR, "error": "RunTimeoutError: ..."},
        {"id": first, "status": "arrived", "arrival_time": 1.5},  # retried: this one counts
        {"id": second, "status": "collided"},
    ]
    out = tmp_path / "results.jsonl"
    out.write_text("".join(json.dumps(line) + "\n" for line in lines))
    before = out.read_text()

    report = sweep(jobs, out, resume=True, progress=False)  # nothing left to run

    assert (report.jobs, report.resumed, report.errors) == (2, 2, 0)
    assert list(report.records) == lines[1:]
    assert out.read_text() == before


@pytest.mark.parametrize(
    ("made", "resumed", "named"),
    [
        ({"robot.speed": 0.5}, {"robot.speed": 0.6}, "overrides"),
        ({}, {"robot.model": "jackal"}, "overrides"),
        ({"robot.speed": 0.5}, {"robot.speed": 0.5, "planner.clearance": 0.05}, "overrides"),
    ],
)
def test_resume_refuses_runs_made_with_other_settings_and_leaves_the_file(
    tmp_path, made, resumed, named
):
    out = tmp_path / "results.jsonl"
    sweep(make_jobs(generated_worlds(SMALL, 1, made), ["exact"]), out, progress=False)
    before = out.read_bytes()
    jobs = make_jobs(generated_worlds(SMALL, 2, resumed), ["exact"])
    refusal = rf"cannot resume: its run .*#exact was made with {named}"
    with pytest.raises(SourceError, match=refusal):
        sweep(jobs, out, resume=True, progress=False)
    assert out.read_bytes() == before
    # The same settings resume: only the second world runs.
    report = sweep(make_jobs(generated_worlds(SMALL, 2, made), ["exact"]), out, resume=True,
                   progress=False)  # fmt: skip
    assert (report.jobs, report.resumed) == (2, 1)


def test_resume_counts_every_status_but_error_as_finished(tmp_path):
    jobs = make_jobs(generated_worlds(SMALL, 3), ["exact"])
    statuses = ["timeout", "no_path", ERROR]
    lines = [{"id": job.id, "status": status} for job, status in zip(jobs, statuses, strict=True)]
    out = tmp_path / "results.jsonl"
    out.write_text("".join(json.dumps(line) + "\n" for line in lines))

    report = sweep(jobs, out, workers=1, resume=True, progress=False)

    assert (report.jobs, report.resumed) == (3, 2)
    assert _ids(out) == [job.id for job in jobs] + [jobs[2].id]  # only the error ran again
    assert [r["status"] for r in report.records] == ["timeout", "no_path", "arrived"]


def test_repair_is_keyword_only(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"id": "a"}\n{"id": "b"')
    with pytest.raises(TypeError):
        read_results(path, True)
    assert read_results(path=path, repair=True) == [{"id": "a"}]
    assert path.read_text() == '{"id": "a"}\n'


# --- sweeps --------------------------------------------------------------------------------------


def test_a_sweep_streams_every_job_once_and_a_failing_run_does_not_stop_it(tmp_path):
    # A scenario whose URDF disappears after it was read: its run raises in the worker.
    (tmp_path / "bot.urdf").write_bytes(DEFAULT_URDF.read_bytes())
    (tmp_path / "lost.toml").write_text(WORLD.replace("[goal]", 'urdf = "bot.urdf"\n[goal]'))
    lost = FileWorld("lost.toml", load_scenario(tmp_path / "lost.toml"))
    (tmp_path / "bot.urdf").unlink()
    jobs = make_jobs([*generated_worlds(SMALL, 3), lost], ["exact"])
    out = tmp_path / "results.jsonl"

    report = sweep(jobs, out, workers=2, progress=False)

    assert sorted(_ids(out)) == sorted(job.id for job in jobs)
    assert [r["id"] for r in report.records] == [job.id for job in jobs]
    assert report.errors == 1 and report.resumed == 0
    (failed,) = [r for r in report.records if r["status"] == ERROR]
    assert failed["id"] == "lost.toml#exact" and "bot.urdf" in failed["error"]
    assert {r["status"] for r in report.records if r is not failed} == {"arrived"}


def test_resume_runs_only_the_missing_jobs_whichever_finished_first(tmp_path):
    jobs = make_jobs(generated_worlds(SMALL, 5), ["exact"])
    out = tmp_path / "results.jsonl"
    # Finished out of job order, as a parallel sweep leaves them: the 4th, then the 2nd.
    sweep([jobs[3], jobs[1]], out, workers=1, progress=False)
    kept = out.read_text()
    with out.open("a") as handle:
        handle.write('{"id": "' + jobs[2].id + '", "status": "arr')  # as a kill leaves it

    with pytest.raises(SourceError, match="already holds results; pass --resume"):
        sweep(jobs, out, workers=1, progress=False)
    report = sweep(jobs, out, workers=2, resume=True, progress=False)

    assert report.resumed == 2 and report.errors == 0
    assert out.read_text().startswith(kept)  # earlier results untouched, not run again
    ids = _ids(out)
    assert ids[:2] == [jobs[3].id, jobs[1].id]
    assert sorted(ids[2:]) == sorted(job.id for job in (jobs[0], jobs[2], jobs[4]))
    assert [r["id"] for r in report.records] == [job.id for job in jobs]
    assert all(r["status"] == "arrived" for r in read_results(out))


class _WorkerKiller:
    """A world whose loading kills the worker process, as a crash in pybullet would."""

    name = "killer"
    default_method = "exact"
    overrides = ()

    def load(self):
        os.kill(os.getpid(), signal.SIGKILL)

    def origin(self):
        return {}


def test_a_job_that_kills_its_worker_is_an_error_and_the_others_still_run(tmp_path):
    good = make_jobs(generated_worlds(SMALL, 4), ["exact"])
    jobs = [*good[:2], Job(_WorkerKiller(), "exact"), *good[2:]]
    report = sweep(jobs, tmp_path / "results.jsonl", workers=2, progress=False)
    statuses = {r["id"]: r["status"] for r in report.records}
    assert statuses == {**{job.id: "arrived" for job in good}, "killer#exact": ERROR}
    assert "worker process died" in report.records[2]["error"]
    assert sorted(_ids(tmp_path / "results.jsonl")) == sorted(statuses)


def test_the_local_pool_and_a_dask_cluster_give_the_same_results(tmp_path):
    from dask import distributed

    jobs = make_jobs(generated_worlds(SMALL, 20), ["exact", "tangent-graph"])
    local = sweep(jobs, tmp_path / "local.jsonl", workers=2, progress=False)
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        dask = sweep(
            jobs, tmp_path / "dask.jsonl", scheduler=cluster.scheduler_address, progress=False
        )
    assert local.errors == 0 and {r["status"] for r in local.records} == {"arrived"}
    assert _by_id(read_results(tmp_path / "dask.jsonl")) == _by_id(
        read_results(tmp_path / "local.jsonl")
    )
    assert _by_id(dask.records) == _by_id(local.records)
    assert len(dask.records) == 40


@pytest.fixture(autouse=True)
def _no_sweep_left_running():
    """Ends the process group of every sweep a test started, should the test fail or time
    out before it ends: a sweep left behind would load the machine for the tests after."""
    yield
    for process in _STARTED:
        if process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    _STARTED.clear()


_STARTED: list[subprocess.Popen] = []


def _started(process: subprocess.Popen) -> subprocess.Popen:
    _STARTED.append(process)
    return process


def _sweep_process(out: Path, count: int) -> subprocess.Popen:
    """``testbed sweep --generate count`` in its own process group."""
    command = [sys.executable, "-m", "sim", "sweep", "--generate", str(count), *SMALL_FLAGS]
    command += ["--workers", "2", "--no-progress", "--out", str(out)]
    return _started(subprocess.Popen(
        command,
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    ))  # fmt: skip


def _wait_for_lines(path: Path, count: int, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 60
    while not (path.exists() and path.read_text().count("\n") >= count):
        assert process.poll() is None, "the sweep ended before it was interrupted"
        assert time.monotonic() < deadline, "the sweep wrote nothing"
        time.sleep(0.02)


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


def _workers(pid: int) -> list[int]:
    """The pool workers among the children of `pid`."""
    found = []
    for child in _children(pid):
        try:
            if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes():
                found.append(child)
        except OSError:  # it ended meanwhile
            continue
    return found


def test_a_killed_sweep_loses_nothing_and_resume_completes_it(tmp_path):
    out = tmp_path / "results.jsonl"
    process = _sweep_process(out, 16)
    _wait_for_lines(out, 3, process)
    os.killpg(process.pid, signal.SIGKILL)  # the sweep and its workers, mid-run
    process.wait()
    before = read_results(out)
    assert 3 <= len(before) < 16

    assert main(["sweep", "--generate", "16", *SMALL_FLAGS, "--out", str(out), "--resume",
                 "--no-progress"]) == 0  # fmt: skip

    ids = _ids(out)
    assert len(ids) == len(set(ids)) == 16
    assert set(ids) == {f"{SMALL.name(index)}#exact" for index in range(16)}
    assert read_results(out)[: len(before)] == before


def test_a_sweep_whose_worker_is_killed_completes_by_itself(tmp_path):
    out = tmp_path / "results.jsonl"
    process = _sweep_process(out, 10)
    _wait_for_lines(out, 2, process)
    workers = _workers(process.pid)
    assert workers, "no worker process found"
    os.kill(workers[0], signal.SIGKILL)
    assert process.wait(timeout=120) == 0
    ids = _ids(out)
    assert len(ids) == len(set(ids)) == 10
    assert {r["status"] for r in read_results(out)} == {"arrived"}


# A run that takes hours: the robot creeps at 1 mm/s towards a goal 1.2 m away and the time
# limit is a day, so only a stop signal or --run-timeout ends it.
SLOW_WORLD = WORLD.replace("start = [0, 0]", "start = [0, 0]\nspeed = 0.001") + (
    "[sim]\nmax_time = 86400.0\n"
)


def test_a_run_over_the_time_limit_is_an_error_that_resume_runs_again(tmp_path):
    (tmp_path / "world.toml").write_text(SLOW_WORLD)
    slow = FileWorld("world.toml", load_scenario(tmp_path / "world.toml"))
    jobs = make_jobs([slow, *generated_worlds(SMALL, 2)], ["exact"])
    out = tmp_path / "results.jsonl"

    report = sweep(jobs, out, workers=2, progress=False, run_timeout=5)

    assert report.errors == 1
    stopped = report.records[0]
    assert stopped["id"] == "world.toml#exact" and stopped["status"] == ERROR
    assert stopped["error"] == (
        f"{RunTimeoutError.__name__}: the run took longer than the time limit of 5 s"
    )
    assert [r["status"] for r in report.records[1:]] == ["arrived", "arrived"]
    first = _ids(out)

    # The same job id, now with a scenario that ends: only the timed-out run runs again.
    (tmp_path / "world.toml").write_text(WORLD)
    fixed = make_jobs([FileWorld("world.toml", load_scenario(tmp_path / "world.toml"))])
    resumed = sweep([*fixed, *jobs[1:]], out, workers=2, progress=False, resume=True)

    assert resumed.resumed == 2 and resumed.errors == 0
    assert resumed.records[0]["status"] == "arrived"
    assert resumed.records[1:] == report.records[1:]
    lines = read_results(out)
    assert [r["id"] for r in lines] == [*first, "world.toml#exact"]
    assert [r["status"] for r in lines if r["id"] == "world.toml#exact"] == [ERROR, "arrived"]


@pytest.mark.parametrize("timeout", [0, -1.0, math.nan, math.inf, True, "5"])
def test_a_run_timeout_must_be_a_positive_number_of_seconds(tmp_path, timeout):
    jobs = make_jobs(generated_worlds(SMALL, 1))
    with pytest.raises(SourceError, match="run timeout: must be a number of seconds > 0"):
        sweep(jobs, tmp_path / "results.jsonl", run_timeout=timeout, progress=False)
    assert not (tmp_path / "results.jsonl").exists()


def test_a_run_timeout_is_refused_with_a_scheduler(tmp_path):
    jobs = make_jobs(generated_worlds(SMALL, 1))
    with pytest.raises(SourceError, match="local workers only"):
        sweep(jobs, tmp_path / "r.jsonl", scheduler="tcp://x:1", run_timeout=5, progress=False)


def _slow_sweep_process(tmp_path: Path, out: Path) -> subprocess.Popen:
    """``testbed sweep`` of the slow world and 6 small ones, in its own process group."""
    (tmp_path / "slow.toml").write_text(SLOW_WORLD)
    command = [sys.executable, "-m", "sim", "sweep", str(tmp_path / "slow.toml")]
    command += ["--generate", "6", *SMALL_FLAGS, "--workers", "2", "--no-progress"]
    return _started(subprocess.Popen(
        [*command, "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    ))  # fmt: skip


def _assert_stopped_cleanly(process: subprocess.Popen, signalled: float) -> None:
    """The sweep and every process of its group ended within a few seconds, with exit code
    130, one line and no traceback."""
    _, stderr = process.communicate(timeout=60)
    # Killed workers and multiprocessing's resource tracker go a moment after the sweep.
    while _alive_in_group(process.pid) and time.monotonic() - signalled < 5:
        time.sleep(0.05)
    took = time.monotonic() - signalled
    assert took < 5, f"the sweep took {took:.1f} s to stop: {_alive_in_group(process.pid)}"
    assert process.returncode == 130
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr
    assert stderr.strip().splitlines()[-1].startswith("testbed: interrupted; the finished runs")


def _alive_in_group(pgid: int) -> list[int]:
    """Processes of group `pgid` still running (not zombies, which are dead but unreaped)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                state, _, group = (entry / "stat").read_text().rsplit(")", 1)[1].split()[:3]
            except OSError:
                continue
            if int(group) == pgid and state != "Z":
                alive.append(int(entry.name))
    return alive


@pytest.mark.parametrize(
    ("signum", "to_group"),
    [(signal.SIGINT, True), (signal.SIGTERM, False)],
    ids=["ctrl-c-to-the-group", "sigterm-to-the-sweep"],
)
def test_a_stop_signal_ends_a_sweep_with_a_busy_worker_and_keeps_its_lines(
    tmp_path, signum, to_group
):
    out = tmp_path / "results.jsonl"
    process = _slow_sweep_process(tmp_path, out)
    _wait_for_lines(out, 2, process)  # the slow run keeps one worker busy meanwhile
    before = out.read_text()
    (os.killpg if to_group else os.kill)(process.pid, signum)
    signalled = time.monotonic()

    _assert_stopped_cleanly(process, signalled)

    after = out.read_text()
    assert after.startswith(before) and after.endswith("\n")
    ids = _ids(out)
    assert 2 <= len(ids) <= 6 and not any(i.endswith("slow.toml#exact") for i in ids)
    assert {r["status"] for r in read_results(out)} == {"arrived"}


def test_a_stop_signal_another_thread_takes_waits_for_the_spawn_to_end():
    # numpy's BLAS threads do not block the signals, and Python runs the handler of a signal
    # any thread takes in the main thread: interrupted in the middle of a spawn, a worker is
    # left reading its start-up data from a closed pipe, and prints a traceback.
    waiting, release = threading.Event(), threading.Event()
    other = threading.Thread(target=lambda: (waiting.set(), release.wait()))
    other.start()
    waiting.wait()
    body = []
    try:
        with pytest.raises(KeyboardInterrupt), held_while_spawning():
            signal.pthread_kill(other.ident, signal.SIGINT)
            time.sleep(0.1)  # Python acts on a signal between bytecodes, several times here
            body.append("ran to its end")
    finally:
        release.set()
        other.join()
    assert body == ["ran to its end"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ctrl_c_while_the_workers_start_ends_the_sweep_without_a_traceback(tmp_path):
    out = tmp_path / "results.jsonl"
    process = _slow_sweep_process(tmp_path, out)
    deadline = time.monotonic() + 60
    while not any(
        b"spawn_main" in Path(f"/proc/{pid}/cmdline").read_bytes() for pid in _children(process.pid)
    ):
        assert process.poll() is None and time.monotonic() < deadline, "no worker started"
        time.sleep(0.005)
    os.killpg(process.pid, signal.SIGINT)  # as Ctrl-C does: the sweep and its workers
    signalled = time.monotonic()

    _assert_stopped_cleanly(process, signalled)


# --- the summary ---------------------------------------------------------------------------------


def test_the_summary_counts_statuses_contacts_and_arrival_times_per_method():
    contact = {"time": 1.0, "obstacle": 0, "point": [0, 0, 0]}
    records = [
        {"id": f"w{k}#exact", "method": "exact", "status": "arrived", "arrival_time": t,
         "contacts": []}
        for k, t in enumerate([1.0, 2.0, 3.0, 4.0, 10.0])
    ] + [
        {"id": "w5#exact", "method": "exact", "status": "collided", "arrival_time": None,
         "contacts": [contact, contact]},
        {"id": "w0#tangent-graph", "method": "tangent-graph", "status": ERROR, "error": "x"},
    ]  # fmt: skip
    exact, tangent = summarize(records)
    assert (exact.method, exact.runs, exact.contacts) == ("exact", 6, 2)
    assert exact.statuses == {"arrived": 5, "collided": 1}
    assert exact.success_rate == pytest.approx(5 / 6)
    assert exact.arrival_mean == pytest.approx(4.0)
    assert exact.arrival_median == pytest.approx(3.0)
    assert exact.arrival_p95 == pytest.approx(8.8)
    assert tangent.statuses == {ERROR: 1} and tangent.arrival_mean is None
    table = summary_table([exact, tangent], width=None).splitlines()
    assert table[0].split() == ["arrival", "[s]", "length/exact", "plan", "[ms]"]
    assert table[1].split()[:2] == ["method", "runs"]
    assert table[2].split()[:8] == ["exact", "6", "5", "1", "0", "0", "0", "83.3%"]
    assert table[3].split()[-7:] == ["-"] * 7


# --- the command line ----------------------------------------------------------------------------


def test_the_command_sweeps_files_and_generated_worlds_and_prints_the_summary(
    worlds_folder, capsys
):
    code = main(["sweep", "worlds/a.toml", "--generate", "2", *SMALL_FLAGS, "--method", "all",
                 "--workers", "2", "--out", "results.jsonl", "--no-progress"])  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "9 runs: 9 now, 0 from an earlier sweep; results in results.jsonl"
    rows = out[3:6]
    assert [line.split()[0] for line in rows] == list(planner.METHODS)
    assert all(line.split()[1] == "3" for line in rows)
    assert max(map(len, out[1:])) <= 100
    ids = _ids(worlds_folder.parent / "results.jsonl")
    assert sorted(ids) == sorted(
        f"{world}#{method}"
        for world in ("worlds/a.toml", SMALL.name(0), SMALL.name(1))
        for method in planner.METHODS
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--seed", "3"], "--seed: only apply with --generate N"),
        ([], "nothing to sweep"),
        (["--generate", "2", "--density", "2"], "density: must be in (0, 1)"),
        (["--generate", "2", "--disks", "5", "1"], "disks: must be 0 <= least <= most"),
        (["nothing/*.toml"], "nothing/*.toml: no file matches"),
        (["--generate", "2", "--workers", "0"], "must be an integer >= 1, got '0'"),
        (["--generate", "2", "--run-timeout", "0"], "must be finite and >= 0.001, got 0"),
        (["--generate", "2", "--run-timeout", "nan"], "must be finite and >= 0.001, got nan"),
        (["--generate", "2", "--run-timeout", "soon"], "must be a number, got 'soon'"),
        (
            ["--generate", "2", "--run-timeout", "5", "--scheduler", "tcp://localhost:1"],
            "run timeout: applies to local workers only",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, capsys, argv, message):
    assert main(["sweep", *argv, "--out", str(tmp_path / "r.jsonl")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "r.jsonl").exists()


def test_an_existing_results_file_needs_resume(tmp_path, capsys):
    out = tmp_path / "r.jsonl"
    out.write_text('{"id": "x#exact", "status": "arrived"}\n')
    assert main(["sweep", "--generate", "1", "--out", str(out), "--no-progress"]) == 2
    assert "already holds results; pass --resume" in capsys.readouterr().err
    assert out.read_text() == '{"id": "x#exact", "status": "arrived"}\n'


def test_without_dask_the_scheduler_option_says_what_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    jobs = make_jobs(generated_worlds(SMALL, 1))
    with pytest.raises(SweepError, match=r"pip install \.\[dask\]"):
        sweep(jobs, tmp_path / "r.jsonl", scheduler="tcp://127.0.0.1:1", progress=False)
    code = main(["sweep", "--generate", "1", "--scheduler", "tcp://127.0.0.1:1",
                 "--out", str(tmp_path / "s.jsonl"), "--no-progress"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "pip install .[dask]" in err


def test_a_scheduler_out_of_reach_fails_and_leaves_no_results_file(tmp_path):
    import dask

    out = tmp_path / "results.jsonl"
    jobs = make_jobs(generated_worlds(SMALL, 2), ["exact"])
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}), pytest.raises(SweepError):
        sweep(jobs, out, scheduler="tcp://127.0.0.1:9", progress=False)
    assert not out.exists()
