"""Frames per second of each renderer, and the wall time a video adds to a run.

Part 1 renders the paper's shortest-path scene from the ``top`` camera with each renderer
(PyBullet's EGL plugin when it loads, and TinyRenderer) at 320x240 and 640x480: frames/s of
``getCameraImage`` alone, and of a whole video frame (render, ground, overlay, H.264).

Part 2 drives a 10 s run (the same scene, the robot slowed to 0.6 m/s so that it is still
driving when the run stops at 10 s) without a video and then with a 640x480, 30 fps MP4,
in the same process, and prints both wall times. The target is a 10 s run exported in at
most 15 s.

Usage::

    python benchmarks/render.py [--frames 60] [--repeat 1] [--gif]
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import tempfile
import time
from pathlib import Path

from sim.core.quiet import silenced
from sim.core.robot import load_robot_geometry
from sim.core.runner import run
from sim.core.scenario import load_scenario
from sim.core.world import World
from sim.media.video import FrameRenderer, VideoRecorder, overview_camera, record

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "paper" / "shortest_path.toml"
SIZES = ((320, 240), (640, 480))
RUN_TIME = 10.0  # [s] of simulated time
RUN_SPEED = 0.6  # [m/s]: the robot is still on its way at 10 s
TARGET_WALL = 15.0  # [s]


def renderers() -> list[str]:
    found = importlib.util.find_spec("eglRenderer") is not None
    return (["egl"] if found else []) + ["tiny"]


def ten_second_scenario():
    scenario = load_scenario(SCENARIO)
    robot = dataclasses.replace(scenario.robot, speed=RUN_SPEED)
    sim = dataclasses.replace(scenario.sim, max_time=RUN_TIME)
    return dataclasses.replace(scenario, robot=robot, sim=sim)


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
            Path(folder) / "frames.mp4", scenario, trajectory, size=size, fps=30.0,
            renderer=renderer, robot_radius=geometry.footprint_radius, progress=False,
        )  # fmt: skip
        state = _State(*poses[0])
        recorder(world, 0.0, state)
        started = time.perf_counter()
        for k, (x, y, heading) in enumerate(poses[1 : frames + 1], start=1):
            recorder(world, k / 30.0, _State(x, y, heading))
        recorder.abort()
        frame_rate = frames / (time.perf_counter() - started)
    return render_rate, frame_rate


@dataclasses.dataclass(frozen=True)
class _State:
    x: float
    y: float
    heading: float


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60, help="frames per rate measurement")
    parser.add_argument("--repeat", type=int, default=1, help="runs per wall-time figure (best)")
    parser.add_argument("--gif", action="store_true", help="also time a GIF export")
    args = parser.parse_args(argv)
    scenario = ten_second_scenario()

    print("renderer  size      render fps  frame fps")
    for renderer in renderers():
        for size in SIZES:
            # The EGL plugin prints its OpenGL details on stdout, where this table goes.
            with silenced(1):
                render_rate, frame_rate = render_rates(scenario, renderer, size, args.frames)
            label = f"{size[0]}x{size[1]}"
            print(f"{renderer:<9} {label:<9} {render_rate:10.1f} {frame_rate:10.1f}")

    def best(function) -> tuple[float, object]:
        times, result = [], None
        for _ in range(args.repeat):
            started = time.perf_counter()
            result = function()
            times.append(time.perf_counter() - started)
        return min(times), result

    print()
    plain, result = best(lambda: run(scenario))
    duration = result.steps * scenario.sim.timestep
    print(f"{duration:.1f} s run ({result.status}), no video:     {plain:6.2f} s wall")
    formats = [".mp4", ".gif"] if args.gif else [".mp4"]
    with tempfile.TemporaryDirectory() as folder:
        for renderer in ["auto", *renderers()]:
            for suffix in formats:
                path = Path(folder) / f"run{suffix}"

                def export(path=path, renderer=renderer):
                    return record(
                        scenario, path, size=(640, 480), fps=30.0, renderer=renderer,
                        progress=False,
                    )  # fmt: skip

                wall, filmed = best(export)
                verdict = "within" if wall <= TARGET_WALL else "over"
                name = f"{renderer} ({filmed.renderer})" if renderer == "auto" else renderer
                print(
                    f"{duration:.1f} s run, 640x480 30 fps {suffix[1:]:<3} {name:<11}: "
                    f"{wall:6.2f} s wall, +{wall - plain:5.2f} s, {verdict} the "
                    f"{TARGET_WALL:.0f} s target"
                )


if __name__ == "__main__":
    main()
