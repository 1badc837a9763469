"""``testbed run``: drive the simulated robot along a scenario's planned path and report."""

from __future__ import annotations

import argparse
import json
import os

from sim.cli._common import (
    ExitCode,
    add_force_argument,
    add_method_argument,
    add_navigator_arguments,
    add_output_argument,
    add_scenario_argument,
    add_set_argument,
    check_outputs,
    navigator_options,
    overrides,
    print_warnings,
)
from sim.core.output import JSON_DOCUMENT, PNG_IMAGE, VIDEO, atomic_write_bytes, atomic_write_text
from sim.core.scenario import load_scenario
from sim.core.status import RunStatus
from sim.core.trace_file import TRACE_FORMATS
from sim.errors import BadInputError, FailureError, OutputError
from sim.media.renderer import RENDERERS, RendererUnavailableError
from sim.media.video import CAMERAS, VideoError, check_video_options, parse_size

__all__ = ["register", "summary"]

_EXIT_CODES = {
    RunStatus.ARRIVED: ExitCode.OK,
    RunStatus.COLLIDED: ExitCode.FAILURE,
    RunStatus.TIMEOUT: ExitCode.FAILURE,
    RunStatus.NO_PATH: ExitCode.NO_PATH,
}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` command."""
    parser = subparsers.add_parser(
        "run",
        help="simulate the robot along the planned path and report arrival and contacts",
        description="Plan the scenario's path, drive the PyBullet robot along it and print "
        "a one-line summary. --out writes the run's JSON: status (arrived, collided, timeout, "
        "no_path), arrival and ideal time [s], planned and driven length [m], contacts, "
        "minimum clearance and cross-track errors [m], steps, wall time and real-time factor, "
        "the navigator's cycle time, the share of time within 0.1 m of an obstacle, the "
        "speed's mean |dv|/dt and the replans. --navigator drives with another navigator: "
        "replan:M, dwa, dwa-fast or a plugin's, which see the world through the scenario's "
        "lidar (the UST-10 of [sensor.lidar]'s defaults if it declares none). "
        "Exit code 0 if the robot arrived, 1 if it collided or timed out, 3 if no path "
        "reaches the goal; the JSON is written in every case.",
    )
    add_scenario_argument(parser)
    add_method_argument(parser)
    add_navigator_arguments(parser)
    add_output_argument(parser, "--out", help="write the run's JSON to FILE")
    add_output_argument(
        parser, "--figure", suffix=".png",
        help="also draw the run to FILE.png: the driven trace, and for a navigator that "
        "senses its lidar scans, the map it built and every path it planned",
    )  # fmt: skip
    add_output_argument(
        parser, "--video", help="also write a video of the run to FILE, .mp4 or .gif"
    )
    add_output_argument(
        parser, "--trace", suffix=TRACE_FORMATS,
        help="also write the driven trajectory to FILE, .csv or .json: per physics step the "
        "time, pose, speed v and yaw rate omega, wheel speeds, reference point and "
        "cross-track error ('testbed plot --trace' draws it)",
    )  # fmt: skip
    parser.add_argument(
        "--video-size", type=_video_size, default=None, metavar="WxH",
        help="video frame size in pixels (default: 640 on the field's longer side and the "
        "other side fitted to the field, 640x480 for --camera follow; even for MP4)",
    )  # fmt: skip
    parser.add_argument(
        "--fps", type=float, default=None, metavar="N",
        help="video frames per second of simulated time (default: 30 for MP4, 20 for GIF; "
        "GIF at most 50)",
    )  # fmt: skip
    parser.add_argument(
        "--camera", choices=CAMERAS, default="top",
        help="video camera: 'top' frames the whole field from above (default), "
        "'follow' follows the robot",
    )  # fmt: skip
    parser.add_argument(
        "--renderer", choices=RENDERERS, default="auto",
        help="video renderer: 'auto' (default) uses PyBullet's EGL plugin on a GPU and "
        "TinyRenderer on software OpenGL or without the plugin; the summary says which and "
        "why, the JSON's 'renderer' which",
    )  # fmt: skip
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar on stderr while the video renders (it is shown only on a "
        "terminal anyway)",
    )
    add_set_argument(parser)
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def _video_size(text: str) -> tuple[int, int]:
    try:
        return parse_size(text)
    except VideoError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _times(value: float) -> str:
    """A real-time factor with two significant digits, as ``0.25x`` or ``12x``.

    >>> _times(0.2498), _times(3.14159), _times(187.6)
    ('0.25x', '3.1x', '188x')
    """
    if value >= 100:
        return f"{value:.0f}x"
    return f"{float(f'{value:.2g}'):g}x"


def _place(contact) -> str:
    """What and where a contact touched: ``obstacle 3 at (1.234, 0.500)``, or a wall."""
    from sim.core.world import WALLS

    index = contact.obstacle
    what = f"obstacle {index}" if index >= 0 else f"the {WALLS[-1 - index]} wall"
    x, y = contact.point[:2]
    return f"{what} at ({x:.3f}, {y:.3f})"


def summary(result, video=None, timestep: float | None = None, trace=None) -> str:
    """One line on a `sim.core.runner.RunResult`, the `sim.media.video.VideoInfo` of its
    video if one was made, and the trace file written (its path and rows) if one was.

    A run that did not arrive says when it ended: the first contact's time and place, or,
    given the physics `timestep` [s], the time it ran out; else its steps.
    """
    head = f"{result.scenario}: {result.method} {result.status}"
    if result.status == RunStatus.NO_PATH:
        return f"{head}; nothing simulated"
    if result.planned_length is None:
        return _navigated(result, video)
    ideal = "-" if result.ideal_time is None else f"{result.ideal_time:.3f} s"
    if result.arrival_time is not None and result.clock_start is not None:
        timing = (
            f" in {result.arrival_time:.3f} s on BARN's clock (started at "
            f"{result.clock_start:.3f} s; ideal {ideal} from rest)"
        )
    elif result.arrival_time is not None:
        late = (result.arrival_time / result.ideal_time - 1.0) if result.ideal_time else 0.0
        timing = f" in {result.arrival_time:.3f} s (ideal {ideal}, {late:+.2%})"
    elif result.status == RunStatus.COLLIDED and result.contacts:
        first = result.contacts[0]
        timing = f" at {first.time:.3f} s with {_place(first)} (ideal time {ideal})"
    elif timestep is not None:
        timing = f" at {result.steps * timestep:.3f} s (ideal time {ideal})"
    else:
        timing = f" after {result.steps} steps (ideal time {ideal})"
    clearance = (
        f"clearance {result.min_clearance * 1e3:.1f} mm; "
        if result.min_clearance is not None
        else ""
    )
    touched = sorted({contact.obstacle for contact in result.contacts})
    if touched:
        contacts = f"touched {'obstacle' if len(touched) == 1 else 'obstacles'} {touched}"
    else:
        contacts = "no contacts"
    speed = f" at {_times(result.realtime_factor)} real time" if result.realtime_factor else ""
    corners = "" if result.corners == "none" else f" ({result.corners} corners)"
    metric = "" if result.nav_metric is None else f"; metric {result.nav_metric:.4f}"
    line = (
        f"{head}{timing}{metric}; path {result.planned_length:.3f} m{corners}, driven "
        f"{result.driven_length:.3f} m; cross-track max {result.max_cross_track_error * 1e3:.1f}"
        f" mm, rms {result.rms_cross_track_error * 1e3:.1f} mm; {clearance}{contacts}; "
        f"{result.steps} steps{speed}"
    )
    if trace is not None:
        path, rows = trace
        line += f"; trace {path} ({rows} rows)"
    if video:
        width, height = video.size
        line += (
            f"; video {video.path} ({video.frames} frames, {width}x{height} at "
            f"{video.fps:g} fps; {video.renderer} renderer: {video.reason})"
        )
    return line


def _navigated(result, video) -> str:
    """The summary of a run whose navigator planned for itself (no one planned path)."""
    head = f"{result.scenario}: {result.navigator} {result.status}"
    if result.arrival_time is not None and result.clock_start is not None:
        timing = f" in {result.arrival_time:.3f} s on BARN's clock"
    elif result.arrival_time is not None:
        timing = f" in {result.arrival_time:.3f} s"
    else:
        timing = f" after {result.steps} steps"
    metric = "" if result.nav_metric is None else f"; metric {result.nav_metric:.4f}"
    touched = sorted({contact.obstacle for contact in result.contacts})
    contacts = f"touched {touched}" if touched else "no contacts"
    cycle = "" if result.cycle_time_mean is None else (
        f"; cycle {1e3 * result.cycle_time_mean:.3g} ms (p99 {1e3 * result.cycle_time_p99:.3g})"
    )  # fmt: skip
    replans = "" if result.replans is None else f"; {result.replans} replans"
    mapped = ""
    if result.map_error is not None:
        error = result.map_error
        mapped = (
            f"; map {error.mapped} disks ({error.missed} of {error.seen} seen missed, "
            f"{error.invented} invented, {error.duplicates} twice)"
        )
    clearance = "" if result.min_clearance is None else (
        f"; clearance {result.min_clearance * 1e3:.1f} mm"
    )  # fmt: skip
    line = (
        f"{head}{timing}{metric}; driven {result.driven_length:.3f} m{clearance}; {contacts}"
        f"{cycle}{replans}{mapped}; {result.steps} steps"
    )
    if video:
        line += f"; video {video.path} ({video.frames} frames, {video.renderer} renderer)"
    return line


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed run``."""
    video = args.video
    outputs = [(flag, path) for flag, path in (("--out", args.out), ("--video", video),
               ("--trace", args.trace), ("--figure", args.figure)) if path is not None]  # fmt: skip
    for k, (flag, path) in enumerate(outputs):
        for other, second in outputs[k + 1 :]:
            if os.path.realpath(path) == os.path.realpath(second):
                raise BadInputError(f"{flag} and {other} both name {path}")
    if video is not None:
        check_video_options(video, args.video_size, args.fps, args.camera, args.renderer)
    scenario = load_scenario(args.scenario, overrides(args))
    check_outputs(
        args,
        [(args.out, JSON_DOCUMENT), (video, VIDEO), (args.figure, PNG_IMAGE)],
        [scenario.path, scenario.robot.urdf],
    )
    import dataclasses

    from sim.core.observers import TraceRecorder
    from sim.core.runner import run

    if args.navigator_options and args.navigator is None:
        raise BadInputError("--navigator-option needs --navigator")
    if args.navigator is not None:
        from sim.core.navigators import navigator_info

        info_ = navigator_info(args.navigator)
        if args.method is not None and not (info_.oracle and info_.method == args.method):
            raise BadInputError("give --method or --navigator, not both")
        if not info_.oracle or args.figure is not None:
            return _navigate(args, scenario, video)
        args.method = info_.method
    if args.figure is not None:
        return _navigate(args, scenario, video)
    plan = scenario.plan(args.method)
    recorder = TraceRecorder() if args.trace is not None else None
    observers = [recorder] if recorder is not None else []
    info = None
    if video is None:
        result = run(scenario, plan=plan, observers=observers)
    else:
        from sim.media.video import record

        try:
            result, info = record(
                scenario, video, plan=plan, size=args.video_size, fps=args.fps,
                camera=args.camera, renderer=args.renderer, walls=scenario.field.bounds,
                progress=False if args.no_progress else None, observers=observers,
            )  # fmt: skip
        except RendererUnavailableError as err:
            raise FailureError(str(err)) from err
        except OSError as err:
            raise OutputError(f"cannot write {video}: {err.strerror or err}") from err
    # Planned here, as run() would have: the same plan, and its planning time.
    result = dataclasses.replace(result, plan_time_s=plan.plan_time)
    print_warnings("run", scenario.path, result.warnings)
    if args.out is not None:
        document = result.to_json()
        document["renderer"] = info.renderer if info is not None else None
        text = json.dumps(document, indent=2, allow_nan=False) + "\n"
        atomic_write_text(args.out, text)
    written = None
    if recorder is not None and result.status != RunStatus.NO_PATH:
        from sim.core.trace_file import write_trace

        about = {
            "scenario": result.scenario, "method": result.method, "status": str(result.status),
            "robot": result.robot, "contacts": [c.to_json() for c in result.contacts],
        }  # fmt: skip
        rows = write_trace(args.trace, recorder.trace(), plan.trajectory, about)
        written = (args.trace, rows)
    line = summary(result, info, timestep=float(scenario.sim.timestep), trace=written)
    if video is not None and info is None:
        line += "; no video"
    if args.trace is not None and written is None:
        line += "; no trace"
    print(line)
    return _EXIT_CODES[result.status]


def _navigate(args: argparse.Namespace, scenario, video) -> ExitCode:
    """A run by a navigator of `sim.core.navigators`, with its video and figure."""
    from sim.core.navigators import make_navigator, navigator_info, with_lidar
    from sim.core.runner import navigate

    name = args.navigator or f"oracle:{args.method or scenario.planner.method}"
    info_ = navigator_info(name)
    sensing = with_lidar(scenario) if info_.senses else scenario
    navigator = make_navigator(name, sensing, **navigator_options(args))
    observers = []
    recorder = None
    if video is not None:
        from sim.media.video import navigation_recorder

        recorder = navigation_recorder(
            sensing, video, navigator, size=args.video_size, fps=args.fps,
            camera=args.camera, renderer=args.renderer,
            progress=False if args.no_progress else None,
        )  # fmt: skip
        observers.append(recorder)
    trace = None
    if args.figure is not None:
        from sim.media.navigation import NavigationTrace

        trace = NavigationTrace()
        observers.append(trace)
    from sim.core.observers import TraceRecorder

    traced = TraceRecorder() if args.trace is not None else None
    if traced is not None:
        observers.append(traced)
    try:
        result = navigate(scenario, name, navigator=navigator, observers=observers)
    except RendererUnavailableError as err:
        raise FailureError(str(err)) from err
    except OSError as err:
        raise OutputError(f"cannot write {video}: {err.strerror or err}") from err
    print_warnings("run", scenario.path, result.warnings)
    info = recorder.info if recorder is not None else None
    if args.out is not None:
        document = result.to_json()
        document["renderer"] = info.renderer if info is not None else None
        atomic_write_text(args.out, json.dumps(document, indent=2, allow_nan=False) + "\n")
    if trace is not None:
        from sim.media.navigation import render_navigation

        atomic_write_bytes(args.figure, render_navigation(sensing, navigator, trace, result))
    line = summary(result, info)
    if traced is not None:
        from sim.core.trace_file import write_trace

        about = {
            "scenario": result.scenario, "navigator": result.navigator,
            "status": str(result.status), "robot": result.robot,
            "contacts": [c.to_json() for c in result.contacts],
        }  # fmt: skip
        rows = write_trace(args.trace, traced.trace(), None, about)
        line += f"; trace {args.trace} ({rows} rows)"
    if args.figure is not None:
        line += f"; figure {args.figure}"
    print(line + ("; no video" if video is not None and info is None else ""))
    return _EXIT_CODES[result.status]
