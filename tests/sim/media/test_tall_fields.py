"""Videos at any aspect: a tall field gets a side panel that keeps the caption, the legend and
the scale bar legible, and a GIF keeps every colour of the overlay, the driven trace's too,
as the MP4 does."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image

import planner
from sim.core.scenario import parse_scenario
from sim.media.camera import padded_extent, scenario_bounds
from sim.media.overlay import (
    GOAL_RGB,
    OVERLAY_RGB,
    PATH_RGB,
    ROBOT_RGB,
    TRACE_RGB,
    frame_layout,
    side_panel_width,
)
from sim.media.video import frame_size, gif_palette, overview_camera, record

# The ground, and the trace's band over it at its alpha (150 of 255).
GROUND = (238, 238, 232)
TRACE_ON_GROUND = tuple(
    round(150 / 255 * t + (1 - 150 / 255) * g) for t, g in zip(TRACE_RGB, GROUND, strict=False)
)


def _tall(max_time=1.6):
    data = {
        "name": "tall",
        "robot": {"start": [0.0, 0.0], "heading": 1.5, "speed": 0.8, "accel": 1.0},
        "goal": {"position": [0.3, 6.0], "tolerance": 0.05},
        "obstacles": [
            {"center": [0.1, 2.0], "radius": 0.25},
            {"center": [0.5, 4.0], "radius": 0.2},
        ],
        "sim": {"max_time": max_time},
    }
    return parse_scenario(data, "tall.toml")


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    scenario = _tall()
    folder = tmp_path_factory.mktemp("tall")
    made = {}
    for suffix in (".gif", ".mp4"):
        _result, info = record(scenario, folder / f"tall{suffix}", renderer="tiny")
        frames = (
            iio.imread(info.path, index=None)[..., :3]
            if suffix == ".gif"
            else np.stack(list(iio.imiter(info.path, plugin="FFMPEG")))
        )
        made[suffix] = (info, frames)
    return scenario, made


def _count(frame, colour, tolerance=0) -> int:
    distance = np.abs(frame.astype(int) - np.asarray(colour)).sum(axis=-1)
    return int((distance <= tolerance).sum())


def test_a_tall_field_gets_a_frame_with_a_side_panel_of_legible_text():
    scenario = _tall()
    plan = planner.plan(scenario.problem(scenario.robot_radius()), "exact")
    width, height = frame_size(scenario, plan.trajectory, scenario.robot_radius())
    field = padded_extent(scenario_bounds(scenario, plan.trajectory, scenario.robot_radius()))
    layout = frame_layout(width, height, field)
    assert height == 640 and layout.side == side_panel_width(640) == 160
    assert (layout.header, layout.footer) == (0, 0)
    assert layout.small >= 12 and layout.big >= 16
    # The field fills the rest: its width at the frame's height, within a pixel or two.
    assert abs((width - layout.side) - 640 * field[0] / field[1]) <= 2
    # A wide field keeps its bands, with text of 12 px or more too.
    wide = frame_layout(640, 254, (10.2, 2.8))
    assert wide.side == 0 and wide.footer > 0 and wide.small >= 12


def test_the_panel_holds_the_legend_and_the_scale_bar_and_the_field_the_rest(videos):
    scenario, made = videos
    info, frames = made[".gif"]
    width, height = info.size
    side = side_panel_width(height)
    first = frames[0]
    panel, field = first[:, width - side :], first[:, : width - side]
    # The legend's swatches: the plan's line, the trace's band, the goal's ring, the robot.
    assert _count(panel, PATH_RGB) > 60 and _count(panel, GOAL_RGB) > 10
    assert _count(panel, ROBOT_RGB) > 30
    rgb = panel.astype(int)
    greenish = (rgb[..., 1] - rgb[..., 0] > 40) & (rgb[..., 1] > rgb[..., 2])
    assert greenish.sum() > 60  # the trace's band
    # The scale bar: a dark horizontal line near the panel's foot, of a round length.
    dark = panel[-60:].astype(int).max(axis=-1) < 60
    longest = max(np.diff(np.flatnonzero(np.diff(np.r_[0, row, 0]))).max(initial=0) if row.any()
                  else 0 for row in dark.astype(int))  # fmt: skip
    camera = overview_camera(scenario, None, scenario.robot_radius(), width, height)
    metres = longest / camera.pixels_per_metre()
    assert 0.3 * side / camera.pixels_per_metre() < metres
    assert min(abs(metres - m) for m in (0.5, 1.0, 2.0, 5.0)) < 0.05
    # The planned path is drawn in the field, not behind the panel.
    assert _count(field, PATH_RGB) > 300
    u, _ = camera.project([scenario.goal.position])[0]
    assert u < width - side


def test_a_gif_s_palette_holds_every_overlay_colour_exactly():
    frame = Image.new("RGB", (64, 64), (10, 200, 30))
    palette = gif_palette(frame, OVERLAY_RGB)
    colours = np.array(palette.getpalette()[: 3 * 255]).reshape(-1, 3)
    held = {tuple(map(int, c)) for c in colours}
    assert set(OVERLAY_RGB) <= held and (10, 200, 30) in held
    assert TRACE_ON_GROUND in set(OVERLAY_RGB)


def test_the_gif_keeps_the_driven_trace_as_the_mp4_does(videos):
    _, made = videos
    gif = made[".gif"][1][-1]
    mp4 = made[".mp4"][1][-1]
    in_gif = _count(gif, TRACE_ON_GROUND)  # exactly: the palette holds it
    in_mp4 = _count(mp4, TRACE_ON_GROUND, 40)  # the codec blurs colours, thin bands most
    assert in_gif > 60 and in_mp4 > 60
    assert 0.5 < in_gif / in_mp4 < 2.0
    for colour in (PATH_RGB, GOAL_RGB, ROBOT_RGB):
        assert _count(gif, colour) > 0.5 * _count(mp4, colour, 24) > 20


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_a_frame_too_small_for_a_legend_still_shows_the_trace_in_its_colour(tmp_path, suffix):
    # 200 px wide: no legend, so no swatch of the trace on the first frame to take a colour
    # from; the GIF's palette holds it all the same.
    data = {
        "robot": {"start": [0.0, 0.0], "speed": 0.8}, "goal": {"position": [2.4, 0.9]},
        "obstacles": [{"center": [1.0, 0.45], "radius": 0.25}], "sim": {"max_time": 2.0},
    }  # fmt: skip
    scenario = parse_scenario(data, "small.toml")
    _, info = record(scenario, tmp_path / f"small{suffix}", size=(200, 150), renderer="tiny")
    if suffix == ".gif":
        frames = iio.imread(info.path, index=None)[..., :3]
    else:
        frames = np.stack(list(iio.imiter(info.path, plugin="FFMPEG")))
    assert _count(frames[0], TRACE_ON_GROUND, 24) == 0
    tolerance, least = {".gif": (0, 100), ".mp4": (40, 40)}[suffix]
    assert _count(frames[-1], TRACE_ON_GROUND, tolerance) > least


def test_the_gif_draws_the_overlay_s_colours_exactly_not_a_near_palette_entry(videos):
    from sim.media.overlay import _GROUND_RGB, _START_RGB

    _, made = videos
    gif = made[".gif"][1][-1]
    # Pillow's palette mapping alone takes a near entry for some exact ones (the ground's
    # 238, 238, 232 came out 235, 235, 233): every ground pixel is the ground's colour.
    ground = _count(gif, _GROUND_RGB)
    assert ground > 20000 and _count(gif, _GROUND_RGB, 9) - ground < 0.02 * ground
    assert _count(gif, _START_RGB) > 40
