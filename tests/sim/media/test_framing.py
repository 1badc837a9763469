"""What a viewer sees in a video: the field filling the frame at any world size, a robot
marker big enough to show its heading, walls, the final frame's stamp, GIF palette and pace,
the renderer choice and the progress bar. Runs are a fraction of a second of simulated time.
"""

from __future__ import annotations

import dataclasses
import math

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

import planner
from sim.core.robot import load_robot_geometry
from sim.core.scenario import load_scenario, parse_scenario
from sim.core.world import World
from sim.media.overlay import (
    GOAL_RGB,
    PATH_RGB,
    ROBOT_RGB,
    WALL_RGB,
    Overlay,
    bands,
)
from sim.media.renderer import FrameRenderer, is_software_gl, probe_egl
from sim.media.video import overview_camera, record
from tests import ROOT

CORRIDOR = ROOT / "examples" / "corridor.toml"


def _frames(path) -> np.ndarray:
    if str(path).endswith(".mp4"):
        return np.stack(list(iio.imiter(path, plugin="FFMPEG")))
    return iio.imread(path, index=None)[..., :3]


def _slate(frame, min_pixels: int = 20) -> np.ndarray:
    """Pixels of the rendered slate-grey cylinders (dark, bluish grey, unsaturated), in blobs
    of at least `min_pixels`: a stray anti-aliased pixel of text is not a cylinder."""
    rgb = frame.astype(int)
    bluish = rgb[..., 2] - rgb[..., 0] >= 12
    mask = (rgb.max(axis=-1) < 170) & (np.ptp(rgb, axis=-1) < 40) & bluish
    labels, count = ndimage.label(mask)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    return mask & (sizes[labels] >= min_pixels)


def _near(frame, colour, tolerance) -> np.ndarray:
    return np.linalg.norm(frame.astype(float) - np.asarray(colour, float), axis=-1) < tolerance


def _small(max_time=2.0, goal=(2.4, 0.9), obstacles=({"center": [1.0, 0.45], "radius": 0.25},)):
    data = {
        "name": "framing",
        "robot": {"start": [0.0, 0.0], "heading": 0.3, "speed": 0.8, "accel": 1.0},
        "goal": {"position": list(goal), "tolerance": 0.05},
        "obstacles": list(obstacles),
        "sim": {"max_time": max_time},
    }
    return parse_scenario(data, "framing.toml")


@pytest.fixture(scope="module")
def corridor_video(tmp_path_factory):
    """The corridor's first 0.2 s at the default (fitted) size: (scenario, frames)."""
    scenario = load_scenario(CORRIDOR)
    path = tmp_path_factory.mktemp("corridor") / "corridor.mp4"
    result, video = record(scenario, path, max_time=0.2, fps=10.0, renderer="tiny")
    assert result.status == "timeout" and video.frames == 3
    return scenario, video, _frames(path)


def test_the_corridor_fills_a_frame_fitted_to_it(corridor_video):
    _, video, frames = corridor_video
    height, width = frames.shape[1:3]
    assert (width, height) == video.size and width == 640
    header, footer = bands(width, height)
    # The 10 m x 2.6 m field: the frame is wide and low, not 4:3.
    assert height < 0.45 * width
    slate = _slate(frames[0])
    rows = np.nonzero(slate)[0]
    assert len(rows) > 500
    # The field's content (cylinders, the robot at the start, the path, the goal ring) spans
    # the frame's width, with a margin on each side ...
    content = slate | _near(frames[0], PATH_RGB, 70.0) | _near(frames[0], GOAL_RGB, 70.0)
    content |= _near(frames[0], ROBOT_RGB, 70.0)
    content[:header] = content[height - footer :] = False
    content_columns = np.nonzero(content.any(axis=0))[0]
    assert 0 < content_columns.min() < 0.05 * width
    assert 0.95 * width < content_columns.max() < width - 1
    # ... and the cylinders the rows between caption and legend.
    field_rows = height - header - footer
    assert header < rows.min() and rows.max() < height - footer
    assert rows.max() - rows.min() > 0.7 * field_rows


def test_the_robot_marker_is_big_enough_to_show_its_heading(corridor_video):
    scenario, video, frames = corridor_video
    camera = overview_camera(scenario, None, scenario.robot_radius(), *video.size)
    # The footprint is less than the marker's minimum across at this scale ...
    assert 2 * scenario.robot_radius() * camera.pixels_per_metre() < 14
    u, v = np.rint(camera.project([scenario.robot.start])[0]).astype(int)
    patch = frames[0][v - 12 : v + 13, u - 12 : u + 13]
    blue = _near(patch, ROBOT_RGB, 70.0)
    rows, columns = np.nonzero(blue)
    # ... and the marker at least 13 px (14 drawn, less the codec's blur).
    assert np.ptp(columns) >= 12 and np.ptp(rows) >= 12
    # The white heading wedge points along +x, the start heading.
    white = patch.astype(int).min(axis=-1) > 215
    white &= (np.abs(np.arange(25)[:, None] - 12) < 6) & (np.abs(np.arange(25)[None, :] - 12) < 7)
    wedge_rows, wedge_columns = np.nonzero(white)
    assert len(wedge_columns) >= 5
    assert wedge_columns.mean() > 13.0 and abs(wedge_rows.mean() - 12) < 1.5


def test_walls_are_drawn_and_framed_to(tmp_path):
    scenario = _small(max_time=0.2)
    walls = (-0.5, -1.0, 3.5, 1.5)
    path = tmp_path / "walls.gif"
    record(scenario, path, size=(320, 200), fps=10.0, renderer="tiny", walls=walls)
    frame = _frames(path)[0]
    camera = overview_camera(scenario, None, 0.1, 320, 200, walls)
    header, footer = bands(320, 200)
    corners = camera.project([(walls[0], walls[1]), (walls[2], walls[3])])
    assert (corners[:, 0] > 0).all() and (corners[:, 0] < 319).all()
    assert (corners[:, 1] > header).all() and (corners[:, 1] < 200 - footer).all()
    # Along the bottom wall, the wall colour.
    xs = np.linspace(walls[0] + 0.2, walls[2] - 0.2, 12)
    for u, v in np.rint(camera.project(np.column_stack([xs, np.full(12, walls[1])]))).astype(int):
        assert _near(frame[v - 2 : v + 3, u - 2 : u + 3], WALL_RGB, 40.0).any()


def test_the_last_frame_is_stamped_with_the_end_of_the_run(tmp_path, monkeypatch):
    scenario = _small(max_time=10.0)
    drawn = []
    draw = Overlay.draw

    def spy(self, image, camera, state):
        drawn.append(state)
        return draw(self, image, camera, state)

    monkeypatch.setattr(Overlay, "draw", spy)
    result, video = record(scenario, tmp_path / "run.gif", size=(64, 48), fps=5.0)
    assert result.status == "arrived" and len(drawn) == video.frames
    end = result.steps * scenario.sim.timestep
    assert drawn[-1].time == pytest.approx(end) and drawn[-1].status == "arrived"
    # The outcome's time is the arrival, which the last frame's stamp does not precede.
    assert drawn[-1].status_time == result.arrival_time <= drawn[-1].time
    assert all(state.status is None and state.time <= end for state in drawn[:-1])
    assert [state.number for state in drawn] == list(range(video.frames))
    assert video.frames == math.floor(end * 5.0 + 1e-9) + 1


def test_a_gif_has_one_palette_and_exact_delays_by_default(tmp_path, monkeypatch):
    from PIL import GifImagePlugin

    # Pillow then reads a frame as RGB only where its palette differs from the first's.
    strategy = GifImagePlugin.LoadingStrategy.RGB_AFTER_DIFFERENT_PALETTE_ONLY
    monkeypatch.setattr(GifImagePlugin, "LOADING_STRATEGY", strategy)
    scenario = _small(max_time=0.6)
    path = tmp_path / "run.gif"
    _, video = record(scenario, path, size=(120, 90), renderer="tiny")
    assert video.fps == 20.0 and video.frames == 13
    with Image.open(path) as gif:
        modes, delays = set(), []
        for index in range(gif.n_frames):
            gif.seek(index)
            modes.add(gif.mode)
            delays.append(gif.info["duration"])
    assert modes == {"P"}
    assert delays == [50] * 13


def test_auto_picks_tinyrenderer_on_software_opengl():
    gl = probe_egl()
    scenario = _small()
    with World(obstacles=scenario.obstacles) as world:
        world.add_robot(load_robot_geometry(), (0.0, 0.0), 0.0)
        chosen = FrameRenderer(world, "auto")
        expected = "egl" if gl is not None and not is_software_gl(gl) else "tiny"
        assert chosen.name == expected
        assert (gl or "did not load") in chosen.reason
        # It renders: the cylinder shows in the middle of a top view.
        camera = overview_camera(scenario, None, 0.1, 120, 90)
        _, background = chosen.render(camera)
        u, v = np.rint(camera.project([(1.0, 0.45)])[0]).astype(int)
        assert not background[v, u]


@pytest.mark.parametrize(("progress", "shown"), [(True, True), (False, False)])
def test_progress_bar_on_stderr(tmp_path, capsys, progress, shown):
    scenario = _small(max_time=0.3)
    record(scenario, tmp_path / "run.gif", size=(64, 48), fps=10.0, progress=progress)
    captured = capsys.readouterr()
    assert ("video run.gif" in captured.err) is shown
    assert "video run.gif" not in captured.out


def test_a_follow_video_keeps_its_4_to_3_default(tmp_path):
    scenario = _small(max_time=0.2)
    _, video = record(scenario, tmp_path / "f.gif", camera="follow", fps=5.0, renderer="tiny")
    assert video.size == (640, 480)


def test_a_tall_field_gets_a_tall_frame():
    scenario = _small()
    goal = dataclasses.replace(scenario.goal, position=(0.3, 6.0))
    tall = dataclasses.replace(scenario, goal=goal)
    plan = planner.plan(tall.problem(0.1), "exact")
    from sim.media.video import frame_size

    width, height = frame_size(tall, plan.trajectory, 0.1)
    assert height == 640 and width < 0.6 * height and width % 2 == 0


@pytest.mark.parametrize("renderer", ["tiny", "egl"])
def test_the_robot_s_window_matches_the_full_render(renderer):
    if renderer == "egl" and probe_egl() is None:
        pytest.skip("PyBullet's EGL plugin does not load here")
    scenario = _small()
    with World(obstacles=scenario.obstacles) as world:
        world.add_robot(load_robot_geometry(), (0.7, 0.45), 0.4)
        frames = FrameRenderer(world, renderer)
        camera = overview_camera(scenario, None, 0.1, 320, 200)
        background, _ = frames.render_background(camera)
        full, _ = frames.render_raw(camera)
        box = frames.robot_box(camera)
        window, _ = frames.render_raw(camera.crop(box))
    left, top, right, bottom = box
    assert window.shape == (bottom - top, right - left, 4)

    def blue(rgb) -> np.ndarray:
        rgb = rgb[..., :3].astype(int)
        return (rgb[..., 2] > rgb[..., 0] + 60) & (rgb[..., 2] > rgb[..., 1] + 40)

    # The robot's blue shell is in the window as in the full image, and wholly inside it.
    assert blue(window).sum() > 20
    assert blue(full).sum() == blue(full[top:bottom, left:right]).sum()
    difference = np.abs(window[..., :3].astype(int) - full[top:bottom, left:right, :3])
    assert (difference.max(axis=-1) > 40).mean() < 0.03
    # The background leaves the robot out and keeps the rest.
    assert blue(background).sum() == 0
    outside = np.ones(full.shape[:2], bool)
    outside[top:bottom, left:right] = False
    assert np.abs(background[outside].astype(int) - full[outside]).max() <= 1
