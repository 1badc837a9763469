"""Cameras of a video: pinhole matrices as PyBullet takes them, the projection of world points
to pixels (clipped against the near plane), a top view fitted to a field, and a follow view."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = [
    "Camera",
    "fitted_size",
    "follow_camera",
    "padded_extent",
    "scenario_bounds",
    "top_camera",
]

# Top camera: the eye stands this many half-extents above the scene, so that it frames like
# a plan view: the top of an obstacle of height h at the image edge shows h / 10 off its
# footprint (3 cm for the default 0.3 m).
_TOP_DISTANCE_FACTOR = 10.0
# Border around the field, as a fraction of its larger side, and at least this many metres.
_MARGIN = 0.03
_MIN_MARGIN = 0.1
# Follow camera: eye behind (towards -y) and above the robot [m], vertical field of view [deg].
_FOLLOW_BACK = 1.2
_FOLLOW_HEIGHT = 1.8
_FOLLOW_FOV = 55.0
# Points more than this many half-widths off-screen are clipped before drawing.
_GUARD_BAND = 3.0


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

    def crop(self, box: Sequence[int]) -> Camera:
        """The camera that renders only the pixels `box` (left, top, right, bottom) of this
        one's image, the right and bottom edges excluded: the same view through an off-centre
        frustum, so its image is that part of this camera's.

        Examples
        --------
        >>> camera = top_camera((0.0, 0.0, 4.0, 3.0), 640, 480)
        >>> part = camera.crop((300, 200, 340, 260))
        >>> (part.width, part.height), (camera.project([(2.2, 1.7)]) - (300, 200)).round(2)
        ((40, 60), array([[49.13,  9.87]]))
        >>> part.project([(2.2, 1.7)]).round(2)
        array([[49.13,  9.87]])
        """
        left, top, right, bottom = (int(v) for v in box)
        if not (0 <= left < right <= self.width and 0 <= top < bottom <= self.height):
            raise ValueError(f"box: must lie in the {self.width}x{self.height} image, got {box}")
        # The box in normalised device coordinates, mapped onto [-1, 1] in clip space.
        x0, x1 = 2.0 * left / self.width - 1.0, 2.0 * right / self.width - 1.0
        y0, y1 = 1.0 - 2.0 * bottom / self.height, 1.0 - 2.0 * top / self.height
        sx, sy = 2.0 / (x1 - x0), 2.0 / (y1 - y0)
        window = np.array(
            [[sx, 0, 0, -sx * 0.5 * (x0 + x1)], [0, sy, 0, -sy * 0.5 * (y0 + y1)],
             [0, 0, 1, 0], [0, 0, 0, 1]]
        )  # fmt: skip
        projection = window @ np.asarray(self.projection, dtype=float).reshape(4, 4).T
        return Camera(right - left, bottom - top, self.view, tuple(projection.T.ravel()))

    def pixels_per_metre(self, point=(0.0, 0.0)) -> float:
        """Image scale [px/m] on the ground at `point` (x, y) [m], along x."""
        x, y = point
        a, b = self.project([(x - 0.5, y), (x + 0.5, y)])
        return float(np.hypot(*(b - a)))


def scenario_bounds(
    scenario: Scenario,
    trajectory=None,
    robot_radius: float = 0.0,
    walls: Sequence[float] | None = None,
) -> tuple[float, float, float, float]:
    """Bounding box (xmin, ymin, xmax, ymax) [m] of what a view of `scenario` must show.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        Its start, goal and obstacles are shown.
    trajectory : planner.Trajectory, optional
        The planned path, shown too.
    robot_radius : float
        The robot's positions are padded by this [m].
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]; when given, the box is the walls'.

    Examples
    --------
    >>> scenario_bounds(None, walls=(0, 0, 10, 2.6))
    (0.0, 0.0, 10.0, 2.6)
    """
    if walls is not None:
        xmin, ymin, xmax, ymax = (float(v) for v in walls)
        return (xmin, ymin, xmax, ymax)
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


def _padded(bounds: Sequence[float]) -> tuple[float, float, float, float]:
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    pad = max(_MARGIN * max(xmax - xmin, ymax - ymin), _MIN_MARGIN)
    return (xmin - pad, ymin - pad, xmax + pad, ymax + pad)


def padded_extent(bounds: Sequence[float]) -> tuple[float, float]:
    """Width and height [m] of what a top view of `bounds` frames, its margin included."""
    xmin, ymin, xmax, ymax = _padded(bounds)
    return (xmax - xmin, ymax - ymin)


def fitted_size(
    bounds: Sequence[float], long_side: int, bands: int = 0, min_side: int = 16, side: int = 0
) -> tuple[int, int]:
    """A frame size (width, height) [px] whose field area has the aspect of `bounds`.

    The field's longer side gets `long_side` px; `bands` px (caption and legend) are added
    to the height, or `side` px (a panel beside the field) to the width; both sides are
    even, as H.264 needs, and at least `min_side`.

    Examples
    --------
    >>> fitted_size((0.0, 0.0, 10.0, 2.6), 640, bands=60)
    (640, 254)
    >>> fitted_size((0.0, 0.0, 4.5, 14.0), 640, side=160)
    (392, 640)
    """
    xmin, ymin, xmax, ymax = _padded(bounds)
    width, height = xmax - xmin, ymax - ymin
    if width >= height:
        columns, rows = long_side, long_side * height / width
    else:
        rows = long_side - bands
        columns = rows * width / height

    def even(value: float) -> int:
        return max(2 * math.ceil(value / 2 - 1e-9), min_side + min_side % 2)

    return even(columns + side), even(rows + bands)


def top_camera(
    bounds: Sequence[float],
    width: int,
    height: int,
    *,
    top: float = 1.0,
    header: int = 0,
    footer: int = 0,
    side: int = 0,
) -> Camera:
    """A camera straight above `bounds` (xmin, ymin, xmax, ymax) [m] that frames all of it.

    Parameters
    ----------
    bounds : sequence of float
        The ground rectangle to show [m]; a small margin is added around it.
    width, height : int
        Image size [px]. The rectangle is scaled to fill the area between the bands, centred
        in it, with its aspect kept.
    top : float
        Height [m] of the tallest thing in view; the near plane stays above it.
    header, footer : int
        Rows [px] kept clear at the top (caption) and the bottom (legend, scale bar).
    side : int
        Columns [px] kept clear at the right (a panel with caption, legend and scale bar).

    Returns
    -------
    Camera
        +x points right and +y up in the image.
    """
    import pybullet

    if not 0 <= header + footer < height:
        raise ValueError(f"header + footer: must be < height {height}, got {header + footer}")
    if not 0 <= side < width:
        raise ValueError(f"side: must be < width {width}, got {side}")
    xmin, ymin, xmax, ymax = _padded(bounds)
    rows = height - header - footer
    columns = width - side
    scale = min(columns / max(xmax - xmin, 1e-3), rows / max(ymax - ymin, 1e-3))  # [px/m]
    half_height = 0.5 * height / scale
    aspect = width / height
    # The field's centre sits in the middle of the rows between the bands, and of the
    # columns left of the panel.
    cx = 0.5 * (xmin + xmax) + 0.5 * side / scale
    cy = 0.5 * (ymin + ymax) + 0.5 * (header - footer) / scale
    distance = _TOP_DISTANCE_FACTOR * max(half_height * aspect, half_height) + top
    fov = math.degrees(2.0 * math.atan(half_height / distance))
    near = max(0.1, distance - top - 1.0)
    view = pybullet.computeViewMatrix((cx, cy, distance), (cx, cy, 0.0), (0.0, 1.0, 0.0))
    projection = pybullet.computeProjectionMatrixFOV(fov, aspect, near, distance + 1.0)
    return Camera(int(width), int(height), tuple(view), tuple(projection))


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
