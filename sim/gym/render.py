"""The environment's ``rgb_array`` frames: the top view of `sim.media` (its renderer, camera and
overlay), drawn on demand instead of at a video's rate.

As a video's top view does, it renders the scene without the robot once and then only the
window of pixels the robot can cover, and paints the ground with its grid where nothing was
drawn; the overlay adds the trace, start, goal, contacts, the robot marker and the caption.
There is no plan to draw.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sim.media.camera import scenario_bounds
from sim.media.overlay import FrameState, Overlay, Scene, grid_step, ground_image
from sim.media.renderer import FAR_DEPTH, FrameRenderer
from sim.media.video import frame_size, overview_camera

if TYPE_CHECKING:
    from sim.core.scenario import Scenario
    from sim.core.world import World

__all__ = ["TopView", "default_size"]


def default_size(scenario: Scenario) -> tuple[int, int]:
    """The frame size (width, height) [px] of `scenario`'s top view: its longer side 640 px,
    as a video's (`sim.media.video.frame_size`)."""
    return frame_size(scenario, None, scenario.robot_radius(), scenario.field.bounds)


def _ground_under(rgba: np.ndarray, depth: np.ndarray, ground: np.ndarray) -> np.ndarray:
    """The RGB of `rgba`, with `ground` wherever the depth is the far plane."""
    empty = (depth >= FAR_DEPTH)[:, :, None]
    return np.where(empty, ground, rgba[:, :, :3])


class TopView:
    """Frames of `world` from above, framed to `scenario`, of `size` (width, height) [px].

    Parameters
    ----------
    world : World
        The world, with its robot; this adds the renderer's visuals to it.
    scenario : Scenario
        What the view frames and the overlay names.
    size : tuple of int
        Frame width and height [px].
    renderer : str
        ``auto``, ``egl`` or ``tiny`` (`sim.media.renderer.FrameRenderer`).
    fps : float
        Frames a second [1/s] the caption's time is written for.
    """

    def __init__(
        self,
        world: World,
        scenario: Scenario,
        size: tuple[int, int],
        renderer: str = "auto",
        fps: float = 10.0,
    ) -> None:
        width, height = (int(v) for v in size)
        walls = scenario.field.bounds
        radius = scenario.robot_radius()
        self._renderer = FrameRenderer(world, renderer)
        self.camera = overview_camera(scenario, None, radius, width, height, walls)
        (sx, sy), (gx, gy) = scenario.robot.start, scenario.goal.position
        scene = Scene(
            name=scenario.name, path=np.zeros((0, 2)), start=(sx, sy), goal=(gx, gy),
            robot_radius=float(radius), obstacles=tuple(scenario.obstacles), walls=walls,
        )  # fmt: skip
        self.overlay = Overlay(scene, width, height, fps)
        xmin, ymin, xmax, ymax = scenario_bounds(scenario, None, radius, walls)
        centre = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax))
        reach = 2.0 * max(xmax - xmin, ymax - ymin, 1.0)
        step = grid_step(self.camera.pixels_per_metre(centre))
        self._ground = np.asarray(ground_image(self.camera, centre, reach, step))
        self._background: np.ndarray | None = None

    @property
    def renderer(self) -> str:
        """``egl`` or ``tiny``."""
        return self._renderer.name

    def frame(self, state: FrameState) -> np.ndarray:
        """The frame (height, width, 3) uint8 of the world as it is, with `state` drawn."""
        from PIL import Image

        if self._background is None:
            self._background = _ground_under(
                *self._renderer.render_background(self.camera), self._ground
            )
        image = self._background.copy()
        box = self._renderer.robot_box(self.camera)
        if box is not None:
            left, top, right, bottom = box
            rgba, depth = self._renderer.render_raw(self.camera.crop(box))
            image[top:bottom, left:right] = _ground_under(
                rgba, depth, self._ground[top:bottom, left:right]
            )
        return self.overlay.draw(Image.fromarray(image, "RGB"), self.camera, state).copy()
