"""Offscreen video of a run: a frame pacer picks the simulated times that get a frame, a
renderer draws the world, an overlay draws the path and captions, a writer encodes the file.

PyBullet renders each frame without a display (`sim.media.renderer`). Neither of its
renderers draws debug lines, so the planned path, the driven trace, start, goal, contacts
and the simulated time are projected through the same camera matrices and drawn with Pillow
(`sim.media.overlay`). imageio encodes MP4 through imageio-ffmpeg (its wheel carries
ffmpeg); GIF is written by Pillow, every frame mapped onto one palette made from the first.
The file goes through `sim.core.output.PendingFile`: written whole or not at all.

A top view renders the scene without the robot once, and then at each frame only the
window of pixels the robot can cover (`Camera.crop`), pasted in: everything else stands
still, and the window is a few hundred pixels where the frame is a few hundred thousand.

The ground is not rendered: the renderers leave it as background (EGL does not show bodies
made before its plugin loaded, and TinyRenderer's checkered plane costs most of its frame
time), and a flat ground with a metric grid is painted wherever the depth buffer holds the
far plane.

pybullet, Pillow, imageio and tqdm are imported when first needed, so that importing this
module (as the command line does) stays cheap.
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sim.core.loop import Observation, RunObserver, WheelCommand
from sim.core.observers import Contact
from sim.core.output import PendingFile
from sim.core.quiet import silenced
from sim.errors import BadInputError
from sim.media.camera import (
    Camera,
    fitted_size,
    follow_camera,
    padded_extent,
    scenario_bounds,
    top_camera,
)
from sim.media.overlay import (
    OVERLAY_RGB,
    FrameLayout,
    FrameState,
    Overlay,
    Scene,
    SensingView,
    bands,
    frame_layout,
    grid_step,
    ground_image,
    side_panel_width,
)
from sim.media.renderer import FAR_DEPTH, RENDERERS, FrameRenderer

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = [
    "CAMERAS",
    "DEFAULT_FPS",
    "DEFAULT_LONG_SIDE",
    "FOLLOW_SIZE",
    "FORMATS",
    "FramePacer",
    "VideoError",
    "VideoInfo",
    "VideoRecorder",
    "VideoWriter",
    "check_video_options",
    "default_fps",
    "frame_size",
    "gif_palette",
    "navigation_recorder",
    "overview_camera",
    "parse_size",
    "record",
    "top_layout",
]

#: Camera choices: ``top`` frames the whole scenario from above, ``follow`` tracks the robot.
CAMERAS: tuple[str, ...] = ("top", "follow")
#: File formats, by extension.
FORMATS: tuple[str, ...] = (".mp4", ".gif")
#: Default frame rate [frames/s] by format: GIF delays are whole centiseconds, and 20 fps
#: (5 cs a frame) keeps them exact and the file a third the size of 30 fps.
DEFAULT_FPS: dict[str, float] = {".mp4": 30.0, ".gif": 20.0}
#: Without a size, the field's longer side gets this many pixels, the other side fitted.
DEFAULT_LONG_SIDE = 640
#: The ``follow`` camera's default frame size [px].
FOLLOW_SIZE: tuple[int, int] = (640, 480)

# Frame sizes [px] accepted. Bigger frames are allowed by the codecs but take minutes.
_MIN_SIDE = 16
_MAX_SIDE = 4096
_MAX_FPS = 120.0
# Browsers play GIF frame delays under 20 ms as 100 ms.
_MAX_GIF_FPS = 50.0
# Colours of a GIF's one palette (the 256th is left for the transparency of unchanged pixels).
_GIF_COLOURS = 255
# libx264 quality on imageio's 0..10 scale; thin coloured lines need more than the default 5.
_MP4_QUALITY = 8
_FOLLOW_GRID_REACH = 12.0
# Times within this of a frame time [s x frames/s] count as reaching it.
_SLACK = 1e-9


class VideoError(BadInputError):
    """An invalid video option (size, frame rate, camera, renderer or file name)."""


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


def default_fps(path: str | os.PathLike[str]) -> float:
    """The frame rate [frames/s] a video at `path` gets by default (see `DEFAULT_FPS`)."""
    return DEFAULT_FPS[_video_format(path)]


def check_video_options(
    path: str | os.PathLike[str],
    size: tuple[int, int] | None = None,
    fps: float | None = None,
    camera: str = "top",
    renderer: str = "auto",
) -> None:
    """Refuse options the encoder or the renderer cannot honour, before any work.

    Parameters
    ----------
    path : path-like
        Output file; its extension (``.mp4`` or ``.gif``) picks the format.
    size : tuple of int, optional
        Frame width and height [px]; MP4 (H.264, 4:2:0 chroma) needs both even. None: fitted
        to the field (see `frame_size`).
    fps : float, optional
        Frame rate [frames/s]; GIF allows at most 50. None: `default_fps`.
    camera : str
        One of `CAMERAS`.
    renderer : str
        One of `sim.media.renderer.RENDERERS`.

    Raises
    ------
    VideoError
        Naming the option and what is wrong.
    """
    suffix = _video_format(path)
    if size is not None:
        try:
            width, height = (int(v) for v in size)
        except (TypeError, ValueError) as err:
            raise VideoError(f"size: expected (width, height), got {size!r}") from err
        for name, value in (("width", width), ("height", height)):
            if not _MIN_SIDE <= value <= _MAX_SIDE:
                raise VideoError(f"size: {name} must be {_MIN_SIDE} to {_MAX_SIDE} px, got {value}")
        if suffix == ".mp4" and (width % 2 or height % 2):
            raise VideoError(
                f"size: MP4 (H.264) needs an even width and height, got {width}x{height}"
            )
    fps = DEFAULT_FPS[suffix] if fps is None else float(fps)
    limit = _MAX_GIF_FPS if suffix == ".gif" else _MAX_FPS
    if not (math.isfinite(fps) and 0 < fps <= limit):
        raise VideoError(f"fps: must be > 0 and <= {limit:g} for {suffix[1:].upper()}, got {fps}")
    if camera not in CAMERAS:
        raise VideoError(f"camera: must be one of {', '.join(CAMERAS)}, got {camera!r}")
    if renderer not in RENDERERS:
        raise VideoError(f"renderer: must be one of {', '.join(RENDERERS)}, got {renderer!r}")


# --- framing ------------------------------------------------------------------------------------


def frame_size(
    scenario: Scenario, trajectory, robot_radius: float, walls: Sequence[float] | None = None
) -> tuple[int, int]:
    """The default frame size (width, height) [px] of a ``top`` video of `scenario`.

    The field's longer side gets `DEFAULT_LONG_SIDE` px and the other side what the field's
    aspect gives it, plus the caption and legend bands, or for a field taller than wide the
    side panel beside it (`sim.media.overlay.frame_layout`): the field fills the frame, and
    the text of the legend and scale bar stays 12 px or more.
    """
    bounds = scenario_bounds(scenario, trajectory, robot_radius, walls)
    width, height = padded_extent(bounds)
    if height > width:
        side = side_panel_width(DEFAULT_LONG_SIDE)
        return fitted_size(bounds, DEFAULT_LONG_SIDE, 0, _MIN_SIDE, side=side)
    header, footer = bands(DEFAULT_LONG_SIDE, DEFAULT_LONG_SIDE)
    return fitted_size(bounds, DEFAULT_LONG_SIDE, header + footer, _MIN_SIDE)


def top_layout(
    scenario: Scenario,
    trajectory,
    robot_radius: float,
    width: int,
    height: int,
    walls: Sequence[float] | None = None,
) -> FrameLayout:
    """The layout of a ``top`` frame of `scenario` (`sim.media.overlay.frame_layout`)."""
    bounds = scenario_bounds(scenario, trajectory, robot_radius, walls)
    return frame_layout(width, height, padded_extent(bounds))


def overview_camera(
    scenario: Scenario,
    trajectory,
    robot_radius: float,
    width: int,
    height: int,
    walls: Sequence[float] | None = None,
) -> Camera:
    """The ``top`` camera of a video of `scenario`: the field framed between the bands.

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
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]; the view is then framed to them.
    """
    tallest = max((o.height for o in scenario.obstacles), default=0.0)
    layout = top_layout(scenario, trajectory, robot_radius, width, height, walls)
    return top_camera(
        scenario_bounds(scenario, trajectory, robot_radius, walls), width, height,
        top=max(tallest, 0.3) + 0.5, header=layout.header, footer=layout.footer,
        side=layout.side,
    )  # fmt: skip


# --- the parts --------------------------------------------------------------------------------


class FramePacer:
    """Which simulated times get a frame: frame k shows time k / `fps`.

    `take` is asked at every control step and says how many frame times the step reached;
    a step longer than the frame interval fills several.

    Examples
    --------
    >>> pacer = FramePacer(10.0)
    >>> [pacer.take(t) for t in (0.0, 0.05, 0.1, 0.35)]
    [1, 0, 1, 2]
    >>> pacer.due
    4
    """

    def __init__(self, fps: float) -> None:
        self.fps = float(fps)
        self.due = 0  # frame times reached so far

    def frames_until(self, t: float) -> int:
        """Frames whose time is at or before `t` [s]."""
        return math.floor(t * self.fps + _SLACK) + 1

    def take(self, t: float) -> int:
        """How many new frame times simulated time `t` [s] has reached; marks them taken."""
        reached = self.frames_until(t) - self.due
        if reached <= 0:
            return 0
        self.due += reached
        return reached


class VideoWriter:
    """Encodes frames to `path` (MP4 or GIF) through a `PendingFile`.

    `commit` writes the file whole; `discard` leaves `path` as it was. A GIF's palette is
    made once: every colour of `colours` (the overlay's, `sim.media.overlay.OVERLAY_RGB`,
    whose translucent trace appears on no first frame), then the first frame's rendered
    colours by median cut in the entries left. Each frame is mapped onto it without
    dithering, and every pixel of one of `colours` onto its own entry: flat colours compress
    well, and the overlay's keep their exact values.

    Raises
    ------
    OutputError
        If the temporary file cannot be made or the target replaced.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        fps: float,
        colours: Sequence[tuple[int, int, int]] = OVERLAY_RGB,
    ) -> None:
        self.format = _video_format(path)
        self._colours = tuple(tuple(int(v) for v in c) for c in colours)[:_GIF_COLOURS]
        self._palette = None
        self._exact: tuple[np.ndarray, np.ndarray] = (np.zeros(0, np.int64), np.zeros(0, np.uint8))
        self.fps = float(fps)
        self.frames = 0
        self._pending = PendingFile(path, suffix=self.format)
        self._gif: list = []
        self._mp4 = None
        if self.format == ".mp4":
            import imageio.v2 as imageio_v2

            # macro_block_size=2: keep the size asked for (even sides are all H.264 needs)
            # rather than imageio's default of resizing to multiples of 16.
            self._mp4 = imageio_v2.get_writer(
                self._pending.temporary, format="FFMPEG", mode="I", fps=self.fps,
                codec="libx264", pixelformat="yuv420p", quality=_MP4_QUALITY,
                macro_block_size=2, output_params=["-preset", "veryfast"],
                ffmpeg_log_level="error",
            )  # fmt: skip

    @property
    def path(self) -> str:
        return self._pending.path

    def append(self, image: np.ndarray) -> None:
        """Add one frame (height, width, 3) uint8."""
        if self._mp4 is not None:
            self._mp4.append_data(image)
        else:
            from PIL import Image

            frame = Image.fromarray(image, "RGB")
            if self._palette is None:
                self._palette = gif_palette(frame, self._colours)
                self._exact = _exact_lookup(self._palette, self._colours)
            mapped = frame.quantize(palette=self._palette, dither=Image.Dither.NONE)
            self._gif.append(_with_exact_colours(mapped, image, self._exact))
        self.frames += 1

    def _gif_delays(self) -> list[int]:
        # Whole centiseconds: round the cumulative time, so that 30 fps alternates 30 and
        # 40 ms and the video keeps the run's pace.
        times = [round(100 * k / self.fps) for k in range(self.frames + 1)]
        return [10 * max(b - a, 1) for a, b in itertools.pairwise(times)]

    def commit(self) -> None:
        """Finish the file and move it onto `path`."""
        try:
            if self._mp4 is not None:
                writer, self._mp4 = self._mp4, None
                writer.close()
            elif self._gif:
                first, *rest = self._gif
                # The palette given: one global colour table, none per frame. optimize: each
                # frame stores only what changed, the rest transparent (a fifth of the size).
                first.save(
                    self._pending.temporary, format="GIF", save_all=True, append_images=rest,
                    duration=self._gif_delays(), loop=0, optimize=True,
                    palette=bytes(first.getpalette()),
                )  # fmt: skip
                self._gif = []
        except BaseException:
            self.discard()
            raise
        self._pending.commit()

    def discard(self) -> None:
        """Stop and remove the temporary file; `path` stays as it was. Idempotent."""
        writer, self._mp4 = self._mp4, None
        if writer is not None:
            with contextlib.suppress(Exception):
                writer.close()
        self._gif = []
        self._pending.discard()


def _packed(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb, dtype=np.int64)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


def _exact_lookup(palette, colours) -> tuple[np.ndarray, np.ndarray]:
    """The packed RGB of each of `colours`, sorted, and its index in `palette`."""
    flat = np.array(palette.getpalette()[: 3 * _GIF_COLOURS]).reshape(-1, 3)
    index = {int(p): k for k, p in reversed(list(enumerate(_packed(flat))))}
    keys = np.array(sorted({int(p) for p in _packed(np.array(colours)).ravel()}), dtype=np.int64)
    return keys, np.array([index[int(k)] for k in keys], dtype=np.uint8)


def _with_exact_colours(mapped, image: np.ndarray, exact: tuple[np.ndarray, np.ndarray]):
    """`mapped` (mode ``P``) with every pixel of `image` that has one of the palette's exact
    colours set to that entry: Pillow maps colours through a cache of 6 bits per channel,
    which can take a near entry for an exact one (the ground's 238 for 235)."""
    from PIL import Image

    keys, indices = exact
    packed = _packed(image)
    hit = np.isin(packed, keys)
    if not hit.any():
        return mapped
    pixels = np.array(mapped, dtype=np.uint8)
    pixels[hit] = indices[np.searchsorted(keys, packed[hit])]
    fixed = Image.fromarray(pixels, "P")
    fixed.putpalette(mapped.getpalette())
    return fixed


def gif_palette(frame, colours: Sequence[tuple[int, int, int]]):
    """A palette image (PIL mode ``P``) of `_GIF_COLOURS` entries: `colours` first, then the
    median cut of `frame` (a PIL RGB image) in the rest, without repeating a colour."""
    from PIL import Image

    chosen = list(dict.fromkeys(tuple(c) for c in colours))
    cut = frame.quantize(_GIF_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    flat = cut.getpalette() or []
    used = {index for _, index in cut.getcolors(_GIF_COLOURS) or ()}
    # The frame's most common colours first, so that what is cut for room is the rarest.
    ranked = sorted(cut.getcolors(_GIF_COLOURS) or (), reverse=True)
    for _, index in ranked:
        if index in used:
            colour = tuple(flat[3 * index : 3 * index + 3])
            if colour not in chosen:
                chosen.append(colour)
    chosen = chosen[:_GIF_COLOURS]
    palette = Image.new("P", (1, 1))
    padded = chosen + [chosen[-1]] * (256 - len(chosen))
    palette.putpalette([v for colour in padded for v in colour])
    return palette


@dataclass(frozen=True, slots=True)
class VideoInfo:
    """What was written: the file, its frames and the renderer that drew them.

    Attributes
    ----------
    path : str
        The video file.
    frames : int
        Frames written.
    size : tuple of int
        Frame width and height [px].
    fps : float
        Frame rate [frames/s].
    renderer : str
        ``egl`` or ``tiny``.
    reason : str
        Why that renderer, in a few words.
    """

    path: str
    frames: int
    size: tuple[int, int]
    fps: float
    renderer: str
    reason: str


def _ground_under(raw, ground):
    """The rendered image `raw` (rgba, depth) with the PIL image `ground` wherever the depth
    is the far plane."""
    from PIL import Image

    rgba, depth = raw
    mask = Image.fromarray((depth >= FAR_DEPTH).view(np.uint8) * np.uint8(255), "L")
    return Image.composite(ground, Image.fromarray(rgba, "RGBA").convert("RGB"), mask)


@dataclass(slots=True)
class _Frame:
    """A rendered frame waiting for its overlay."""

    image: object  # PIL.Image.Image, RGB
    camera: Camera
    state: FrameState
    copies: int


# --- the recorder ------------------------------------------------------------------------------


class VideoRecorder(RunObserver):
    """A run observer: frames at the video rate, drawn and encoded.

    Pass it in ``observers=`` to `sim.core.runner.run`, which calls `finish` with the
    result (or `abort` on failure); `info` then says what was written. A frame is composed
    one step late, so that the final one can show the run's outcome.

    Parameters
    ----------
    path : path-like
        Output file, ``.mp4`` or ``.gif``.
    scenario : sim.core.scenario.Scenario
        The scenario being run.
    trajectory : planner.Trajectory
        The planned path, drawn in every frame.
    robot_radius : float
        Robot footprint radius [m], for framing and the robot marker.
    size : tuple of int, optional
        Frame width and height [px]; default `frame_size` for ``top``, 640x480 for ``follow``.
    fps : float, optional
        Frame rate [frames/s] of simulated time; default `default_fps`.
    camera : str
        ``top`` (the whole field from above) or ``follow`` (tracks the robot).
    renderer : str
        ``auto``, ``egl`` or ``tiny`` (see `sim.media.renderer.FrameRenderer`).
    progress : bool or None
        Progress bar on stderr; None shows it when stderr is a terminal.
    max_time : float, optional
        The run's time limit [s]: the progress bar's full length.
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m], drawn and framed to; None for none.
    navigator : object, optional
        A navigator that senses (`sim.core.replan.ReplanNavigator`,
        `sim.core.dwa.DWANavigator`, or any with the same attributes): each frame then shows
        the lidar's latest points, the map it has built so far (``mapped_disks`` or
        ``mapped_points``) and the path it follows (``trajectory`` or ``global_plan``),
        and `trajectory` only frames the view.

    Raises
    ------
    VideoError
        If an option is invalid.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        scenario: Scenario,
        trajectory,
        robot_radius: float,
        *,
        size: tuple[int, int] | None = None,
        fps: float | None = None,
        camera: str = "top",
        renderer: str = "auto",
        progress: bool | None = None,
        max_time: float | None = None,
        walls: Sequence[float] | None = None,
        navigator=None,
    ) -> None:
        check_video_options(path, size, fps, camera, renderer)
        self.navigator = navigator
        self.path = os.fspath(path)
        self.fps = default_fps(path) if fps is None else float(fps)
        if size is None:
            size = FOLLOW_SIZE if camera == "follow" else frame_size(
                scenario, trajectory, robot_radius, walls
            )  # fmt: skip
        self.width, self.height = (int(v) for v in size)
        self.camera_kind = camera
        self._renderer_choice = renderer
        self._walls = None if walls is None else tuple(float(v) for v in walls)
        # Every 2 cm (arcs of 0.3 m then deviate by 0.2 mm); at most 2000 points.
        path_points = trajectory.sample(max(trajectory.length / 2000, 0.02))[:, :2]
        if navigator is not None:
            path_points = np.zeros((0, 2))  # the navigator's own paths are drawn as they come
        scene = Scene(
            name=scenario.name, path=np.asarray(path_points, dtype=float),
            start=tuple(scenario.robot.start), goal=tuple(scenario.goal.position),
            robot_radius=float(robot_radius), obstacles=tuple(scenario.obstacles),
            walls=self._walls, sensing=navigator is not None,
        )  # fmt: skip
        layout = None
        if camera == "top":
            layout = top_layout(scenario, trajectory, robot_radius, self.width, self.height,
                                self._walls)  # fmt: skip
        self.overlay = Overlay(scene, self.width, self.height, self.fps, layout)
        self.top = overview_camera(
            scenario, trajectory, robot_radius, self.width, self.height, self._walls
        )
        self._ground_center, self._ground_reach = self._top_ground_extent(
            scenario_bounds(scenario, trajectory, robot_radius, self._walls)
        )
        self._top_ground = None
        self._top_background = None
        self.pacer = FramePacer(self.fps)
        self._renderer: FrameRenderer | None = None
        self._writer: VideoWriter | None = None
        self._trace: list[tuple[float, float]] = []
        self._contacts: list = []
        self._pending: _Frame | None = None
        self._last: _Frame | None = None
        self._finished = False
        self.info: VideoInfo | None = None
        self._max_time = max_time
        self._timestep = 0.0
        self._progress = progress
        self._bar = None

    @staticmethod
    def _top_ground_extent(bounds) -> tuple[tuple[float, float], float]:
        center = (0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3]))
        return center, 2.0 * max(bounds[2] - bounds[0], bounds[3] - bounds[1], 1.0)

    @property
    def renderer(self) -> str | None:
        """``egl`` or ``tiny`` once the first frame is rendered, else None."""
        return self._renderer.name if self._renderer is not None else None

    @property
    def frames(self) -> int:
        """Frames handed to the encoder so far."""
        return self._writer.frames if self._writer is not None else 0

    def camera_for(self, x: float, y: float) -> Camera:
        """The camera of a frame with the robot at (`x`, `y`) [m]."""
        if self.camera_kind == "top":
            return self.top
        return follow_camera(x, y, self.width, self.height)

    # --- the observer ---------------------------------------------------------------------

    def before_step(self, world, observation: Observation, command: WheelCommand) -> None:
        """Render a frame if the observation's time has reached the next frame time."""
        if self._finished:
            return
        if self._renderer is None:
            self._start(world)
        t = observation.time
        copies = self.pacer.take(t)
        if copies == 0:
            return
        state = observation.state
        self._trace.append((state.x, state.y))
        # Seen at frame times only: what the run records at every step comes with the result.
        for contact in world.obstacle_contacts():
            self._contacts.append(Contact(t, contact.obstacle, tuple(contact.point)))
        camera = self.camera_for(state.x, state.y)
        if camera is self.top:
            image = self._top_frame()
        else:
            raw = self._renderer.render_raw(camera)
            image = _ground_under(raw, self._ground_for(camera, (state.x, state.y)))
        frame_state = FrameState(
            time=t, pose=(state.x, state.y, state.heading), trace=np.array(self._trace),
            contacts=tuple(self._contacts), number=self.pacer.due - copies,
            sensing=None if self.navigator is None else _sensing_view(self.navigator, observation),
        )  # fmt: skip
        self._flush_pending()
        self._pending = _Frame(image, camera, frame_state, copies)
        self._advance(t)

    def _start(self, world) -> None:
        self._timestep = world.timestep
        self._renderer = FrameRenderer(world, self._renderer_choice)
        self._writer = VideoWriter(self.path, self.fps)
        from tqdm import tqdm

        limit = self._max_time
        shape = {} if limit is None else {
            "total": round(limit, 2),
            "bar_format": "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s [{elapsed}]",
        }  # fmt: skip
        self._bar = tqdm(
            desc=f"video {Path(self.path).name}, simulated time", unit="s", file=sys.stderr,
            disable=None if self._progress is None else not self._progress, leave=False,
            **shape,
        )  # fmt: skip

    def _advance(self, t: float) -> None:
        if self._bar is not None:
            self._bar.update(round(t - self._bar.n, 6))

    def _top_frame(self):
        """A top view: the still background rendered once, and each frame only the window
        around the robot rendered anew and pasted in (the rest of the scene stands still)."""
        ground = self._ground_for(self.top, None)
        if self._top_background is None:
            raw = self._renderer.render_background(self.top)
            self._top_background = _ground_under(raw, ground)
        image = self._top_background.copy()
        box = self._renderer.robot_box(self.top)
        if box is not None:
            raw = self._renderer.render_raw(self.top.crop(box))
            image.paste(_ground_under(raw, ground.crop(box)), box[:2])
        return image

    def _ground_for(self, camera: Camera, at: tuple[float, float]):
        if camera is self.top:
            if self._top_ground is None:
                step = grid_step(camera.pixels_per_metre(self._ground_center))
                self._top_ground = ground_image(
                    camera, self._ground_center, self._ground_reach, step
                )
            return self._top_ground
        step = grid_step(camera.pixels_per_metre(at), 60.0)
        return ground_image(camera, at, _FOLLOW_GRID_REACH, step)

    def _flush_pending(self) -> None:
        frame = self._pending
        if frame is None:
            return
        self._pending = None
        self._last = frame
        # Each copy is drawn anew: its frame number differs, and Pillow would merge
        # identical GIF frames into one longer frame.
        for k in range(frame.copies):
            state = dataclasses.replace(frame.state, number=frame.state.number + k)
            self._writer.append(self.overlay.draw(frame.image.copy(), frame.camera, state))

    # --- the end -------------------------------------------------------------------------------

    def finish(self, result) -> None:
        """Write the last frames, and the file whole; `info` says what was written.

        The final frames show the run's outcome (with the arrival time if the robot arrived)
        and every contact of `result`, stamped with the time the run ended, and follow to
        that time: the video has
        ``floor(end * fps) + 1`` frames.

        Parameters
        ----------
        result : sim.core.runner.RunResult
            The run's result.

        Nothing is written if nothing was simulated; `info` is then None.
        """
        if self._finished:
            raise RuntimeError("finish() was already called")
        if self._renderer is None or self._pending is None:
            self.abort()
            return
        try:
            end = result.steps * self._timestep
            extra = self.pacer.take(end)
            if extra > 0:
                self._flush_pending()
                self._pending = dataclasses.replace(self._last, copies=extra)
            frame = self._pending
            self._pending = dataclasses.replace(
                frame, state=dataclasses.replace(
                    frame.state, time=end, status=str(result.status),
                    status_time=end if result.arrival_time is None else result.arrival_time,
                    contacts=tuple(self._contacts) + tuple(result.contacts),
                    number=self.pacer.due - frame.copies,
                ),
            )  # fmt: skip
            self._flush_pending()
            self._writer.commit()
        except BaseException:
            self.abort()
            raise
        self._finished = True
        self._close_bar()
        self.info = VideoInfo(
            self.path, self._writer.frames, (self.width, self.height), self.fps,
            self._renderer.name, self._renderer.reason,
        )  # fmt: skip

    def _close_bar(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def abort(self) -> None:
        """Stop, and remove the temporary file; `path` is left as it was. Idempotent, and
        nothing after a `finish` that wrote the file."""
        if self.info is not None:
            return
        self._finished = True
        self._pending = None
        if self._writer is not None:
            self._writer.discard()
        self._close_bar()


def _sensing_view(navigator, observation: Observation) -> SensingView:
    """What `navigator` knows at `observation`, for the overlay."""
    from sim.core.sensors import LIDAR

    empty = np.zeros((0, 2))
    reading = observation.readings.get(LIDAR)
    scan = reading.value.points() if reading is not None else empty
    disks = getattr(navigator, "mapped_disks", None)
    marks = getattr(navigator, "mapped_points", None)
    path = empty
    trajectory = getattr(navigator, "trajectory", None)
    if trajectory is not None:
        path = trajectory.sample(0.05)[:, :2]
    elif getattr(navigator, "global_plan", None) is not None:
        path = np.asarray(navigator.global_plan)
    return SensingView(
        scan=scan, disks=np.zeros((0, 3)) if disks is None else np.asarray(disks),
        marks=empty if marks is None else np.asarray(marks), path=path,
    )  # fmt: skip


def navigation_recorder(
    scenario: Scenario,
    path: str | os.PathLike[str],
    navigator,
    *,
    size: tuple[int, int] | None = None,
    fps: float | None = None,
    camera: str = "top",
    renderer: str = "auto",
    progress: bool | None = None,
    max_time: float | None = None,
) -> VideoRecorder:
    """A `VideoRecorder` of a run driven by `navigator`, which plans for itself: the view is
    framed on the world, start and goal, and each frame shows what the navigator senses,
    maps and plans (see `VideoRecorder`). Pass it to `sim.core.runner.navigate`."""
    from planner import Line, Trajectory

    straight = Trajectory([Line(tuple(scenario.robot.start), tuple(scenario.goal.position))])
    return VideoRecorder(
        path, scenario, straight, scenario.robot_radius(), size=size, fps=fps, camera=camera,
        renderer=renderer, progress=progress, walls=scenario.field.bounds, navigator=navigator,
        max_time=float(scenario.sim.max_time if max_time is None else max_time),
    )  # fmt: skip


def record(
    scenario: Scenario,
    path: str | os.PathLike[str],
    method: str | None = None,
    *,
    plan=None,
    size: tuple[int, int] | None = None,
    fps: float | None = None,
    camera: str = "top",
    renderer: str = "auto",
    progress: bool | None = None,
    max_time: float | None = None,
    gains=None,
    stop_on_contact: bool = True,
    check: bool = True,
    walls: Sequence[float] | None = None,
    observers: Sequence[RunObserver] = (),
):
    """Run `scenario` as `sim.core.runner.run` does, with a `VideoRecorder` watching the
    run, and write the video to `path`.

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
    size : tuple of int, optional
        Frame width and height [px]; MP4 needs both even. Default: `frame_size`, the frame
        fitted to the field (640x480 for the ``follow`` camera).
    fps : float, optional
        Frame rate [frames/s] in simulated time; default 30 for MP4, 20 for GIF.
    camera : str
        ``top`` (default): the whole field from above; ``follow``: tracks the robot.
    renderer : str
        ``auto`` (default): the faster of the two here (see `sim.media.renderer`);
        ``egl`` or ``tiny`` to insist.
    progress : bool or None
        Progress bar on stderr; None (default) shows it when stderr is a terminal.
    max_time, gains, stop_on_contact, check
        As for `sim.core.runner.run`.
    walls : sequence of float, optional
        The field's walls (xmin, ymin, xmax, ymax) [m]: drawn, and the view framed to them.
    observers : sequence of sim.core.loop.RunObserver
        Other watchers of the same run (such as a `sim.core.observers.TraceRecorder`),
        called after the video's.

    Returns
    -------
    tuple of (sim.core.runner.RunResult, VideoInfo or None)
        The run's result (with ``plan_time_s`` when this call planned) and what was
        written. If no path was found nothing is simulated and no file written: None.

    Raises
    ------
    VideoError
        If a video option is invalid (checked before any work).
    RendererUnavailableError
        If ``renderer="egl"`` and the plugin does not load.
    OutputError
        If the video cannot be written; `path` is then left as it was.

    Examples
    --------
    >>> from sim.core.scenario import load_scenario
    >>> scenario = load_scenario("scenarios/paper/shortest_path.toml")  # doctest: +SKIP
    >>> result, video = record(scenario, "run.mp4")  # doctest: +SKIP
    >>> video.renderer, video.reason  # doctest: +SKIP
    ('tiny', 'EGL has only software OpenGL (llvmpipe ...), where TinyRenderer is faster')
    """
    from sim.core.runner import run

    check_video_options(path, size, fps, camera, renderer)
    planned_here = plan is None
    if plan is None:
        plan = scenario.plan(method)
    options = {
        "max_time": max_time, "gains": gains, "stop_on_contact": stop_on_contact, "check": check,
    }  # fmt: skip
    recorders = []
    if plan.found and plan.trajectory is not None:
        recorders.append(VideoRecorder(
            path, scenario, plan.trajectory, scenario.robot_radius(), size=size, fps=fps,
            camera=camera, renderer=renderer, progress=progress, walls=walls,
            max_time=float(scenario.sim.max_time if max_time is None else max_time),
        ))  # fmt: skip
    with silenced(1):
        result = run(scenario, plan=plan, observers=[*recorders, *observers], **options)
    if planned_here:
        result = dataclasses.replace(result, plan_time_s=plan.plan_time)
    return result, (recorders[0].info if recorders else None)
