"""Offscreen video of a run: the robot among its obstacles, with the planned path drawn in.

PyBullet renders each frame without a display, through its EGL plugin when that loads and
through the built-in TinyRenderer otherwise. Neither draws debug lines, so the planned path,
the driven trace, the start and goal, contacts and the simulated time are projected through
the same view and projection matrices and drawn onto the image with Pillow. imageio encodes
the frames: MP4 through imageio-ffmpeg (its wheel carries ffmpeg), GIF through imageio's
Pillow plugin.

Frames are taken at the video rate: the run's observer renders only when the simulated time
reaches the next frame time, never at every physics step.

The ground is not rendered: the renderers leave it as background (EGL does not show bodies
made before its plugin loaded, and TinyRenderer's checkered plane costs most of its frame
time), and a flat ground with a metric grid is painted in wherever the depth buffer holds
the far plane.

pybullet, Pillow, imageio and tqdm are imported when first needed, so that importing this
module (as the command line does) stays cheap.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.util
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.core.output import output_target
from sim.core.quiet import silenced
from sim.core.status import RunStatus
from sim.errors import BadInputError, FailureError

__all__ = [
    "CAMERAS",
    "CONTACT_RGB",
    "DEFAULT_FPS",
    "DEFAULT_SIZE",
    "FORMATS",
    "PATH_RGB",
    "RENDERERS",
    "TRACE_RGB",
    "Camera",
    "FrameRenderer",
    "RendererUnavailableError",
    "VideoError",
    "VideoRecorder",
    "check_video_options",
    "follow_camera",
    "overview_camera",
    "parse_size",
    "record",
    "scenario_bounds",
    "top_camera",
]

#: Camera choices: ``top`` frames the whole scenario from above, ``follow`` tracks the robot.
CAMERAS: tuple[str, ...] = ("top", "follow")
#: Renderer choices: ``auto`` tries the EGL plugin and falls back to TinyRenderer.
RENDERERS: tuple[str, ...] = ("auto", "egl", "tiny")
#: File formats, by extension.
FORMATS: tuple[str, ...] = (".mp4", ".gif")
#: Default frame size (width, height) [px] and rate [frames/s].
DEFAULT_SIZE: tuple[int, int] = (640, 480)
DEFAULT_FPS = 30.0

#: Colour of the planned path.
PATH_RGB: tuple[int, int, int] = (226, 24, 190)
#: Colour of the path the robot has driven so far, a translucent band under the planned path.
TRACE_RGB: tuple[int, int, int] = (0, 150, 70)
_TRACE_ALPHA = 150
#: Colour of contact markers and of the outline of a touched obstacle.
CONTACT_RGB: tuple[int, int, int] = (235, 20, 20)
_GOAL_RGB = (240, 140, 0)
_START_RGB = (70, 70, 70)
_HEADING_RGB = (255, 255, 255)
_ROBOT_RGB = (10, 20, 90)
_GROUND_RGB = (238, 238, 232)
_GRID_RGB = (212, 212, 204)
_TEXT_RGB = (20, 20, 20)
_TEXT_BOX_RGBA = (255, 255, 255, 200)
_OBSTACLE_RGBA = (0.42, 0.45, 0.52, 1.0)
_STATUS_RGB = {
    RunStatus.ARRIVED: (0, 130, 60),
    RunStatus.COLLIDED: CONTACT_RGB,
    RunStatus.TIMEOUT: (200, 110, 0),
    RunStatus.NO_PATH: (120, 120, 120),
}

# Frame sizes [px] accepted. Bigger frames are allowed by the codecs but take minutes.
_MIN_SIDE = 16
_MAX_SIDE = 4096
_MAX_FPS = 120.0
# Browsers play GIF frame delays under 20 ms as 100 ms.
_MAX_GIF_FPS = 50.0
# libx264 quality on imageio's 0..10 scale; thin coloured lines need more than the default 5.
_MP4_QUALITY = 8

# Top camera: the eye stands this many half-extents above the scenario, so that it frames
# like a plan view: the top of an obstacle of height h at the image edge shows h / 10 off
# its footprint (3 cm for the default 0.3 m).
_TOP_DISTANCE_FACTOR = 10.0
# Fraction of the image height the top camera keeps clear for the caption.
_CAPTION_BAND = 0.12
# Follow camera: eye behind (towards -y) and above the robot [m], vertical field of view [deg].
_FOLLOW_BACK = 1.2
_FOLLOW_HEIGHT = 1.8
_FOLLOW_FOV = 55.0
_FOLLOW_GRID_REACH = 12.0
# Points more than this many half-widths off-screen are clipped before drawing.
_GUARD_BAND = 3.0
# Depth-buffer value at or above which a pixel shows nothing but background.
_FAR_DEPTH = 1.0 - 1e-6


class VideoError(BadInputError):
    """An invalid video option (size, frame rate, camera, renderer or file name)."""


class RendererUnavailableError(FailureError):
    """The renderer asked for cannot be used here (the EGL plugin did not load)."""


# --- options ----------------------------------------------------------------------------------


def parse_size(text: str) -> tuple[int, int]:
    """Frame size ``WIDTHxHEIGHT`` [px] as a pair of ints.

    Raises
    ------
    VideoError
        If `text` is not two positive integers joined by ``x``.

    Examples
    --------
    >>> parse_size("640x480")
    (640, 480)
    """
    parts = str(text).lower().replace("×", "x").split("x")
    if len(parts) != 2 or not all(part.strip().isdigit() for part in parts):
        raise VideoError(f"size: expected WIDTHxHEIGHT such as 640x480, got {text!r}")
    return int(parts[0]), int(parts[1])


def _video_format(path: str | os.PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise VideoError(f"video: {os.fspath(path)} must end in {' or '.join(FORMATS)}")
    return suffix


def check_video_options(
    path: str | os.PathLike[str],
    size: tuple[int, int] = DEFAULT_SIZE,
    fps: float = DEFAULT_FPS,
    camera: str = "top",
    renderer: str = "auto",
) -> None:
    """Refuse options the encoder or the renderer cannot honour, before any work.

    Parameters
    ----------
    path : path-like
        Output file; its extension (``.mp4`` or ``.gif``) picks the format.
    size : tuple of int
        Frame width and height [px]. MP4 (H.264, 4:2:0 chroma) needs both even.
    fps : float
        Frame rate [frames/s]; GIF allows at most 50.
    camera : str
        One of `CAMERAS`.
    renderer : str
        One of `RENDERERS`.

    Raises
    ------
    VideoError
        Naming the option and what is wrong.
    """
    suffix = _video_format(path)
    try:
        width, height = (int(v) for v in size)
    except (TypeError, ValueError) as err:
        raise VideoError(f"size: expected (width, height), got {size!r}") from err
    for name, value in (("width", width), ("height", height)):
        if not _MIN_SIDE <= value <= _MAX_SIDE:
            raise VideoError(f"size: {name} must be {_MIN_SIDE} to {_MAX_SIDE} px, got {value}")
    if suffix == ".mp4" and (width % 2 or height % 2):
        raise VideoError(f"size: MP4 (H.264) needs an even width and height, got {width}x{height}")
    fps = float(fps)
    limit = _MAX_GIF_FPS if suffix == ".gif" else _MAX_FPS
    if not (math.isfinite(fps) and 0 < fps <= limit):
        raise VideoError(f"fps: must be > 0 and <= {limit:g} for {suffix[1:].upper()}, got {fps}")
    if camera not in CAMERAS:
        raise VideoError(f"camera: must be one of {', '.join(CAMERAS)}, got {camera!r}")
    if renderer not in RENDERERS:
        raise VideoError(f"renderer: must be one of {', '.join(RENDERERS)}, got {renderer!r}")


# --- cameras and projection -------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Camera:
    """A pinhole camera as PyBullet's ``getCameraImage`` takes it.

    Attributes
    ----------
    width, height : int
        Image size [px].
    view, projection : tuple of float
        The 4x4 view and projection matrices, 16 floats each in OpenGL (column-major) order,
        exactly as passed to ``getCameraImage``.
    """

    width: int
    height: int
    view: tuple[float, ...]
    projection: tuple[float, ...]

    @property
    def matrix(self) -> np.ndarray:
        """World to clip coordinates, ``projection @ view`` as a row-major 4x4 array."""
        view = np.asarray(self.view, dtype=float).reshape(4, 4).T
        projection = np.asarray(self.projection, dtype=float).reshape(4, 4).T
        return projection @ view

    def clip(self, points) -> np.ndarray:
        """Homogeneous clip coordinates, shape (n, 4), of world `points` (n, 2) or (n, 3) [m].

        Points given as (x, y) lie on the ground, z = 0.
        """
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if points.shape[1] == 2:
            points = np.column_stack([points, np.zeros(len(points))])
        homogeneous = np.column_stack([points[:, :3], np.ones(len(points))])
        return homogeneous @ self.matrix.T

    def _to_pixels(self, clip: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = clip[:, :2] / clip[:, 3:4]
        column = 0.5 * (ndc[:, 0] + 1.0) * self.width - 0.5
        row = 0.5 * (1.0 - ndc[:, 1]) * self.height - 0.5
        return np.column_stack([column, row])

    def project(self, points) -> np.ndarray:
        """Pixel coordinates (column, row) of world `points` (n, 2) or (n, 3) [m], shape (n, 2).

        Pixel ``(c, r)`` of the rendered image is at ``(round(column), round(row))``: row 0 is
        the top of the image. Points behind the near plane give NaN.

        Examples
        --------
        >>> camera = top_camera((0.0, 0.0, 4.0, 3.0), 640, 480)
        >>> camera.project([(2.0, 1.5)]).round(1)
        array([[319.5, 239.5]])
        """
        clip = self.clip(points)
        pixels = self._to_pixels(clip)
        pixels[clip[:, 2] + clip[:, 3] < 0] = np.nan
        return pixels

    def _clip_fractions(self, start: np.ndarray, end: np.ndarray):
        """Liang-Barsky in clip space: which segments `start`-`end` (n, 4) show, and the
        fractions along each where the visible part begins and ends."""
        g = _GUARD_BAND

        def planes(c: np.ndarray) -> np.ndarray:
            # Signed distances to the near plane and a guard band: inside where all >= 0.
            x, y, z, w = c.T
            return np.column_stack([z + w, g * w - x, g * w + x, g * w - y, g * w + y])

        a, b = planes(start), planes(end)
        with np.errstate(divide="ignore", invalid="ignore"):
            fraction = a / (a - b)
        enter = np.where((a < 0) & (b >= 0), fraction, 0.0).max(axis=1)
        leave = np.where((a >= 0) & (b < 0), fraction, 1.0).min(axis=1)
        visible = ~((a < 0) & (b < 0)).any(axis=1) & (enter <= leave)
        return visible, enter, leave

    def segments(self, starts, ends) -> np.ndarray:
        """The visible parts of world segments `starts`-`ends` (n, 2 or 3) [m], as pixel
        segments, shape (m, 2, 2); segments wholly out of view are left out."""
        start, end = self.clip(starts), self.clip(ends)
        visible, enter, leave = self._clip_fractions(start, end)
        start, end = start[visible], end[visible]
        delta = end - start
        a = self._to_pixels(start + enter[visible, None] * delta)
        b = self._to_pixels(start + leave[visible, None] * delta)
        return np.stack([a, b], axis=1)

    def polylines(self, points) -> list[np.ndarray]:
        """The visible pieces of the world polyline `points` (n, 2 or 3) [m], as pixel
        polylines.

        Each segment is clipped in homogeneous coordinates against the near plane and a
        guard band around the image, so a path that passes behind a follow camera is cut
        rather than mirrored, and no coordinate overflows the drawing library.
        """
        clip = self.clip(points)
        if len(clip) < 2:
            return []
        visible, enter, leave = self._clip_fractions(clip[:-1], clip[1:])
        if visible.all() and not enter.any() and (leave == 1.0).all():
            return [self._to_pixels(clip)]
        pieces: list[np.ndarray] = []
        current: list[np.ndarray] = []
        joins_next = -1  # the segment that continues `current` if it starts unclipped
        for i in np.flatnonzero(visible):
            delta = clip[i + 1] - clip[i]
            a, b = clip[i] + enter[i] * delta, clip[i] + leave[i] * delta
            if i == joins_next and enter[i] == 0.0:
                current.append(b)
            else:
                if len(current) > 1:
                    pieces.append(self._to_pixels(np.array(current)))
                current = [a, b]
            joins_next = i + 1 if leave[i] == 1.0 else -1
        if len(current) > 1:
            pieces.append(self._to_pixels(np.array(current)))
        return pieces

    def pixels_per_metre(self, point=(0.0, 0.0)) -> float:
        """Image scale [px/m] on the ground at `point` (x, y) [m], along x."""
        x, y = point
        a, b = self.project([(x - 0.5, y), (x + 0.5, y)])
        return float(np.hypot(*(b - a)))


def scenario_bounds(scenario, trajectory=None, robot_radius: float = 0.0) -> tuple[float, ...]:
    """Bounding box (xmin, ymin, xmax, ymax) [m] of what a video of `scenario` must show.

    It holds the start and the goal, every obstacle and the planned `trajectory` (a
    `planner.Trajectory`, optional), the robot's positions padded by `robot_radius` [m].
    """
    points = [scenario.robot.start, scenario.goal.position]
    if trajectory is not None and trajectory.segments:
        points.extend(map(tuple, trajectory.sample(max(trajectory.length / 2000, 0.01))[:, :2]))
    xy = np.asarray(points, dtype=float)
    low = xy.min(axis=0) - robot_radius
    high = xy.max(axis=0) + robot_radius
    if scenario.obstacles:
        centers = np.array([o.center for o in scenario.obstacles], dtype=float)
        radii = np.array([o.radius for o in scenario.obstacles], dtype=float)[:, None]
        low = np.minimum(low, (centers - radii).min(axis=0))
        high = np.maximum(high, (centers + radii).max(axis=0))
    return (float(low[0]), float(low[1]), float(high[0]), float(high[1]))


def top_camera(
    bounds: Sequence[float],
    width: int,
    height: int,
    *,
    margin: float = 0.06,
    top: float = 1.0,
    caption: float = 0.0,
) -> Camera:
    """A camera straight above `bounds` (xmin, ymin, xmax, ymax) [m] that frames all of it.

    Parameters
    ----------
    bounds : sequence of float
        The ground rectangle to show [m].
    width, height : int
        Image size [px]; the rectangle is widened to the image's aspect ratio.
    margin : float
        Border added on every side, as a fraction of the rectangle's larger side.
    top : float
        Height [m] of the tallest thing in view; the near plane stays above it.
    caption : float
        Fraction of the image height kept clear at the top, for the caption.

    Returns
    -------
    Camera
        +x points right and +y up in the image.
    """
    import pybullet

    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    extent = max(xmax - xmin, ymax - ymin, 1e-3)
    pad = margin * extent
    half_width = 0.5 * (xmax - xmin) + pad
    half_height = 0.5 * (ymax - ymin) + pad
    aspect = width / height
    if not 0.0 <= caption < 0.5:
        raise ValueError(f"caption: must be in [0, 0.5), got {caption}")
    half_height = max(half_height / (1.0 - caption), half_width / aspect)
    # The rectangle sits centred in the image below the caption band.
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax) + caption * half_height
    distance = _TOP_DISTANCE_FACTOR * max(half_height * aspect, half_height) + top
    fov = math.degrees(2.0 * math.atan(half_height / distance))
    near = max(0.1, distance - top - 1.0)
    view = pybullet.computeViewMatrix((cx, cy, distance), (cx, cy, 0.0), (0.0, 1.0, 0.0))
    projection = pybullet.computeProjectionMatrixFOV(fov, aspect, near, distance + 1.0)
    return Camera(int(width), int(height), tuple(view), tuple(projection))


def overview_camera(scenario, trajectory, robot_radius: float, width: int, height: int) -> Camera:
    """The ``top`` camera of a video of `scenario`: `top_camera` over `scenario_bounds`.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario.
    trajectory : planner.Trajectory or None
        The planned path.
    robot_radius : float
        Robot footprint radius [m].
    width, height : int
        Image size [px].
    """
    tallest = max((o.height for o in scenario.obstacles), default=0.0)
    bounds = scenario_bounds(scenario, trajectory, robot_radius)
    return top_camera(bounds, width, height, top=max(tallest, 0.3) + 0.5, caption=_CAPTION_BAND)


def follow_camera(x: float, y: float, width: int, height: int) -> Camera:
    """A camera behind (towards -y) and above the robot at (`x`, `y`) [m], looking at it.

    The camera keeps its orientation, so +y stays up in the image as in the top view; only
    its position follows the robot.
    """
    import pybullet

    eye = (x, y - _FOLLOW_BACK, _FOLLOW_HEIGHT)
    view = pybullet.computeViewMatrix(eye, (x, y, 0.0), (0.0, 0.0, 1.0))
    projection = pybullet.computeProjectionMatrixFOV(_FOLLOW_FOV, width / height, 0.05, 50.0)
    return Camera(int(width), int(height), tuple(view), tuple(projection))


# --- rendering ---------------------------------------------------------------------------------


def _egl_plugin_path() -> str | None:
    spec = importlib.util.find_spec("eglRenderer")
    return spec.origin if spec is not None and spec.origin else None


class FrameRenderer:
    """Renders frames of one `sim.core.world.World`, the ground left as background.

    Create it once the world holds its obstacles and robot (a run's observer does so at its
    first call), and before the world's ``add_visuals``: the EGL plugin only shows bodies
    created after it loaded, so this gives the obstacles their visual shapes then, and makes
    a visual copy of the robot that follows its pose. TinyRenderer draws the world's bodies
    as they are, with the obstacles recoloured and the ground plane hidden.

    Attributes
    ----------
    name : str
        The renderer in use: ``egl`` or ``tiny``.

    Parameters
    ----------
    world : sim.core.world.World
        The world to render.
    renderer : str
        ``egl``, ``tiny`` or ``auto`` (EGL if its plugin loads, else TinyRenderer).
    obstacle_rgba : tuple of float
        Obstacle colour (red, green, blue, alpha in 0..1).

    Raises
    ------
    RendererUnavailableError
        If ``egl`` was asked for and its plugin does not load.
    """

    def __init__(
        self,
        world,
        renderer: str = "auto",
        obstacle_rgba: tuple[float, float, float, float] = _OBSTACLE_RGBA,
    ) -> None:
        import pybullet

        if renderer not in RENDERERS:
            raise VideoError(f"renderer: must be one of {', '.join(RENDERERS)}, got {renderer!r}")
        self._p = pybullet
        self._client = world.client
        self._robot = world.robot.body
        # EGL hides what was made before it, and getVisualShapeData answers nothing after.
        robot_visuals = pybullet.getVisualShapeData(self._robot, physicsClientId=self._client)
        self._plugin = -1
        if renderer in ("auto", "egl"):
            path = _egl_plugin_path()
            if path is not None:
                with silenced(1, 2):
                    self._plugin = pybullet.loadPlugin(
                        path, "_eglRendererPlugin", physicsClientId=self._client
                    )
            if self._plugin < 0 and renderer == "egl":
                raise RendererUnavailableError(
                    "renderer egl: PyBullet's EGL renderer plugin (eglRenderer) did not load"
                )
        self.name = "egl" if self._plugin >= 0 else "tiny"
        self._copies: list[tuple[int, int]] = []
        if self.name == "egl":
            world.add_visuals(obstacle_rgba)
            self._copy_robot(robot_visuals)
        else:
            self._restyle_for_tiny(obstacle_rgba)
        self._first = True

    def _restyle_for_tiny(self, obstacle_rgba) -> None:
        # TinyRenderer draws bodies without visual shapes from their collision shapes, with
        # a fine checker texture: plain colour for the cylinders, and no ground plane.
        p, client = self._p, self._client
        for index in range(p.getNumBodies(physicsClientId=client)):
            body = p.getBodyUniqueId(index, physicsClientId=client)
            if body == self._robot:
                continue
            for entry in p.getVisualShapeData(body, physicsClientId=client):
                link, geometry = entry[1], entry[2]
                if geometry == p.GEOM_PLANE:
                    p.changeVisualShape(body, link, rgbaColor=(1, 1, 1, 0), physicsClientId=client)
                else:
                    p.changeVisualShape(
                        body, link, rgbaColor=obstacle_rgba, textureUniqueId=-1,
                        physicsClientId=client,
                    )  # fmt: skip

    def _copy_robot(self, visuals) -> None:
        p, client = self._p, self._client
        for entry in visuals:
            link, geometry, dims, mesh, position, orientation, rgba = entry[1:8]
            options: dict[str, Any] = {
                "rgbaColor": rgba,
                "visualFramePosition": position,
                "visualFrameOrientation": orientation,
            }
            if geometry == p.GEOM_CYLINDER or geometry == p.GEOM_CAPSULE:
                options.update(radius=dims[1], length=dims[0])
            elif geometry == p.GEOM_BOX:
                options.update(halfExtents=[0.5 * d for d in dims])
            elif geometry == p.GEOM_SPHERE:
                options.update(radius=dims[0])
            elif geometry == p.GEOM_MESH and mesh:
                options.update(fileName=mesh.decode(), meshScale=dims)
            else:
                continue
            shape = p.createVisualShape(geometry, physicsClientId=client, **options)
            body = p.createMultiBody(0.0, -1, shape, (0.0, 0.0, 0.0), physicsClientId=client)
            self._copies.append((link, body))
        dynamics = p.getDynamicsInfo(self._robot, -1, physicsClientId=client)
        self._to_link_frame = p.invertTransform(dynamics[3], dynamics[4])

    def _sync_copies(self) -> None:
        if not self._copies:
            return
        p, client = self._p, self._client
        position, orientation = p.getBasePositionAndOrientation(self._robot, physicsClientId=client)
        base = p.multiplyTransforms(position, orientation, *self._to_link_frame)
        links = sorted({link for link, _ in self._copies if link >= 0})
        states = (
            p.getLinkStates(self._robot, links, computeForwardKinematics=1, physicsClientId=client)
            if links
            else []
        )
        frames = {link: (state[4], state[5]) for link, state in zip(links, states, strict=True)}
        frames[-1] = base
        for link, body in self._copies:
            p.resetBasePositionAndOrientation(body, *frames[link], physicsClientId=client)

    def render_raw(self, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        """PyBullet's RGBA image (height, width, 4) uint8 and depth buffer (height, width),
        as ``getCameraImage`` returns them."""
        p = self._p
        self._sync_copies()
        call = contextlib.nullcontext() if not self._first else silenced(1)
        with call:
            _, _, rgba, depth, _ = p.getCameraImage(
                camera.width, camera.height, camera.view, camera.projection,
                shadow=0, flags=p.ER_NO_SEGMENTATION_MASK,
                renderer=p.ER_BULLET_HARDWARE_OPENGL if self.name == "egl" else p.ER_TINY_RENDERER,
                physicsClientId=self._client,
            )  # fmt: skip
        self._first = False
        shape = (camera.height, camera.width)
        return (
            np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4),
            np.asarray(depth, dtype=np.float32).reshape(shape),
        )

    def render(self, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        """The image (height, width, 3) uint8, a copy of its own, and a mask (height,
        width) of the pixels where nothing was drawn."""
        rgba, depth = self.render_raw(camera)
        return np.ascontiguousarray(rgba[:, :, :3]), depth >= _FAR_DEPTH


# --- drawing ------------------------------------------------------------------------------------


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: a fixed bitmap font
        return ImageFont.load_default()


def _grid_step(pixels_per_metre: float, minimum_px: float = 40.0) -> float:
    """The smallest of 0.1, 0.2, 0.5, 1, 2, 5, ... m that is at least `minimum_px` on screen."""
    for exponent in range(-1, 7):
        for mantissa in (1.0, 2.0, 5.0):
            step = mantissa * 10.0**exponent
            if step * pixels_per_metre >= minimum_px:
                return step
    return step


def _ground_image(camera: Camera, center: tuple[float, float], reach: float, step: float):
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (camera.width, camera.height), _GROUND_RGB)
    draw = ImageDraw.Draw(image)
    cx, cy = center
    xs = step * np.arange(math.floor((cx - reach) / step), math.ceil((cx + reach) / step) + 1)
    ys = step * np.arange(math.floor((cy - reach) / step), math.ceil((cy + reach) / step) + 1)
    starts = [(x, ys[0]) for x in xs] + [(xs[0], y) for y in ys]
    ends = [(x, ys[-1]) for x in xs] + [(xs[-1], y) for y in ys]
    for a, b in camera.segments(starts, ends):
        draw.line([tuple(a), tuple(b)], fill=_GRID_RGB, width=1)
    return image


def _circle(center, radius: float, z: float = 0.0, count: int = 48) -> np.ndarray:
    angle = np.linspace(0.0, 2.0 * math.pi, count + 1)
    return np.column_stack(
        [
            center[0] + radius * np.cos(angle),
            center[1] + radius * np.sin(angle),
            np.full(count + 1, z),
        ]
    )


@dataclass(frozen=True, slots=True)
class _Mark:
    time: float
    obstacle: int
    point: tuple[float, float, float]


@dataclass(slots=True)
class _Frame:
    """A rendered frame waiting for its overlay."""

    image: Any  # PIL.Image.Image, RGB
    camera: Camera
    time: float
    pose: tuple[float, float, float]
    trace_length: int
    copies: int


# --- the recorder ------------------------------------------------------------------------------


class VideoRecorder:
    """A `sim.run` observer that renders frames at the video rate and encodes them.

    Pass it as ``observer=`` to `sim.core.runner.run`, then call `finish` with the result (or
    `abort` on failure). The video is written to a temporary file beside `path`, with the
    same extension, and renamed over `path` only when it is complete.

    Parameters
    ----------
    path : path-like
        Output file, ``.mp4`` or ``.gif``.
    scenario : sim.core.scenario.Scenario
        The scenario being run.
    trajectory : planner.Trajectory
        The planned path, drawn in every frame.
    size : tuple of int
        Frame width and height [px].
    fps : float
        Frame rate [frames/s]; one frame every ``1 / fps`` s of simulated time.
    camera : str
        ``top`` (the whole scenario from above) or ``follow`` (tracks the robot).
    renderer : str
        ``auto``, ``egl`` or ``tiny`` (see `FrameRenderer`).
    robot_radius : float
        Robot footprint radius [m], for framing and the goal marker.
    progress : bool or None
        Show a progress bar on stderr; None shows it when stderr is a terminal.
    expected_duration : float, optional
        Simulated time [s] the run should take, for the progress bar's length.

    Raises
    ------
    VideoError
        If an option is invalid.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        scenario,
        trajectory,
        *,
        size: tuple[int, int] = DEFAULT_SIZE,
        fps: float = DEFAULT_FPS,
        camera: str = "top",
        renderer: str = "auto",
        robot_radius: float = 0.0,
        progress: bool | None = None,
        expected_duration: float | None = None,
    ) -> None:
        check_video_options(path, size, fps, camera, renderer)
        self.path, self._in_place = output_target(path)
        self.format = _video_format(path)
        self.width, self.height = (int(v) for v in size)
        self.fps = float(fps)
        self.camera_kind = camera
        self._renderer_choice = renderer
        self._scenario = scenario
        self._trajectory = trajectory
        self._robot_radius = float(robot_radius)
        # Every 2 cm (arcs of 0.3 m then deviate by 0.2 mm); at most 2000 points.
        path_points = trajectory.sample(max(trajectory.length / 2000, 0.02))[:, :2]
        self._path_points = np.asarray(path_points, dtype=float)
        self._renderer: FrameRenderer | None = None
        self._timestep: float | None = None
        self._trace: list[tuple[float, float]] = []
        self._marks: list[_Mark] = []
        self._pending: _Frame | None = None
        self._last: _Frame | None = None
        self._due = 0  # frames whose time has been reached
        self.frames = 0  # frames handed to the encoder
        self._writer = None
        self._temporary: str | None = None
        self._finished = False
        scale = self.height / 480.0
        self._path_width = max(3, round(5 * scale))
        self._trace_width = max(3, round(10 * scale))
        self._thin = max(1, round(2 * scale))
        # Height [m] at which the robot's outline and heading are drawn: about its top.
        self._robot_top = 0.1
        self._font = None
        self._small_font = None
        self._font_sizes = (max(10, round(22 * scale)), max(8, round(14 * scale)))
        self.top = overview_camera(
            scenario, trajectory, self._robot_radius, self.width, self.height
        )
        self._top_ground = None
        total = None
        if expected_duration is not None and math.isfinite(expected_duration):
            total = math.floor(expected_duration * self.fps + 1e-9) + 1
        self._progress_total = total
        self._progress_enabled = progress
        self._bar = None

    # --- properties ---------------------------------------------------------------------

    @property
    def renderer(self) -> str | None:
        """``egl`` or ``tiny`` once the first frame is rendered, else None."""
        return self._renderer.name if self._renderer is not None else None

    def camera_for(self, x: float, y: float) -> Camera:
        """The camera of a frame with the robot at (`x`, `y`) [m]."""
        if self.camera_kind == "top":
            return self.top
        return follow_camera(x, y, self.width, self.height)

    # --- the observer --------------------------------------------------------------------

    def __call__(self, world, t: float, state) -> None:
        """Render a frame if simulated time `t` [s] has reached the next frame time."""
        if self._finished:
            return
        if self._renderer is None:
            self._start(world)
        elif t * self.fps + 1e-9 < self._due:
            return
        # Every frame time passed since the last call gets a frame: with a physics step
        # longer than the frame interval one render fills several.
        due = math.floor(t * self.fps + 1e-9) + 1
        copies = max(due - self._due, 1)
        self._due += copies
        self._trace.append((state.x, state.y))
        for contact in world.obstacle_contacts():
            self._marks.append(_Mark(t, contact.obstacle, tuple(contact.point)))
        camera = self.camera_for(state.x, state.y)
        image = self._ground_under(self._renderer.render_raw(camera), camera, state)
        pose = (state.x, state.y, state.heading)
        frame = _Frame(image, camera, t, pose, len(self._trace), copies)
        self._flush_pending()
        self._pending = frame

    def _start(self, world) -> None:
        self._timestep = world.timestep
        self._renderer = FrameRenderer(world, self._renderer_choice)
        from tqdm import tqdm

        self._bar = tqdm(
            total=self._progress_total,
            unit="frame",
            desc=f"video {self.path.name}",
            file=sys.stderr,
            disable=None if self._progress_enabled is None else not self._progress_enabled,
            leave=False,
        )
        self._writer = self._open_writer()

    def _ground_under(self, raw, camera: Camera, state):
        """The rendered image with the ground painted wherever the depth is the far plane."""
        from PIL import Image

        rgba, depth = raw
        mask = Image.fromarray((depth >= _FAR_DEPTH).view(np.uint8) * np.uint8(255), "L")
        rendered = Image.fromarray(rgba, "RGBA").convert("RGB")
        return Image.composite(self._ground_for(camera, state), rendered, mask)

    def _ground_for(self, camera: Camera, state):
        if camera is self.top:
            if self._top_ground is None:
                bounds = scenario_bounds(self._scenario, self._trajectory, self._robot_radius)
                center = (0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3]))
                reach = 2.0 * max(bounds[2] - bounds[0], bounds[3] - bounds[1], 1.0)
                step = _grid_step(camera.pixels_per_metre(center))
                self._top_ground = _ground_image(camera, center, reach, step)
            return self._top_ground
        step = _grid_step(camera.pixels_per_metre((state.x, state.y)), 60.0)
        return _ground_image(camera, (state.x, state.y), _FOLLOW_GRID_REACH, step)

    # --- writing ----------------------------------------------------------------------------

    def _open_writer(self):
        import imageio.v2 as imageio_v2
        import imageio.v3 as iio

        descriptor, temporary = tempfile.mkstemp(
            dir=None if self._in_place else self.path.parent,
            prefix=f".{self.path.stem}.",
            suffix=self.format,
        )
        os.close(descriptor)
        self._temporary = temporary
        if self.format == ".mp4":
            # macro_block_size=2: keep the size asked for (even sides are all H.264 needs)
            # rather than imageio's default of resizing to multiples of 16.
            return imageio_v2.get_writer(
                temporary, format="FFMPEG", mode="I", fps=self.fps, codec="libx264",
                pixelformat="yuv420p", quality=_MP4_QUALITY, macro_block_size=2,
                output_params=["-preset", "veryfast"], ffmpeg_log_level="error",
            )  # fmt: skip
        self._gif_durations: list[int] = []
        return iio.imopen(temporary, "w", plugin="pillow", extension=".gif")

    def _write(self, image: np.ndarray) -> None:
        if self.format == ".mp4":
            self._writer.append_data(image)
        else:
            # GIF delays are whole centiseconds: round the cumulative time, so that 30 fps
            # alternates 30 and 40 ms and the video keeps the run's pace. The list grows
            # with each frame, and the last call's list is the one saved.
            k = len(self._gif_durations)
            delay = round(100 * (k + 1) / self.fps) - round(100 * k / self.fps)
            self._gif_durations.append(10 * max(delay, 1))
            # A quantised (palette) copy per frame keeps a third of the memory: Pillow
            # holds every GIF frame until the file is closed.
            self._writer.write(image, is_batch=False, duration=self._gif_durations, loop=0, bits=8)
        self.frames += 1
        if self._bar is not None:
            self._bar.update(1)

    def _flush_pending(self, result=None) -> None:
        frame = self._pending
        if frame is None:
            return
        self._pending = None
        self._last = frame
        # Each copy is drawn anew: its frame number differs, and Pillow would merge
        # identical GIF frames into one longer frame.
        for _ in range(frame.copies):
            self._write(self._compose(frame, result))

    # --- overlay ------------------------------------------------------------------------------

    def _compose(self, frame: _Frame, result=None) -> np.ndarray:
        from PIL import ImageDraw

        if self._font is None:
            self._font = _font(self._font_sizes[0])
            self._small_font = _font(self._font_sizes[1])
        camera = frame.camera
        image = frame.image.copy()
        draw = ImageDraw.Draw(image, "RGBA")
        scenario = self._scenario
        ppm = camera.pixels_per_metre((frame.pose[0], frame.pose[1]))

        marks = [m for m in self._marks if m.time <= frame.time + 1e-9]
        if result is not None:
            marks = self._marks + [
                _Mark(c.time, c.obstacle, tuple(c.point)) for c in result.contacts
            ]
        thin = self._thin
        for index in sorted({m.obstacle for m in marks}):
            if 0 <= index < len(scenario.obstacles):
                obstacle = scenario.obstacles[index]
                ring = _circle(obstacle.center, obstacle.radius, obstacle.height)
                self._polyline(draw, camera, ring, CONTACT_RGB, thin + 1)

        # The driven trace is a translucent band under the planned path, so both stay visible.
        trace = self._trace[: frame.trace_length]
        if len(trace) > 1:
            band = (*TRACE_RGB, _TRACE_ALPHA)
            self._polyline(draw, camera, trace, band, self._trace_width)
        self._polyline(draw, camera, self._path_points, PATH_RGB, self._path_width)
        radius = max(self._robot_radius, 0.05)
        self._polyline(draw, camera, _circle(scenario.robot.start, radius), _START_RGB, thin)
        goal = scenario.goal.position
        self._polyline(draw, camera, _circle(goal, radius), _GOAL_RGB, thin + 1)
        arm = 0.5 * radius
        for dx, dy in ((arm, 0.0), (0.0, arm)):
            line = [(goal[0] - dx, goal[1] - dy), (goal[0] + dx, goal[1] + dy)]
            self._polyline(draw, camera, line, _GOAL_RGB, thin + 1)

        x, y, heading = frame.pose
        top = self._robot_top
        self._polyline(draw, camera, _circle((x, y), radius, top), _ROBOT_RGB, thin)
        nose = [(x, y, top), (x + radius * math.cos(heading), y + radius * math.sin(heading), top)]
        self._polyline(draw, camera, nose, _HEADING_RGB, thin + 1)

        dot = max(3.0, 0.03 * ppm, self._path_width + 1.0)
        for mark in marks:
            projected = camera.project([mark.point])[0]
            if np.isfinite(projected).all():
                u, v = projected
                draw.ellipse(
                    (u - dot, v - dot, u + dot, v + dot),
                    fill=CONTACT_RGB, outline=(255, 255, 255), width=max(1, round(dot / 4)),
                )  # fmt: skip

        self._caption(draw, frame, marks, result)
        return np.asarray(image)

    def _polyline(self, draw, camera: Camera, points, colour, width: int) -> None:
        for piece in camera.polylines(points):
            draw.line([tuple(q) for q in piece], fill=colour, width=width)

    def _caption(self, draw, frame: _Frame, marks: list[_Mark], result) -> None:
        pad = max(3, round(self.height / 96))
        lines = [(f"t = {frame.time:.2f} s", self._font, _TEXT_RGB)]
        lines.append((f"{self._scenario.name}  frame {self.frames}", self._small_font, _TEXT_RGB))
        if marks:
            first = min(marks, key=lambda m: m.time)
            touched = sorted({m.obstacle for m in marks})
            lines.append(
                (
                    f"contact: obstacle {', '.join(map(str, touched))} at {first.time:.2f} s",
                    self._small_font,
                    CONTACT_RGB,
                )
            )
        if result is not None:
            end = result.steps * (self._timestep or 0.0)
            lines.append(
                (
                    f"{result.status} at {end:.2f} s",
                    self._small_font,
                    _STATUS_RGB.get(result.status, _TEXT_RGB),
                )
            )
        boxes = [draw.textbbox((0, 0), text, font=font) for text, font, _ in lines]
        width = max(box[2] for box in boxes) + 2 * pad
        height = sum(box[3] + pad // 2 for box in boxes) + 2 * pad
        draw.rectangle((0, 0, width, height), fill=_TEXT_BOX_RGBA)
        top = pad
        for (text, font, colour), box in zip(lines, boxes, strict=True):
            draw.text((pad, top), text, font=font, fill=colour)
            top += box[3] + pad // 2

    # --- the end -------------------------------------------------------------------------------

    def finish(self, result):
        """Write the last frames, close the file and move it to `path`.

        The final frame marks every contact of `result` and shows its status. Frames follow
        to the run's end time, so the video has ``floor(duration * fps) + 1`` frames.

        Parameters
        ----------
        result : sim.core.runner.RunResult
            The run's result.

        Returns
        -------
        RunResult
            `result` with ``renderer`` set; unchanged if nothing was simulated, in which case
            no file is written.
        """
        if self._finished:
            raise RuntimeError("finish() was already called")
        if self._renderer is None or self._pending is None:
            self.abort()
            return result
        try:
            end = result.steps * self._timestep
            due = math.floor(end * self.fps + 1e-9) + 1
            extra = due - self._due
            if extra > 0:
                # Frame times between the last control step and the run's end show its
                # final state, with the outcome.
                self._flush_pending()
                self._pending = dataclasses.replace(self._last, copies=extra)
                self._due = due
            self._flush_pending(result)
            self._close_writer()
            if self._in_place:
                shutil.copyfile(self._temporary, self.path)
                os.unlink(self._temporary)
            else:
                os.chmod(self._temporary, 0o666 & ~_umask())
                os.replace(self._temporary, self.path)
            self._temporary = None
        except BaseException:
            self.abort()
            raise
        self._finished = True
        if self._bar is not None:
            self._bar.close()
        return dataclasses.replace(result, renderer=self.renderer)

    def _close_writer(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()

    def abort(self) -> None:
        """Stop, and remove the temporary file; `path` is left as it was. Idempotent."""
        self._finished = True
        self._pending = None
        with contextlib.suppress(Exception):
            self._close_writer()
        if self._temporary is not None:
            with contextlib.suppress(OSError):
                os.unlink(self._temporary)
            self._temporary = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def record(
    scenario,
    path: str | os.PathLike[str],
    method: str | None = None,
    *,
    plan=None,
    size: tuple[int, int] = DEFAULT_SIZE,
    fps: float = DEFAULT_FPS,
    camera: str = "top",
    renderer: str = "auto",
    progress: bool | None = None,
    max_time: float | None = None,
    gains=None,
    stop_on_contact: bool = True,
    check: bool = True,
):
    """Run `scenario` as `sim.core.runner.run` does, and write a video of it to `path`.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario.
    path : path-like
        Output file: ``.mp4`` (H.264) or ``.gif``. Written whole or not at all.
    method : str, optional
        Planning method; default the scenario's.
    plan : planner.Plan, optional
        Drive this plan instead of planning.
    size : tuple of int
        Frame width and height [px]; default 640x480. MP4 needs both even.
    fps : float
        Frame rate [frames/s] in simulated time; default 30.
    camera : str
        ``top`` (default): the whole scenario from above; ``follow``: tracks the robot.
    renderer : str
        ``auto`` (default): PyBullet's EGL plugin if it loads, else TinyRenderer;
        ``egl`` or ``tiny`` to insist.
    progress : bool or None
        Progress bar on stderr; None (default) shows it when stderr is a terminal.
    max_time, gains, stop_on_contact, check
        As for `sim.core.runner.run`.

    Returns
    -------
    sim.core.runner.RunResult
        The run's result, with ``renderer`` (``egl`` or ``tiny``) and ``plan_time_s`` when
        this call planned. If no path was found nothing is simulated and no file written.

    Raises
    ------
    VideoError
        If a video option is invalid (checked before any work).
    RendererUnavailableError
        If ``renderer="egl"`` and the plugin does not load.
    OSError
        If the video cannot be written; `path` is then left as it was.

    Examples
    --------
    >>> from sim.core.scenario import load_scenario
    >>> scenario = load_scenario("scenarios/paper/shortest_path.toml")  # doctest: +SKIP
    >>> record(scenario, "run.mp4").renderer  # doctest: +SKIP
    'egl'
    """
    from sim.core.controller import reference_for
    from sim.core.robot import load_robot_geometry
    from sim.core.runner import run

    check_video_options(path, size, fps, camera, renderer)
    geometry = load_robot_geometry(scenario.robot.urdf)
    robot_radius = (
        scenario.robot.radius if scenario.robot.radius is not None else geometry.footprint_radius
    )
    planned_here = plan is None
    if plan is None:
        plan = scenario.plan(method)
    if not plan.found or plan.trajectory is None:
        result = run(scenario, plan=plan, max_time=max_time, gains=gains)  # no_path
        return dataclasses.replace(result, plan_time_s=plan.plan_time) if planned_here else result
    limit = float(scenario.sim.max_time if max_time is None else max_time)
    reference = reference_for(
        plan.trajectory, geometry, speed=scenario.robot.speed, accel=scenario.robot.accel,
        resolution=scenario.planner.resolution, start_heading=scenario.robot.heading,
    )  # fmt: skip
    recorder = VideoRecorder(
        path, scenario, plan.trajectory, size=size, fps=fps, camera=camera, renderer=renderer,
        robot_radius=robot_radius, progress=progress,
        expected_duration=min(reference.duration + 0.5, limit),
    )  # fmt: skip
    try:
        with silenced(1):
            result = run(
                scenario, plan=plan, max_time=max_time, observer=recorder, gains=gains,
                stop_on_contact=stop_on_contact, check=check,
            )  # fmt: skip
        result = recorder.finish(result)
    except BaseException:
        recorder.abort()
        raise
    return dataclasses.replace(result, plan_time_s=plan.plan_time) if planned_here else result
