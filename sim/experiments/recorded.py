"""What a sweep's rows record beyond the run's result: the planner's settings, when and by
which command the row was made, and the run's trace and video files.

A trace (`sim.core.trace_file`) and a video (`sim.media.video`) are recorded by observers of
the sweep's own run, never by a second one; the row names each file relative to the
results file's folder, so that the folder can be moved whole.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sim.core.runner import RunResult
    from sim.core.scenario import Scenario

__all__ = [
    "MEDIA_KEYS",
    "VIDEO_FORMATS",
    "RunMedia",
    "media_stem",
    "now",
    "planner_settings",
    "run_with_media",
    "stamped",
]

#: The row keys that name a run's files.
MEDIA_KEYS: tuple[str, ...] = ("trace", "video")
#: The video formats a sweep writes, by extension.
VIDEO_FORMATS: tuple[str, ...] = (".mp4", ".gif")


def now() -> str:
    """The time now in UTC, to the second, as ISO 8601 (``2025-06-01T12:00:00+00:00``)."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def planner_settings(scenario: Scenario, method: str) -> dict[str, Any]:
    """What `method` planned with on `scenario`: the clearance [m], the inflation [m] (robot
    radius plus clearance), the DDA step [m] and the method's options, by name.

    Examples
    --------
    >>> from sim.core.scenario import parse_scenario
    >>> scenario = parse_scenario({"robot": {"start": [0, 0], "radius": 0.2},
    ...                            "goal": {"position": [1, 0]}}, "w.toml")
    >>> planner_settings(scenario, "exact")
    {'clearance': 0.02, 'inflation': 0.22, 'resolution': 0.005, 'turn_radius': 0.3}
    """
    spec = scenario.planner
    return {
        "clearance": spec.clearance,
        "inflation": round(scenario.robot_radius() + spec.clearance, 12),
        "resolution": spec.resolution,
        **spec.options_for(method),
    }


def media_stem(job_id: str, scenario: Scenario) -> str:
    """A file name (without extension) for the media of the run `job_id` of `scenario`: the
    id and the robot made safe for any file system, and a hash that keeps apart the runs of
    two sweeps of one job list with another robot, speed or ``--set``.

    Examples
    --------
    >>> from sim.core.scenario import parse_scenario
    >>> scenario = parse_scenario({"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]}},
    ...                           "w.toml")
    >>> media_stem("worlds/world_0/run_0#exact", scenario)[:-9]
    'worlds_world_0_run_0_exact_diffbot'
    """
    robot = scenario.robot
    what = json.dumps([job_id, robot.name, robot.speed, list(map(list, scenario.overrides))])
    digest = hashlib.sha1(what.encode("utf-8")).hexdigest()[:8]
    safe = re.sub(r"[^A-Za-z0-9.-]+", "_", f"{job_id}_{robot.name}").strip("_.")
    return f"{safe}-{digest}"


@dataclass(frozen=True, slots=True)
class RunMedia:
    """Which files each run of a sweep writes.

    Attributes
    ----------
    traces : str or None
        Folder of the trace files (``.csv``, see `sim.core.trace_file`); None for none.
    videos : str or None
        Folder of the videos; None for none.
    video_format : str
        ``.mp4`` or ``.gif``.
    relative_to : str or None
        The results file's folder: rows name their files relative to it (absolute if None).
    """

    traces: str | None = None
    videos: str | None = None
    video_format: str = ".mp4"
    relative_to: str | None = None

    def __post_init__(self) -> None:
        if self.video_format not in VIDEO_FORMATS:
            choices = ", ".join(VIDEO_FORMATS)
            raise ValueError(f"video format: must be one of {choices}, got {self.video_format!r}")

    @property
    def active(self) -> bool:
        return self.traces is not None or self.videos is not None

    def _named(self, path: Path) -> str:
        if self.relative_to is None:
            return path.resolve().as_posix()
        return Path(os.path.relpath(path.resolve(), Path(self.relative_to).resolve())).as_posix()


def run_with_media(
    scenario: Scenario, method: str, job_id: str, media: RunMedia
) -> tuple[RunResult, dict[str, str]]:
    """Run `scenario` with `method` as `sim.core.runner.run` does, with the observers that
    write its trace and video into `media`'s folders; returns the result and the files
    written, by `MEDIA_KEYS` (relative to `media.relative_to`). A run that found no path
    writes nothing."""
    from sim.core.observers import TraceRecorder
    from sim.core.runner import run

    plan = scenario.plan(method)
    stem = media_stem(job_id, scenario)
    recorder = TraceRecorder() if media.traces is not None else None
    observers = [recorder] if recorder is not None else []
    files: dict[str, str] = {}
    if media.videos is not None and plan.found:
        from sim.media.video import record

        video = Path(media.videos) / f"{stem}{media.video_format}"
        result, info = record(
            scenario, video, plan=plan, progress=False, walls=scenario.field.bounds,
            observers=observers,
        )  # fmt: skip
        if info is not None:
            files["video"] = media._named(video)
    else:
        result = run(scenario, plan=plan, observers=observers)
    result = dataclasses.replace(result, plan_time_s=plan.plan_time)
    if recorder is not None and plan.found:
        from sim.core.trace_file import write_trace

        trace = Path(media.traces or ".") / f"{stem}.csv"
        write_trace(trace, recorder.trace(), plan.trajectory)
        files["trace"] = media._named(trace)
    return result, {key: files[key] for key in MEDIA_KEYS if key in files}


def stamped(record: Mapping[str, Any], command: str | None) -> dict[str, Any]:
    """`record` with the ``date`` it was written (`now`) and the ``command`` that made it."""
    extra: dict[str, Any] = {"date": now()}
    if command is not None:
        extra["command"] = command
    return {**record, **extra}
