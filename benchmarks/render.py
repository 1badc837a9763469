"""Frames per second of each renderer, and the wall time a video adds to a run, with `auto`
against each renderer.

Part 1 renders the paper's shortest-path scene from the ``top`` camera with each renderer
(PyBullet's EGL plugin when it loads, and TinyRenderer) at 320x240 and 640x480: frames/s of
``getCameraImage`` of the whole image alone, and of a whole video frame as a run makes it
(only the robot's window rendered into a still background, ground, overlay, H.264).
It first prints the OpenGL renderer the EGL plugin reports, which is what ``auto`` decides by.

Part 2 drives whole runs without a video and then with one at the default size (fitted to
the field) and rate, for ``auto`` and each renderer, in the same process: the paper's scene
as a 10 s run (the robot slowed to 0.6 m/s so that it is still driving at 10 s) and the
corridor of examples/corridor.toml (10 m x 2.6 m, 40 cylinders). It prints the wall time,
what the video adds, the frames and the file size. The target is a 10 s run exported in at
most 15 s.

Usage::

    python benchmarks/render.py [--frames 60] [--repeat 1] [--gif] [--skip-rates]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
from pathlib import Path

from sim.core.quiet import silenced
from sim.core.robot import load_robot_geometry
from sim.core.runner import run
from sim.core.scenario import load_scenario
from sim.core.world import World
from sim.media.renderer import FrameRenderer, probe_egl
from sim.media.video import VideoRecorder, overview_camera, record

ROOT = Path(__file__).resolve().parent.parent
PAPER_SCENE = ROOT / "scenarios" / "paper" / "shortest_path.toml"
CORRIDOR = ROOT / "examples" / "corridor.toml"
SIZES = ((320, 240), (640, 480))
RUN_TIME = 10.0  # [s] of simulated time
RUN_SPEED = 0.6  # [m/s]: the robot is still on its way at 10 s
TARGET_WALL = 15.0  # [s] for a 10 s run


def renderers() -> list[str]:
    return (["egl"] if probe_egl() is not None else []) + ["tiny"]


def ten_second_scenario():
    scenario = load_scenario(PAPER_SCENE)
    robot = dataclasses.replace(scenario.robot, speed=RUN_SPEED)
    sim = dataclasses.replace(scenario.sim, max_time=RUN_TIME)
    return dataclasses.replace(scenario, robot=robot, sim=sim)


@dataclasses.dataclass(frozen=True)
class _State:
    x: float
    y: float
    heading: float


def render_rates(scenario, renderer: str, size: tuple[int, int], frames: int) -> tuple:
    """(frames/s of getCameraImage, frames/s of whole video frames) for one renderer."""
    trajectory = scenario.plan().trajectory
    geometry = load_robot_geometry(scenario.robot.urdf)
    poses = trajectory.sample(trajectory.length / frames)
    with World(scenario.sim.timestep, scenario.obstacles) as world:
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        frame_renderer = FrameRenderer(world, renderer)
        camera = overview_camera(scenario, trajectory, geometry.footprint_radius, *size)
        for _ in range(3):  # warm-up: the EGL plugin compiles its shaders on first use
            frame_renderer.render(camera)
        started = time.perf_counter()
        for _ in range(frames):
            frame_renderer.render(camera)
        render_rate = frames / (time.perf_counter() - started)

    # Whole frames: the recorder as a run's observer, fed a frame time at every call.
    with (
        tempfile.TemporaryDirectory() as folder,
        World(scenario.sim.timestep, scenario.obstacles) as world,
    ):
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        recorder = VideoRecorder(
            Path(folder) / "frames.mp4", scenario, trajectory, geometry.footprint_radius,
            size=size, fps=30.0, renderer=renderer, progress=False,
        )  # fmt: skip
        recorder(world, 0.0, _State(*poses[0]))
        started = time.perf_counter()
        for k, (x, y, heading) in enumerate(poses[1 : frames + 1], start=1):
            recorder(world, k / 30.0, _State(x, y, heading))
        recorder.abort()
        frame_rate = frames / (time.perf_counter() - started)
    return render_rate, frame_rate


def _best(function, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - started)
    return min(times), result


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60, help="frames per rate measurement")
    parser.add_argument("--repeat", type=int, default=1, help="runs per wall-time figure (best)")
    parser.add_argument("--gif", action="store_true", help="also time GIF exports")
    parser.add_argument("--skip-rates", action="store_true", help="skip part 1")
    args = parser.parse_args(argv)
    paper = ten_second_scenario()
    print(f"EGL plugin's OpenGL renderer: {probe_egl() or 'the plugin does not load'}")

    if not args.skip_rates:
        print()
        print("renderer  size      render fps  frame fps")
        for renderer in renderers():
            for size in SIZES:
                # The EGL plugin prints its OpenGL details on stdout, where this table goes.
                with silenced(1):
                    render_rate, frame_rate = render_rates(paper, renderer, size, args.frames)
                label = f"{size[0]}x{size[1]}"
                print(f"{renderer:<9} {label:<9} {render_rate:10.1f} {frame_rate:10.1f}")

    formats = [".mp4", ".gif"] if args.gif else [".mp4"]
    print()
    print(
        f"{'scene':<15} {'sim s':>6} {'format':<6} {'renderer':<13} {'wall s':>7} "
        f"{'+video s':>8} {'frames':>6} {'size':>9} {'MB':>6}"
    )
    for name, scenario in (("paper, 10 s", paper), ("corridor", load_scenario(CORRIDOR))):
        plain, result = _best(lambda scenario=scenario: run(scenario), args.repeat)
        simulated = result.steps * scenario.sim.timestep
        print(
            f"{name:<15} {simulated:6.2f} {'-':<6} {'no video':<13} {plain:7.2f} "
            f"{0.0:8.2f} {'-':>6} {'-':>9} {'-':>6}"
        )
        with tempfile.TemporaryDirectory() as folder:
            for suffix in formats:
                for renderer in ["auto", *renderers()]:
                    path = Path(folder) / f"run{suffix}"

                    def export(scenario=scenario, path=path, renderer=renderer):
                        return record(scenario, path, renderer=renderer, progress=False)

                    wall, (_, video) = _best(export, args.repeat)
                    label = f"auto ({video.renderer})" if renderer == "auto" else renderer
                    size = f"{video.size[0]}x{video.size[1]}"
                    megabytes = os.path.getsize(path) / 1e6
                    print(
                        f"{name:<15} {simulated:6.2f} {suffix[1:]:<6} {label:<13} {wall:7.2f} "
                        f"{wall - plain:8.2f} {video.frames:6d} {size:>9} {megabytes:6.2f}"
                    )
    print()
    print(f"target: a 10 s run exported in at most {TARGET_WALL:.0f} s wall")


if __name__ == "__main__":
    main()
