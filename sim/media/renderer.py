"""Frames of a PyBullet world rendered offscreen, by the EGL plugin or TinyRenderer.

``auto`` loads the EGL plugin and reads the OpenGL renderer it reports: on a software
rasteriser (Mesa's llvmpipe, softpipe, SwiftShader) TinyRenderer is the faster of the two
(`benchmarks/render.py` measures both), so the plugin is unloaded again and TinyRenderer is
used; on a GPU, or when asked for, EGL.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import re
from typing import Any

import numpy as np

from sim.core.quiet import captured, silenced
from sim.errors import BadInputError, FailureError
from sim.media.camera import Camera

__all__ = [
    "FAR_DEPTH",
    "RENDERERS",
    "FrameRenderer",
    "RendererUnavailableError",
    "is_software_gl",
    "probe_egl",
]

#: Renderer choices: ``auto`` picks the faster one here (see the module's notes).
RENDERERS: tuple[str, ...] = ("auto", "egl", "tiny")
#: Depth-buffer value at or above which a pixel shows nothing but background.
FAR_DEPTH = 1.0 - 1e-6
_OBSTACLE_RGBA = (0.42, 0.45, 0.52, 1.0)
# OpenGL renderer strings of rasterisers that run on the CPU.
_SOFTWARE_GL = re.compile(r"llvmpipe|softpipe|swrast|swiftshader|software|lavapipe", re.I)


class RendererUnavailableError(FailureError):
    """The renderer asked for cannot be used here (the EGL plugin did not load)."""


def is_software_gl(renderer_string: str) -> bool:
    """Whether an OpenGL ``GL_RENDERER`` string names a rasteriser that runs on the CPU.

    Examples
    --------
    >>> is_software_gl("llvmpipe (LLVM 15.0.6, 256 bits)"), is_software_gl("NVIDIA T4/PCIe")
    (True, False)
    """
    return bool(_SOFTWARE_GL.search(renderer_string))


def _gl_renderer(plugin_output: str) -> str:
    found = re.search(r"GL_RENDERER=(.*)", plugin_output)
    return found.group(1).strip() if found else "an unknown OpenGL renderer"


@functools.cache
def probe_egl() -> str | None:
    """The OpenGL renderer string the EGL plugin reports, or None if it does not load.

    The plugin is loaded once into a physics client of its own, thrown away after: a plugin
    cannot be unloaded from a world safely, and a world that has loaded it hides what was
    there before.
    """
    import pybullet

    path = _egl_plugin_path()
    if path is None:
        return None
    with silenced(2):
        client = pybullet.connect(pybullet.DIRECT)
    try:
        with silenced(2), captured(1) as output:
            plugin = pybullet.loadPlugin(path, "_eglRendererPlugin", physicsClientId=client)
    finally:
        with silenced(1, 2):
            pybullet.disconnect(physicsClientId=client)
    return _gl_renderer(output[0]) if plugin >= 0 else None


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
    reason : str
        Why it was chosen, in a few words (the OpenGL renderer for ``auto``).

    Parameters
    ----------
    world : sim.core.world.World
        The world to render.
    renderer : str
        ``egl``, ``tiny`` or ``auto`` (EGL on a GPU, TinyRenderer on software OpenGL or
        when the plugin does not load).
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
            raise BadInputError(
                f"renderer: must be one of {', '.join(RENDERERS)}, got {renderer!r}"
            )
        self._p = pybullet
        self._client = world.client
        self._robot = world.robot.body
        # EGL hides what was made before it, and getVisualShapeData answers nothing after,
        # even once the plugin is unloaded again.
        visuals = {
            body: pybullet.getVisualShapeData(body, physicsClientId=self._client)
            for body in (
                pybullet.getBodyUniqueId(index, physicsClientId=self._client)
                for index in range(pybullet.getNumBodies(physicsClientId=self._client))
            )
        }
        self._plugin = -1
        self.reason = "asked for"
        if renderer in ("auto", "egl"):
            self.reason = self._load_egl(renderer)
        self.name = "egl" if self._plugin >= 0 else "tiny"
        self._copies: list[tuple[int, int]] = []
        # The robot's links and colours, to hide it for a background and show it again.
        self._robot_colours = [(entry[1], entry[7]) for entry in visuals[self._robot]]
        if self.name == "egl":
            world.add_visuals(obstacle_rgba)
            self._copy_robot(visuals[self._robot])
        else:
            self._restyle_for_tiny(visuals, obstacle_rgba)
        self._first = True

    def _load_egl(self, renderer: str) -> str:
        """Load the EGL plugin unless ``auto`` finds only software OpenGL; the reason for the
        choice, in a few words."""
        probe = probe_egl()
        if probe is None:
            if renderer == "egl":
                raise RendererUnavailableError(
                    "renderer egl: PyBullet's EGL renderer plugin (eglRenderer) did not load"
                )
            return "the EGL plugin did not load"
        if renderer == "auto" and is_software_gl(probe):
            return f"EGL has only software OpenGL ({probe}), where TinyRenderer is faster"
        with silenced(1, 2):
            self._plugin = self._p.loadPlugin(
                _egl_plugin_path(), "_eglRendererPlugin", physicsClientId=self._client
            )
        if self._plugin < 0:  # it loaded in the probe: this is not expected
            raise RendererUnavailableError(f"renderer {renderer}: the EGL plugin did not load")
        return f"asked for; OpenGL is {probe}" if renderer == "egl" else f"EGL on {probe}"

    def _restyle_for_tiny(self, visuals, obstacle_rgba) -> None:
        # TinyRenderer draws bodies without visual shapes from their collision shapes, with
        # a fine checker texture: plain colour for the cylinders, and no ground plane.
        p, client = self._p, self._client
        for body, entries in visuals.items():
            if body == self._robot:
                continue
            for entry in entries:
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
        self._sync_copies()
        return self._camera_image(camera)

    def _camera_image(self, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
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

    def robot_box(self, camera: Camera, pad: int = 2) -> tuple[int, int, int, int] | None:
        """The pixels (left, top, right, bottom) of `camera`'s image the robot can cover: its
        bounding box's corners projected, `pad` px around; None when it is out of view."""
        p, client = self._p, self._client
        links = range(-1, p.getNumJoints(self._robot, physicsClientId=client))
        boxes = np.array([p.getAABB(self._robot, link, physicsClientId=client) for link in links])
        low, high = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        corners = np.array(np.meshgrid(*zip(low, high, strict=True))).reshape(3, -1).T
        pixels = camera.project(corners)
        if not np.isfinite(pixels).all():
            return None
        left, top = np.floor(pixels.min(axis=0)).astype(int) - pad
        right, bottom = np.ceil(pixels.max(axis=0)).astype(int) + pad + 1
        left, top = max(left, 0), max(top, 0)
        right, bottom = min(right, camera.width), min(bottom, camera.height)
        if left >= right or top >= bottom:
            return None
        return (int(left), int(top), int(right), int(bottom))

    def render_background(self, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        """As `render_raw`, with the robot left out: the part of a top view that stands
        still, for the robot's window (see `Camera.crop`) to be pasted into."""
        p, client = self._p, self._client
        if self._copies:
            for _, body in self._copies:  # out of view, back at the next render_raw
                p.resetBasePositionAndOrientation(body, (0, 0, -1e3), (0, 0, 0, 1),
                                                  physicsClientId=client)  # fmt: skip
            rgba, depth = self._camera_image(camera)
            return rgba, depth
        for link, rgba in self._robot_colours:
            p.changeVisualShape(self._robot, link, rgbaColor=(*rgba[:3], 0.0),
                                physicsClientId=client)  # fmt: skip
        try:
            return self._camera_image(camera)
        finally:
            for link, rgba in self._robot_colours:
                p.changeVisualShape(self._robot, link, rgbaColor=rgba, physicsClientId=client)

    def render(self, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        """The image (height, width, 3) uint8, a copy of its own, and a mask (height,
        width) of the pixels where nothing was drawn."""
        rgba, depth = self.render_raw(camera)
        return np.ascontiguousarray(rgba[:, :, :3]), depth >= FAR_DEPTH
