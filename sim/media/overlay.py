"""What is drawn over a rendered frame: the ground and grid, the planned path, the driven
trace, start, goal, walls, contacts, a robot marker that stays visible at any scale, the
caption (simulated time, outcome), a legend and a scale bar. It draws and decides nothing.

The top camera keeps a header band (caption) and a footer band (legend, scale bar) clear of
the field; `bands` gives their heights, so that the camera can frame the field between them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.media.camera import Camera

__all__ = [
    "CONTACT_RGB",
    "GOAL_RGB",
    "OVERLAY_RGB",
    "PATH_RGB",
    "ROBOT_RGB",
    "TRACE_ON_GROUND_RGB",
    "TRACE_RGB",
    "WALL_RGB",
    "FrameLayout",
    "FrameState",
    "Overlay",
    "Scene",
    "SensingView",
    "bands",
    "format_time",
    "frame_layout",
    "grid_step",
    "ground_image",
    "side_panel_width",
]

#: Colour of the planned path.
PATH_RGB: tuple[int, int, int] = (226, 24, 190)
#: Colour of the path the robot has driven so far, a translucent band under the planned path.
TRACE_RGB: tuple[int, int, int] = (0, 150, 70)
#: Colour of contact markers and of the outline of a touched obstacle.
CONTACT_RGB: tuple[int, int, int] = (235, 20, 20)
#: Colour of the robot marker.
ROBOT_RGB: tuple[int, int, int] = (20, 60, 200)
#: Colour of the goal marker.
GOAL_RGB: tuple[int, int, int] = (240, 140, 0)
#: Colour of the field's walls.
WALL_RGB: tuple[int, int, int] = (60, 45, 30)
#: Colours of what a sensing navigator shows: its lidar's points, its map, its current path.
SCAN_RGB: tuple[int, int, int] = (255, 110, 0)
MAP_RGB: tuple[int, int, int] = (0, 140, 190)
NAV_PATH_RGB: tuple[int, int, int] = (150, 40, 200)
_TRACE_ALPHA = 150
_START_RGB = (70, 70, 70)
_HEADING_RGB = (255, 255, 255)
_GROUND_RGB = (238, 238, 232)
_GRID_RGB = (212, 212, 204)
_TEXT_RGB = (20, 20, 20)
_BAND_RGBA = (252, 252, 250, 235)
_STATUS_RGB = {
    "arrived": (0, 130, 60),
    "collided": CONTACT_RGB,
    "timeout": (200, 110, 0),
}


def _blend(colour, under, alpha: int) -> tuple[int, int, int]:
    a = alpha / 255.0
    return tuple(round(a * c + (1 - a) * u) for c, u in zip(colour, under, strict=True))


#: The driven trace as it shows over the ground: drawn at an alpha.
TRACE_ON_GROUND_RGB: tuple[int, int, int] = _blend(TRACE_RGB, _GROUND_RGB, _TRACE_ALPHA)
#: Every colour the overlay draws, and its translucent ones over the ground and the grid: a
#: GIF's palette holds each of them exactly (see `sim.media.video.VideoWriter`).
OVERLAY_RGB: tuple[tuple[int, int, int], ...] = tuple(dict.fromkeys([
    PATH_RGB, TRACE_RGB, CONTACT_RGB, ROBOT_RGB, GOAL_RGB, WALL_RGB, _START_RGB, _HEADING_RGB,
    _GROUND_RGB, _GRID_RGB, _TEXT_RGB, *_STATUS_RGB.values(), (255, 255, 255),
    TRACE_ON_GROUND_RGB, _blend(TRACE_RGB, _GRID_RGB, _TRACE_ALPHA),
    _blend(_BAND_RGBA[:3], _GROUND_RGB, _BAND_RGBA[3]),
    _blend(_BAND_RGBA[:3], _GRID_RGB, _BAND_RGBA[3]),
    _blend(TRACE_RGB, _blend(_BAND_RGBA[:3], _GROUND_RGB, _BAND_RGBA[3]), _TRACE_ALPHA),
]))  # fmt: skip
# The robot marker is at least this many pixels across, whatever the scale.
_MIN_ROBOT_PX = 14
# Height [m] at which the robot marker is drawn: about the top of the robot.
_ROBOT_TOP = 0.1
# Below this frame width or height [px] the footer (legend, scale bar) is left out.
_MIN_FOOTER_WIDTH = 240
_MIN_FOOTER_HEIGHT = 140
# Font sizes [px] of the time and the rest wherever a legend is drawn: legible.
_PANEL_FONTS = (16, 12)
# The side panel is at least this wide [px], and leaves the field at least this much.
_MIN_PANEL = 140
_MIN_FIELD_PX = 48


def _font_sizes(width: int, height: int) -> tuple[int, int]:
    scale = min(width, 2.5 * height) / 640.0
    big, small = max(9, round(19 * scale)), max(8, round(13 * scale))
    if _has_footer(width, height):  # a legend is worth showing only where it can be read
        big, small = max(big, _PANEL_FONTS[0]), max(small, _PANEL_FONTS[1])
    return big, small


def _has_footer(width: int, height: int) -> bool:
    return width >= _MIN_FOOTER_WIDTH and height >= _MIN_FOOTER_HEIGHT


def _pad(small: int) -> int:
    return max(2, round(small / 3))


def bands(width: int, height: int) -> tuple[int, int]:
    """Heights [px] of the header (caption) and footer (legend, scale bar) of a frame laid
    out with bands (see `frame_layout`).

    Examples
    --------
    >>> bands(640, 254)
    (44, 21)
    """
    big, small = _font_sizes(width, height)
    pad = _pad(small)
    header = big + small + 3 * pad
    footer = small + 2 * pad if _has_footer(width, height) else 0
    return header, footer


def side_panel_width(height: int) -> int:
    """Width [px] of the side panel of a frame `height` px tall: a quarter of it, at least
    `_MIN_PANEL` (so that its text is 12 px or more and its legend fits).

    Examples
    --------
    >>> side_panel_width(640), side_panel_width(300)
    (160, 140)
    """
    return max(_MIN_PANEL, round(0.25 * height))


@dataclass(frozen=True, slots=True)
class FrameLayout:
    """Where a frame's field, caption, legend and scale bar go.

    Attributes
    ----------
    header, footer : int
        Rows [px] of the caption band at the top and the legend band at the bottom; 0 with a
        side panel.
    side : int
        Columns [px] of the panel at the right that holds caption, legend and scale bar; 0
        with bands.
    big, small : int
        Font sizes [px] of the time and of every other text.
    """

    header: int
    footer: int
    side: int
    big: int
    small: int


def frame_layout(width: int, height: int, field: tuple[float, float] | None = None) -> FrameLayout:
    """The layout of a `width` x `height` frame of a top view of a `field` (its width and
    height [m], margin included): bands above and below it, or a panel beside it, whichever
    shows the field larger. A tall field gets the panel, where the text stays 12 px or more
    however narrow the field; without `field` (a camera that follows the robot), bands.

    Examples
    --------
    >>> frame_layout(640, 254, (10.2, 2.8)).side, frame_layout(372, 640, (4.9, 14.0)).side
    (0, 160)
    """
    header, footer = bands(width, height)
    big, small = _font_sizes(width, height)
    banded = FrameLayout(header, footer, 0, big, small)
    side = side_panel_width(height)
    if field is None or width - side < _MIN_FIELD_PX:
        return banded
    fw, fh = (max(float(v), 1e-9) for v in field)
    with_bands = min(width / fw, (height - header - footer) / fh)
    with_panel = min((width - side) / fw, height / fh)
    if with_panel <= 1.02 * with_bands:
        return banded
    scale = height / 640.0
    fonts = max(_PANEL_FONTS[0], round(19 * scale)), max(_PANEL_FONTS[1], round(13 * scale))
    return FrameLayout(0, 0, side, *fonts)


def _fitting_step(pixels_per_metre: float, room: float) -> float:
    """The longest of 0.001, 0.002, 0.005, ..., 1, 2, 5, ... m that is at most `room` px."""
    best = 0.001
    for exponent in range(-3, 7):
        for mantissa in (1.0, 2.0, 5.0):
            step = mantissa * 10.0**exponent
            if step * pixels_per_metre <= room:
                best = step
    return best


def format_time(seconds: float, fps: float) -> str:
    """A simulated time [s] with the digits that tell frames at `fps` apart (at least two).

    Examples
    --------
    >>> format_time(13.7458, 30.0), format_time(0.125, 120.0)
    ('13.75 s', '0.125 s')
    """
    digits = max(2, math.ceil(math.log10(max(fps, 1.0)) - 1e-9))
    return f"{seconds:.{digits}f} s"


def grid_step(pixels_per_metre: float, minimum_px: float = 40.0) -> float:
    """The smallest of 0.1, 0.2, 0.5, 1, 2, 5, ... m that is at least `minimum_px` on screen."""
    for exponent in range(-1, 7):
        for mantissa in (1.0, 2.0, 5.0):
            step = mantissa * 10.0**exponent
            if step * pixels_per_metre >= minimum_px:
                return step
    return step


def ground_image(camera: Camera, center: tuple[float, float], reach: float, step: float):
    """A PIL image of the flat ground with a grid every `step` m, out to `reach` m."""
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


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: a fixed bitmap font
        return ImageFont.load_default()


@dataclass(frozen=True, slots=True)
class Scene:
    """What every frame shows that does not change during the run.

    Attributes
    ----------
    name : str
        Scenario name, in the caption.
    path : numpy.ndarray
        Points (n, 2) [m] of the planned path.
    start, goal : tuple of float
        Start and goal positions (x, y) [m].
    robot_radius : float
        Footprint radius [m] of the robot.
    obstacles : tuple
        The scenario's obstacles (``center``, ``radius``, ``height``); touched ones are ringed.
    walls : tuple of float or None
        The field's walls (xmin, ymin, xmax, ymax) [m], or None for an open field.
    sensing : bool
        True for a navigator that senses and plans as it goes: the legend then names its
        path, map and scan rather than one plan.
    """

    name: str
    path: np.ndarray
    start: tuple[float, float]
    goal: tuple[float, float]
    robot_radius: float
    obstacles: tuple
    walls: tuple[float, float, float, float] | None = None
    sensing: bool = False


@dataclass(frozen=True, slots=True)
class SensingView:
    """What a navigator that senses knows at a frame.

    Attributes
    ----------
    scan : numpy.ndarray
        The latest scan's points (k, 2) [m].
    disks : numpy.ndarray
        The disks it has mapped (m, 3): x, y, radius [m].
    marks : numpy.ndarray
        The costmap cells it has marked (p, 2) [m].
    path : numpy.ndarray
        The path it follows now (q, 2) [m].
    """

    scan: np.ndarray
    disks: np.ndarray
    marks: np.ndarray
    path: np.ndarray


@dataclass(frozen=True, slots=True)
class FrameState:
    """What changes from frame to frame.

    Attributes
    ----------
    time : float
        Simulated time [s] the frame is stamped with.
    pose : tuple of float
        Robot pose (x [m], y [m], heading [rad]).
    trace : numpy.ndarray
        Positions (k, 2) [m] driven so far.
    contacts : tuple of sim.core.runner.Contact
        Contacts seen so far.
    number : int
        Frame number, from 0.
    status : str or None
        The run's status on its final frames (the outcome is then shown), else None.
    status_time : float or None
        When the outcome came [s]: the arrival time, or the run's end; None with no status.
    sensing : SensingView or None
        A sensing navigator's scan, map and current path; None for a planned run.
    """

    time: float
    pose: tuple[float, float, float]
    trace: np.ndarray
    contacts: tuple
    number: int
    status: str | None = None
    status_time: float | None = None
    sensing: SensingView | None = None


class Overlay:
    """Draws a `Scene` and a `FrameState` onto rendered frames of one size.

    Parameters
    ----------
    scene : Scene
        The fixed part of the picture.
    width, height : int
        Frame size [px]; line widths and fonts scale with it.
    fps : float
        Frame rate [frames/s]: times are printed with the digits it needs.
    layout : FrameLayout, optional
        Bands or a side panel (`frame_layout`); default bands.
    """

    def __init__(
        self, scene: Scene, width: int, height: int, fps: float, layout: FrameLayout | None = None
    ) -> None:
        self.scene = scene
        self.width, self.height = int(width), int(height)
        self.fps = float(fps)
        self.layout = layout or frame_layout(self.width, self.height)
        self.header, self.footer, self.side = (
            self.layout.header,
            self.layout.footer,
            self.layout.side,
        )
        # Lines scale with the field's longer side on screen, within 2.5 times its shorter.
        long, short = sorted((self.width - self.side, self.height), reverse=True)
        scale = min(long, 2.5 * short) / 640.0
        self._path_width = max(3, round(5 * scale))
        # The trace's band shows on both sides of the plan's line, however small the frame.
        self._trace_width = max(self._path_width + 4, round(9 * scale))
        self._thin = max(1, round(2 * scale))
        big, small = self.layout.big, self.layout.small
        self._pad = _pad(small)
        self._big = _font(big)
        self._small = _font(small)
        self._cached = None  # (camera, its layer of what stands still)

    def draw(self, image, camera: Camera, state: FrameState) -> np.ndarray:
        """`image` (a PIL RGB image, changed in place) with everything drawn, as an array.

        What does not change while the camera stands still (path, start, goal, walls, the
        bands with legend and scale bar) is drawn once per camera into a transparent layer.
        """
        from PIL import ImageDraw

        draw = ImageDraw.Draw(image, "RGBA")
        scene = self.scene
        for index in sorted({c.obstacle for c in state.contacts}):
            if 0 <= index < len(scene.obstacles):
                obstacle = scene.obstacles[index]
                ring = _circle(obstacle.center, obstacle.radius, obstacle.height)
                self._polyline(draw, camera, ring, CONTACT_RGB, self._thin + 1)
        # The driven trace is a translucent band under the planned path, so both stay visible.
        if len(state.trace) > 1:
            band = (*TRACE_RGB, _TRACE_ALPHA)
            self._polyline(draw, camera, state.trace, band, self._trace_width)
        layer = self._layer(camera, state)
        image.paste(layer, (0, 0), layer)
        draw = ImageDraw.Draw(image, "RGBA")
        if state.sensing is not None:
            self._sensing(draw, camera, state.sensing)
        self._robot(draw, camera, state.pose)
        dot = max(3.0, self._path_width + 1.0)
        for contact in state.contacts:
            u, v = camera.project([contact.point])[0]
            if math.isfinite(u) and math.isfinite(v):
                self._dot(draw, (u, v), dot, CONTACT_RGB)
        self._caption(draw, state)
        return np.asarray(image)

    def _layer(self, camera: Camera, state: FrameState):
        if self._cached is not None and self._cached[0] is camera:
            return self._cached[1]
        from PIL import Image, ImageDraw

        layer = Image.new("RGBA", (self.width, self.height), (0, 0, 0, 0))
        draw = ImageDraw.Draw(layer, "RGBA")
        scene = self.scene
        if scene.walls is not None:
            xmin, ymin, xmax, ymax = scene.walls
            box = [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax), (xmin, ymin)]
            self._polyline(draw, camera, box, WALL_RGB, self._thin + 2)
        self._polyline(draw, camera, scene.path, PATH_RGB, self._path_width)
        radius = max(scene.robot_radius, 0.05)
        self._polyline(draw, camera, _circle(scene.start, radius), _START_RGB, self._thin)
        self._goal(draw, camera, radius)
        if self.side:
            self._panel(draw, camera, state)
        else:
            draw.rectangle((0, 0, self.width, self.header), fill=_BAND_RGBA)
        if self.footer:
            self._footer(draw, camera, state)
        self._cached = (camera, layer)
        return layer

    # --- pieces -------------------------------------------------------------------------------

    def _sensing(self, draw, camera: Camera, view: SensingView) -> None:
        """The map (disk outlines or marked cells), the current path and the scan's points."""
        for x, y, radius in view.disks:
            self._polyline(draw, camera, _circle((x, y), radius, count=16), MAP_RGB, self._thin)
        dot = max(1.0, 0.5 * self._thin)
        for points, colour in ((view.marks, MAP_RGB), (view.scan, SCAN_RGB)):
            if not len(points):
                continue
            pixels = camera.project(np.column_stack([points, np.zeros(len(points))]))
            for u, v in pixels[np.isfinite(pixels).all(axis=1)]:
                draw.ellipse((u - dot, v - dot, u + dot, v + dot), fill=colour)
        if len(view.path) > 1:
            self._polyline(draw, camera, view.path, NAV_PATH_RGB, max(2, self._path_width - 2))

    def _polyline(self, draw, camera: Camera, points, colour, width: int) -> None:
        for piece in camera.polylines(points):
            draw.line(piece.ravel().tolist(), fill=colour, width=width)

    def _dot(self, draw, at, radius: float, colour) -> None:
        u, v = at
        draw.ellipse(
            (u - radius, v - radius, u + radius, v + radius),
            fill=colour, outline=(255, 255, 255), width=max(1, round(radius / 4)),
        )  # fmt: skip

    def _goal(self, draw, camera: Camera, radius: float) -> None:
        goal = self.scene.goal
        self._polyline(draw, camera, _circle(goal, radius), GOAL_RGB, self._thin + 1)
        arm = 0.5 * radius
        for dx, dy in ((arm, 0.0), (0.0, arm)):
            line = [(goal[0] - dx, goal[1] - dy), (goal[0] + dx, goal[1] + dy)]
            self._polyline(draw, camera, line, GOAL_RGB, self._thin + 1)

    def _robot(self, draw, camera: Camera, pose) -> None:
        """A disc of the footprint, at least `_MIN_ROBOT_PX` across, with a heading wedge."""
        x, y, heading = pose
        centre, rim = camera.project([(x, y, _ROBOT_TOP), (x + 1.0, y, _ROBOT_TOP)])
        if not (np.isfinite(centre).all() and np.isfinite(rim).all()):
            return
        footprint = self.scene.robot_radius * float(np.hypot(*(rim - centre)))
        radius = max(footprint, 0.5 * _MIN_ROBOT_PX)
        u, v = centre
        # Seen through the camera, +y points up the image: the heading's row is negated.
        ahead = camera.project([(x + math.cos(heading), y + math.sin(heading), _ROBOT_TOP)])[0]
        direction = ahead - centre
        length = float(np.hypot(*direction))
        if not math.isfinite(length) or length == 0.0:
            return
        dx, dy = direction / length
        # Filled when the footprint is small; translucent over a rendered robot big enough.
        alpha = 255 if footprint < _MIN_ROBOT_PX else 110
        draw.ellipse(
            (u - radius, v - radius, u + radius, v + radius),
            fill=(*ROBOT_RGB, alpha), outline=ROBOT_RGB, width=self._thin,
        )  # fmt: skip

        # An arrowhead in the front half, notched, so that it reads as a direction at 14 px.
        def at(along: float, across: float) -> tuple[float, float]:
            return (
                u + radius * (along * dx - across * dy),
                v + radius * (along * dy + across * dx),
            )

        wedge = [at(0.95, 0.0), at(-0.2, 0.62), at(0.1, 0.0), at(-0.2, -0.62)]
        draw.polygon(wedge, fill=_HEADING_RGB)

    def _outcomes(self, state: FrameState) -> list[tuple[str, tuple[int, int, int]]]:
        parts = []
        if state.status is not None:
            when = state.time if state.status_time is None else state.status_time
            outcome = f"{state.status} at {format_time(when, self.fps)}"
            parts.append((outcome, _STATUS_RGB.get(state.status, _TEXT_RGB)))
        if state.contacts:
            first = min(state.contacts, key=lambda c: c.time)
            # The runner numbers the field's walls below 0.
            touched = sorted({c.obstacle for c in state.contacts if c.obstacle >= 0})
            what = [f"{'obstacle' if len(touched) == 1 else 'obstacles'} "
                    f"{', '.join(map(str, touched))}"] if touched else []  # fmt: skip
            if any(c.obstacle < 0 for c in state.contacts):
                what.append("wall")
            text = f"contact: {' and '.join(what)}, first at "
            parts.append((text + format_time(first.time, self.fps), CONTACT_RGB))
        return parts

    def _caption(self, draw, state: FrameState) -> None:
        pad = self._pad
        time = f"t = {format_time(state.time, self.fps)}"
        if self.side:
            self._panel_caption(draw, state, time)
            return
        draw.text((pad, pad), time, font=self._big, fill=_TEXT_RGB)
        label = f"{self.scene.name}  frame {state.number}"
        box = draw.textbbox((0, 0), label, font=self._small)
        draw.text((self.width - pad - box[2], pad), label, font=self._small, fill=_TEXT_RGB)
        parts = self._outcomes(state)
        left = pad
        top = self.header - pad - self._small.size
        for text, colour in parts:
            draw.text((left, top), text, font=self._small, fill=colour)
            left += draw.textbbox((0, 0), text, font=self._small)[2] + 3 * pad

    def _footer(self, draw, camera: Camera, state: FrameState) -> None:
        pad, small = self._pad, self._small.size
        top = self.height - self.footer
        draw.rectangle((0, top, self.width, self.height), fill=_BAND_RGBA)
        middle = top + self.footer / 2
        left = pad
        swatch = 1.6 * small
        scale_room = self._scale_bar_width(camera, state) + 2 * pad
        for label, kind, colour in self._legend_entries():
            text_width = draw.textbbox((0, 0), label, font=self._small)[2]
            if left + swatch + pad + text_width > self.width - scale_room:
                break
            self._legend_entry(draw, left, middle, label, kind, colour)
            left += swatch + 2 * pad + text_width + 2 * pad
        self._scale_bar(draw, camera, state, middle)

    def _legend_entries(self) -> list[tuple[str, str, tuple]]:
        entries = [("plan", "line", PATH_RGB), ("trace", "band", (*TRACE_RGB, _TRACE_ALPHA)),
                   ("start", "ring", _START_RGB), ("goal", "ring", GOAL_RGB),
                   ("robot", "robot", ROBOT_RGB), ("contact", "dot", CONTACT_RGB)]  # fmt: skip
        if self.scene.sensing:
            entries[:1] = [("path", "line", NAV_PATH_RGB), ("map", "ring", MAP_RGB),
                           ("scan", "dot", SCAN_RGB)]  # fmt: skip
        if self.scene.walls is not None:
            entries.append(("wall", "line", WALL_RGB))
        return entries

    def _legend_entry(self, draw, left: float, middle: float, label: str, kind: str, colour):
        """One entry: its swatch from `left` [px], its label after it, centred on `middle`."""
        small, pad = self._small.size, self._pad
        swatch = 1.6 * small
        a, b = (left, middle), (left + swatch, middle)
        if kind == "line":
            draw.line([a, b], fill=colour, width=self._path_width)
        elif kind == "band":
            draw.line([a, b], fill=colour, width=self._trace_width)
        elif kind == "ring":
            r = 0.4 * small
            centre = left + swatch / 2
            draw.ellipse((centre - r, middle - r, centre + r, middle + r), outline=colour,
                         width=self._thin + 1)  # fmt: skip
        elif kind == "robot":
            r = 0.45 * small
            centre = left + swatch / 2
            draw.ellipse((centre - r, middle - r, centre + r, middle + r), fill=colour)
            draw.polygon([(centre + 0.9 * r, middle), (centre - 0.3 * r, middle - 0.5 * r),
                          (centre - 0.3 * r, middle + 0.5 * r)], fill=_HEADING_RGB)  # fmt: skip
        else:
            self._dot(draw, (left + swatch / 2, middle), 0.4 * small, colour)
        draw.text((left + swatch + pad, middle), label, font=self._small, fill=_TEXT_RGB,
                  anchor="lm")  # fmt: skip

    # --- the side panel of a tall field ---------------------------------------------------

    def _panel(self, draw, camera: Camera, state: FrameState) -> None:
        """The panel's still part: its ground, the legend a row per entry, and the scale bar
        at its foot. The caption above the legend changes with every frame."""
        pad, small = self._pad, self._small.size
        left = self.width - self.side
        draw.rectangle((left, 0, self.width, self.height), fill=_BAND_RGBA)
        row = small + 2 * pad
        top = self._panel_legend_top()
        for k, (label, kind, colour) in enumerate(self._legend_entries()):
            self._legend_entry(draw, left + 2 * pad, top + (k + 0.5) * row, label, kind, colour)
        ppm = camera.pixels_per_metre(state.pose[:2])
        step = _fitting_step(ppm, self.side - 4 * pad)
        middle = self.height - 2 * pad - small
        bar_left = left + 2 * pad
        bar_right = bar_left + step * ppm
        tick = 0.35 * small
        draw.line([(bar_left, middle), (bar_right, middle)], fill=_TEXT_RGB, width=self._thin + 1)
        for u in (bar_left, bar_right):
            draw.line([(u, middle - tick), (u, middle + tick)], fill=_TEXT_RGB, width=self._thin)
        draw.text((bar_left, middle + tick + pad), f"{step:g} m", font=self._small,
                  fill=_TEXT_RGB, anchor="lt")  # fmt: skip

    def _panel_lines(self, draw, text: str, font) -> list[str]:
        """`text` broken into lines that fit the panel, at spaces where it can be."""
        room = self.side - 4 * self._pad
        lines, line = [], ""
        for word in text.split(" "):
            candidate = f"{line} {word}".strip()
            if line and draw.textbbox((0, 0), candidate, font=font)[2] > room:
                lines.append(line)
                line = word
            else:
                line = candidate
        lines.append(line)
        return lines

    def _panel_legend_top(self) -> float:
        # Below the caption's most lines: time, name (two), frame, outcome (two), contact
        # (three); the legend does not move from frame to frame.
        pad, small, big = self._pad, self._small.size, self._big.size
        return 2 * pad + big + 8 * (small + pad) + 2 * pad

    def _panel_caption(self, draw, state: FrameState, time: str) -> None:
        pad, small = self._pad, self._small.size
        left = self.width - self.side + 2 * pad
        draw.text((left, 2 * pad), time, font=self._big, fill=_TEXT_RGB)
        top = 2 * pad + self._big.size + pad
        lines = [(line, _TEXT_RGB) for line in self._panel_lines(draw, self.scene.name,
                                                                 self._small)[:2]]  # fmt: skip
        lines.append((f"frame {state.number}", _TEXT_RGB))
        for text, colour in self._outcomes(state):
            lines += [(line, colour) for line in self._panel_lines(draw, text, self._small)[:3]]
        bottom = self._panel_legend_top()
        for text, colour in lines:
            if top + small > bottom:
                break
            draw.text((left, top), text, font=self._small, fill=colour)
            top += small + pad

    def _scale_metres(self, camera: Camera, state: FrameState) -> tuple[float, float]:
        """The scale bar's length [m] and pixels per metre where the robot is."""
        ppm = camera.pixels_per_metre(state.pose[:2])
        step = grid_step(ppm, 0.08 * self.width)
        return step, ppm

    def _scale_bar_width(self, camera: Camera, state: FrameState) -> float:
        step, ppm = self._scale_metres(camera, state)
        label = f"{step:g} m"
        return step * ppm + self._pad + 0.6 * self._small.size * len(label)

    def _scale_bar(self, draw, camera: Camera, state: FrameState, middle: float) -> None:
        step, ppm = self._scale_metres(camera, state)
        label = f"{step:g} m"
        text_width = draw.textbbox((0, 0), label, font=self._small)[2]
        right = self.width - 2 * self._pad - text_width
        left = right - step * ppm
        tick = 0.35 * self._small.size
        draw.line([(left, middle), (right, middle)], fill=_TEXT_RGB, width=self._thin + 1)
        for u in (left, right):
            draw.line([(u, middle - tick), (u, middle + tick)], fill=_TEXT_RGB, width=self._thin)
        draw.text((right + self._pad, middle), label, font=self._small, fill=_TEXT_RGB,
                  anchor="lm")  # fmt: skip


def scene_walls(walls: Sequence[float] | None) -> tuple[float, float, float, float] | None:
    """`walls` as a tuple of four floats (xmin, ymin, xmax, ymax) [m], or None."""
    if walls is None:
        return None
    xmin, ymin, xmax, ymax = (float(v) for v in walls)
    if not (xmin < xmax and ymin < ymax):
        raise ValueError(f"walls: need xmin < xmax and ymin < ymax, got {tuple(walls)}")
    return (xmin, ymin, xmax, ymax)
