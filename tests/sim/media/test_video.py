"""Offscreen video export: frame count, size, the drawn path, obstacles, contacts, atomicity.

Runs are short (1.5 s of simulated time) and frames small, so the whole file takes seconds.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os

import imageio.v3 as iio
import networkx as nx
import numpy as np
import pytest

import planner
from planner import Line, Plan, PlanStatus, SearchTree, Trajectory
from sim.core.metrics import TIMING_KEYS
from sim.core.robot import load_robot_geometry
from sim.core.runner import Contact, run
from sim.core.scenario import parse_scenario
from sim.core.world import World
from sim.media.camera import Camera, follow_camera
from sim.media.overlay import CONTACT_RGB, PATH_RGB, Overlay
from sim.media.renderer import FrameRenderer
from sim.media.video import (
    VideoError,
    check_video_options,
    overview_camera,
    parse_size,
    record,
)

DURATION = 1.5  # [s] of simulated time per run: the runs time out here
OBSTACLE = {"center": [1.0, 0.45], "radius": 0.25}
EGL = pytest.param(
    "egl",
    marks=pytest.mark.skipif(
        __import__("importlib").util.find_spec("eglRenderer") is None,
        reason="PyBullet's eglRenderer plugin is not installed",
    ),
)


def _scenario(obstacles=(OBSTACLE,), max_time=DURATION, goal=(2.4, 0.9)):
    data = {
        "name": "video-test",
        "robot": {"start": [0.0, 0.0], "heading": 0.3, "speed": 0.8, "accel": 1.0},
        "goal": {"position": list(goal), "tolerance": 0.05},
        "planner": {"method": "exact", "clearance": 0.03},
        "obstacles": list(obstacles),
        "sim": {"timestep": 1.0 / 240.0, "max_time": max_time},
    }
    return parse_scenario(data, "video-test.toml")


@pytest.fixture(scope="module")
def scenario():
    return _scenario()


@pytest.fixture(scope="module")
def plan(scenario):
    return planner.plan(scenario.problem(scenario.robot_radius()), "exact")


def _frames(path) -> np.ndarray:
    if str(path).endswith(".mp4"):
        return np.stack(list(iio.imiter(path, plugin="FFMPEG")))
    return iio.imread(path, index=None)[..., :3]


def _expected_frames(result, fps: float) -> int:
    duration = result.steps / 240.0
    return math.floor(duration * fps + 1e-9) + 1


def _near_colour(frame, pixels, colour, tolerance, reach=2) -> np.ndarray:
    """For each pixel (column, row), whether some pixel within `reach` has `colour`."""
    height, width = frame.shape[:2]
    hits = []
    for column, row in np.rint(pixels).astype(int):
        r0, r1 = max(row - reach, 0), min(row + reach + 1, height)
        c0, c1 = max(column - reach, 0), min(column + reach + 1, width)
        patch = frame[r0:r1, c0:c1].astype(float)
        distance = np.linalg.norm(patch - np.asarray(colour, dtype=float), axis=-1)
        hits.append(patch.size > 0 and distance.min() < tolerance)
    return np.array(hits)


# --- the exported file ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("suffix", "size", "fps", "renderer"),
    [
        (".mp4", (320, 240), 10.0, "tiny"),
        (".gif", (200, 150), 30.0, "tiny"),
        pytest.param(".mp4", (320, 240), 10.0, "egl", marks=EGL.marks),
        pytest.param(".gif", (160, 120), 12.0, "egl", marks=EGL.marks),
    ],
)
def test_video_frames_size_and_path(tmp_path, scenario, plan, suffix, size, fps, renderer):
    path = tmp_path / f"run{suffix}"
    result, video = record(scenario, path, plan=plan, size=size, fps=fps, renderer=renderer)
    assert video.renderer == renderer and video.frames == _expected_frames(result, fps)
    assert result.status == "timeout"
    frames = _frames(path)

    duration = result.steps / 240.0
    assert duration == pytest.approx(DURATION)
    assert abs(len(frames) - duration * fps) <= 1
    assert len(frames) == _expected_frames(result, fps)
    assert frames.shape[1:] == (size[1], size[0], 3)

    # The planned path, projected through the camera's own matrices, is drawn in the path
    # colour in the first frame; the same curve shifted off the path is not.
    camera = overview_camera(scenario, plan.trajectory, scenario.robot_radius(), *size)
    points = plan.trajectory.sample(0.02)[:, :2]
    points = points[np.hypot(*(points - scenario.robot.start).T) > 0.15]  # off the robot
    tolerance = 70.0 if suffix == ".mp4" else 40.0
    on_path = _near_colour(frames[0], camera.project(points), PATH_RGB, tolerance)
    assert on_path.mean() > 0.9
    off_path = camera.project(points + np.array([0.0, -0.2]))
    shifted = _near_colour(frames[0], off_path, PATH_RGB, tolerance)
    assert shifted.mean() < 0.1

    assert not [name for name in os.listdir(tmp_path) if name != path.name]


def test_gif_frame_delays_keep_the_run_s_pace(tmp_path, scenario, plan):
    path = tmp_path / "run.gif"
    result, _ = record(scenario, path, plan=plan, size=(96, 72), fps=30.0, renderer="tiny")
    count = len(_frames(path))
    delays = [iio.immeta(path, index=k)["duration"] for k in range(count)]
    # Whole centiseconds: 30 fps alternates 30 and 40 ms, and the total stays on time.
    assert set(delays) <= {30, 40}
    assert sum(delays) == pytest.approx(1000.0 * count / 30.0, abs=10.0)
    assert count == _expected_frames(result, 30.0)


@pytest.mark.parametrize("renderer", ["tiny", EGL])
def test_obstacles_and_robot_are_rendered(tmp_path, scenario, plan, renderer):
    path = tmp_path / "run.gif"
    size = (160, 120)
    record(scenario, path, plan=plan, size=size, fps=5.0, renderer=renderer)
    first = _frames(path)[0].astype(int)
    camera = overview_camera(scenario, plan.trajectory, scenario.robot_radius(), *size)
    column, row = np.rint(camera.project([OBSTACLE["center"]])[0]).astype(int)
    obstacle = first[row, column]
    column, row = np.rint(camera.project([(2.4, -0.1)])[0]).astype(int)
    ground = first[row, column]
    # Slate grey cylinder against the light ground.
    assert ground.min() > 200
    assert obstacle.max() < 170 and np.ptp(obstacle) < 40


def test_contacts_are_marked(tmp_path):
    # A straight plan through the obstacle: the robot drives into it.
    scenario = _scenario(goal=(2.0, 0.0), obstacles=({"center": [1.0, 0.0], "radius": 0.2},))
    problem = scenario.problem(scenario.robot_radius())
    trajectory = Trajectory([Line(scenario.robot.start, scenario.goal.position)])
    straight = Plan(
        "straight", PlanStatus.FOUND, problem, trajectory, SearchTree(nx.DiGraph(), 1), 0.0
    )
    scenario = dataclasses.replace(scenario, robot=dataclasses.replace(scenario.robot, heading=0.0))
    path = tmp_path / "crash.mp4"
    size = (320, 240)
    result, _ = record(
        scenario, path, plan=straight, size=size, fps=10.0, renderer="tiny", check=False
    )
    assert result.status == "collided" and result.contacts
    frames = _frames(path)
    assert len(frames) == _expected_frames(result, 10.0)
    camera = overview_camera(scenario, trajectory, scenario.robot_radius(), *size)
    point = camera.project([result.contacts[0].point])
    assert _near_colour(frames[-1], point, CONTACT_RGB, 70.0, reach=3).all()
    assert not _near_colour(frames[0], point, CONTACT_RGB, 70.0, reach=3).any()


def test_follow_camera_tracks_the_robot(tmp_path, scenario, plan):
    path = tmp_path / "follow.mp4"
    result, _ = record(
        scenario, path, plan=plan, size=(160, 120), fps=6.0, camera="follow", renderer="tiny"
    )
    frames = _frames(path)
    assert len(frames) == _expected_frames(result, 6.0)
    # The robot stays at the image centre while the scene moves under it.
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 3.0
    camera = follow_camera(*scenario.robot.start, 160, 120)
    np.testing.assert_allclose(camera.project([scenario.robot.start])[0], (79.5, 59.5))


def test_the_video_does_not_change_the_run(tmp_path, scenario, plan):
    plain = run(scenario, plan=plan).to_json()
    filmed, video = record(scenario, tmp_path / "run.gif", plan=plan, size=(64, 48), fps=5.0)
    filmed = filmed.to_json()
    assert video.renderer in ("egl", "tiny")
    for key in TIMING_KEYS:
        plain.pop(key)
        filmed.pop(key)
    assert filmed == plain


def test_a_failed_export_leaves_the_old_file_and_nothing_else(
    tmp_path, scenario, plan, monkeypatch
):
    path = tmp_path / "run.mp4"
    path.write_bytes(b"previous video")
    calls = []

    def broken(self, image, camera, state):
        calls.append(state)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return np.asarray(image)

    monkeypatch.setattr(Overlay, "draw", broken)
    with pytest.raises(OSError, match="No space"):
        record(scenario, path, plan=plan, size=(64, 48), fps=10.0, renderer="tiny")
    assert path.read_bytes() == b"previous video"
    assert os.listdir(tmp_path) == ["run.mp4"]


def test_no_path_writes_no_video(tmp_path):
    # The goal is walled in by a ring of obstacles.
    ring = [
        {"center": [3.0 + 0.6 * math.cos(a), 0.6 * math.sin(a)], "radius": 0.25}
        for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)
    ]
    scenario = _scenario(obstacles=ring, goal=(3.0, 0.0))
    result, video = record(scenario, tmp_path / "none.mp4", size=(64, 48))
    assert result.status == "no_path" and video is None
    assert os.listdir(tmp_path) == []


# --- cameras and projection ----------------------------------------------------------------------


@pytest.mark.parametrize("camera_kind", ["top", "follow"])
@pytest.mark.parametrize("renderer", ["tiny", EGL])
def test_projection_matches_the_rendered_image(scenario, plan, camera_kind, renderer):
    geometry = load_robot_geometry()
    start = (0.7, -0.2)
    with World(obstacles=scenario.obstacles) as world:
        world.add_robot(geometry, start, 0.0)
        frames = FrameRenderer(world, renderer)
        if camera_kind == "top":
            camera = overview_camera(scenario, plan.trajectory, 0.1, 200, 150)
        else:
            camera = follow_camera(*start, 200, 150)
        rgb, background = frames.render(camera)
    assert rgb.shape == (150, 200, 3) and background.any()
    blue = (rgb[:, :, 2].astype(int) > rgb[:, :, 0].astype(int) + 60) & ~background
    rows, columns = np.nonzero(blue)
    # The shell's top disc, seen from above, is centred on the robot's axis.
    top = camera.project([(*start, 0.022 + 0.045)])[0]
    assert len(rows) > 10
    np.testing.assert_allclose((columns.mean(), rows.mean()), top, atol=2.0)


def test_polylines_are_clipped_behind_the_camera():
    camera = follow_camera(0.0, 0.0, 160, 120)
    # From far in front of the robot to far behind the camera, through it.
    pieces = camera.polylines([(0.0, 5.0), (0.0, 0.0), (0.0, -20.0)])
    assert pieces
    for piece in pieces:
        assert np.isfinite(piece).all()
        assert np.abs(piece).max() < 4 * 160
    # Wholly behind the camera: nothing to draw.
    assert camera.polylines([(0.0, -10.0), (1.0, -12.0)]) == []
    assert np.isnan(camera.project([(0.0, -10.0)])).all()


def test_camera_matrices_round_trip():
    camera = overview_camera(_scenario(), None, 0.1, 64, 48)
    assert isinstance(camera, Camera)
    assert len(camera.view) == 16 and len(camera.projection) == 16
    # +x is right and +y up in the image.
    a, b, c = camera.project([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])
    assert b[0] > a[0] and abs(b[1] - a[1]) < 1e-6
    assert c[1] < a[1] and abs(c[0] - a[0]) < 1e-6


# --- options -------------------------------------------------------------------------------------


def test_parse_size():
    assert parse_size("640x480") == (640, 480)
    assert parse_size("320X240") == (320, 240)
    for bad in ("640", "640x", "ax480", "640x480x3", "-640x480"):
        with pytest.raises(VideoError, match="size"):
            parse_size(bad)


@pytest.mark.parametrize(
    ("path", "options", "message"),
    [
        ("out.avi", {}, "must end in .mp4 or .gif"),
        ("out.mp4", {"size": (641, 480)}, "even width and height"),
        ("out.mp4", {"size": (8, 480)}, "width must be 16 to 4096"),
        ("out.gif", {"fps": 60.0}, "fps: must be > 0 and <= 50"),
        ("out.mp4", {"fps": 0.0}, "fps"),
        ("out.mp4", {"camera": "side"}, "camera: must be one of top, follow"),
        ("out.mp4", {"renderer": "vulkan"}, "renderer: must be one of auto, egl, tiny"),
    ],
)
def test_bad_options_are_refused_before_any_work(path, options, message):
    with pytest.raises(VideoError, match=message):
        check_video_options(path, **options)


def test_odd_sizes_are_fine_for_gif():
    check_video_options("out.gif", size=(161, 121), fps=50.0)


# --- the command line ----------------------------------------------------------------------------


def test_cli_run_writes_a_video_and_names_the_renderer(tmp_path, capsys):
    from sim.cli import main

    scenario_file = tmp_path / "short.toml"
    scenario_file.write_text(
        'name = "short"\n'
        "[robot]\nstart = [0.0, 0.0]\nheading = 0.3\nspeed = 0.8\n"
        "[goal]\nposition = [2.4, 0.9]\ntolerance = 0.05\n"
        "[[obstacles]]\ncenter = [1.0, 0.45]\nradius = 0.25\n"
        f"[sim]\nmax_time = {DURATION}\n"
    )
    video = tmp_path / "short.gif"
    out = tmp_path / "short.json"
    code = main(
        [
            "run", str(scenario_file), "--video", str(video), "--video-size", "96x72",
            "--fps", "8", "--camera", "follow", "--renderer", "tiny", "--out", str(out),
            "--no-progress",
        ]
    )  # fmt: skip
    assert code == 1  # timed out
    data = json.loads(out.read_text())
    assert data["renderer"] == "tiny"
    frames = _frames(video)
    assert frames.shape[1:] == (72, 96, 3)
    assert len(frames) == math.floor(data["steps"] / 240.0 * 8 + 1e-9) + 1
    captured = capsys.readouterr()
    assert f"video {video} ({len(frames)} frames, 96x72 at 8 fps; tiny renderer: asked for)" in (
        captured.out
    )
    assert "GL_" not in captured.out and f"video {video.name}" not in captured.err


def test_the_summary_prints_the_digits_a_number_needs(scenario, plan):
    from sim.cli.run import summary

    result = run(scenario, plan=plan)
    slow = dataclasses.replace(result, realtime_factor=0.2498)
    assert summary(slow).endswith(f"{result.steps} steps at 0.25x real time")
    assert summary(dataclasses.replace(result, realtime_factor=3.14159)).endswith(" 3.1x real time")
    assert summary(dataclasses.replace(result, realtime_factor=187.6)).endswith(" 188x real time")
    touched = dataclasses.replace(result, contacts=(Contact(0.5, 0, (1.0, 0.2, 0.1)),))
    assert "touched obstacle [0]" in summary(touched)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--video", "x.avi"], "must end in .mp4 or .gif"),
        (["--video", "x.mp4", "--video-size", "641x480"], "even width and height"),
        (["--video", "x.mp4", "--video-size", "big"], "WIDTHxHEIGHT"),
        (["--video", "x.gif", "--fps", "99"], "fps"),
    ],
)
def test_cli_refuses_bad_video_options(tmp_path, capsys, arguments, message):
    from sim.cli import main

    scenario_file = tmp_path / "s.toml"
    scenario_file.write_text(
        "[robot]\nstart = [0.0, 0.0]\nheading = 0.0\nspeed = 0.8\n"
        "[goal]\nposition = [1.0, 0.0]\ntolerance = 0.05\n"
    )
    arguments = [a if not a.startswith("x.") else str(tmp_path / a) for a in arguments]
    assert main(["run", str(scenario_file), *arguments]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.glob("x.*"))
