"""What a sensing navigator's run looks like: its video shows the scan, the map and the path
it follows as they change, and its figure draws the map, the planned paths and the drive."""

from __future__ import annotations

import io

import numpy as np
import pytest

from sim.core.navigators import make_navigator, with_lidar
from sim.core.runner import navigate
from sim.core.scenario import parse_scenario
from sim.media.navigation import NavigationTrace, render_navigation
from sim.media.overlay import MAP_RGB, NAV_PATH_RGB, SCAN_RGB
from sim.media.video import navigation_recorder


def _scenario(max_time: float = 1.5):
    return parse_scenario(
        {
            "name": "seen",
            "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5},
            "goal": {"position": [3.0, 0.0]},
            "obstacles": [
                {"center": [1.5, 0.1], "radius": 0.3},
                {"center": [2.4, -0.6], "radius": 0.25},
            ],
            "sim": {"max_time": max_time},
            "sensor": {"lidar": {"beams": 360}},
        },
        "seen.toml",
    )


def _share(frame: np.ndarray, colour, tolerance: int = 40) -> float:
    return float((np.abs(frame.astype(int) - colour).max(axis=-1) <= tolerance).mean())


def test_the_video_shows_the_scan_the_map_and_the_current_path(tmp_path):
    import imageio.v3 as iio

    scenario = with_lidar(_scenario())
    navigator = make_navigator("replan:exact", scenario)
    recorder = navigation_recorder(scenario, tmp_path / "seen.gif", navigator, size=(160, 120),
                                   fps=5.0, progress=False)  # fmt: skip
    result = navigate(scenario, "replan:exact", navigator=navigator, observers=[recorder])
    assert recorder.info is not None and recorder.info.frames == 8
    frames = iio.imread(tmp_path / "seen.gif")
    last = frames[-2][..., :3]
    for colour in (SCAN_RGB, MAP_RGB, NAV_PATH_RGB):
        assert _share(last, colour) > 0.001, colour
    assert result.navigator == "replan:exact"


def test_a_planned_run_shows_no_sensing(tmp_path):
    from sim.media.video import record

    _, info = record(_scenario(), tmp_path / "plan.gif", size=(160, 120), fps=5.0, progress=False)
    import imageio.v3 as iio

    last = iio.imread(tmp_path / "plan.gif")[-2][..., :3]
    assert info is not None and _share(last, SCAN_RGB, 25) == 0.0


@pytest.mark.parametrize("name", ["replan:exact", "dwa"])
def test_the_figure_draws_a_navigators_run(name):
    from PIL import Image

    scenario = with_lidar(_scenario(max_time=3.0))
    navigator = make_navigator(name, scenario)
    trace = NavigationTrace(scan_every=1.0)
    result = navigate(scenario, name, navigator=navigator, observers=[trace])
    assert len(trace.positions) == result.steps + 1
    png = render_navigation(scenario, navigator, trace, result, dpi=60)
    with Image.open(io.BytesIO(png)) as image:
        assert image.format == "PNG" and image.size[0] == 450
