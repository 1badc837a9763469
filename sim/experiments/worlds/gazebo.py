"""Gazebo SDF worlds read as this testbed's obstacles: every static cylinder, standing upright,
at the pose the world gives it (its ``<state>`` block over the model's own ``<pose>``).
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.core.output import atomic_write_text, check_output
from sim.core.resources import (
    DEFAULT_MAX_SDF_MB,
    FileTooLargeError,
    megabytes,
    parse_xml,
    read_bounded,
)
from sim.core.scenario import parse_scenario, scenario_toml
from sim.core.scenario.write import SCENARIO_FILE
from sim.core.text import printable
from sim.errors import BadInputError, InputFileError, LimitError, OutputError
from sim.experiments.worlds.barn import BarnProtocol

__all__ = [
    "Cylinder",
    "SdfError",
    "SdfWorld",
    "expand_world_files",
    "import_worlds",
    "read_sdf",
    "world_scenario_data",
]

#: File name endings of the SDF worlds a folder is searched for.
SDF_SUFFIXES = (".world", ".sdf")

# Models a world includes by URI that are scenery, not obstacles.
_SCENERY = ("model://ground_plane", "model://sun")

# Roll or pitch [rad] beyond which a cylinder no longer stands upright.
_TILT_TOLERANCE = 1e-6


class SdfError(InputFileError):
    """An SDF world that cannot be imported; names the file and the model (see
    `InputFileError`)."""


@dataclass(frozen=True, slots=True)
class Cylinder:
    """An upright cylinder of the world: its model's `name`, axis `center` (x, y) [m],
    `radius` [m] and `height` [m]."""

    name: str
    center: tuple[float, float]
    radius: float
    height: float


@dataclass(frozen=True, slots=True)
class SdfWorld:
    """The obstacles of one SDF file: `path` as given, and its `cylinders` in file order."""

    path: Path
    cylinders: tuple[Cylinder, ...]

    def obstacles(self) -> list[dict[str, object]]:
        """The cylinders as a scenario's ``[[obstacles]]`` tables."""
        return [
            {"center": list(c.center), "radius": c.radius, "height": c.height}
            for c in self.cylinders
        ]


@dataclass(frozen=True, slots=True)
class _Pose:
    """x, y, z [m] and roll, pitch, yaw [rad], as SDF writes a ``<pose>``."""

    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float

    def then(self, child: _Pose) -> _Pose:
        """`child`, given in this pose's frame, in the parent's frame (upright poses)."""
        cos, sin = math.cos(self.yaw), math.sin(self.yaw)
        return _Pose(
            self.x + cos * child.x - sin * child.y,
            self.y + sin * child.x + cos * child.y,
            self.z + child.z,
            self.roll + child.roll,
            self.pitch + child.pitch,
            self.yaw + child.yaw,
        )


_IDENTITY = _Pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class _Refused(Exception):
    def __init__(self, field: str | None, reason: str) -> None:
        super().__init__(field, reason)
        self.field = field
        self.reason = reason


def _numbers(element: ElementTree.Element, where: str, count: int) -> list[float]:
    words = (element.text or "").split()
    try:
        values = [float(word) for word in words]
    except ValueError:
        raise _Refused(where, f"<{element.tag}> must hold numbers, got {element.text!r}") from None
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise _Refused(
            where, f"<{element.tag}> must hold {count} finite numbers, got {element.text!r}"
        )
    return values


def _pose(parent: ElementTree.Element, where: str) -> _Pose:
    element = parent.find("pose")
    if element is None:
        return _IDENTITY
    if element.get("relative_to") or element.get("frame"):
        raise _Refused(where, "a <pose> relative to another frame is not supported")
    return _Pose(*_numbers(element, where, 6))


def _positive(parent: ElementTree.Element, tag: str, where: str, shape: str) -> float:
    element = parent.find(tag)
    if element is None:
        raise _Refused(where, f"{shape} has no <{tag}>")
    (value,) = _numbers(element, where, 1)
    if value <= 0:
        raise _Refused(where, f"{shape} <{tag}> must be > 0, got {value:g}")
    return value


def _box_cover(pose: _Pose, size: list[float]) -> list[tuple[tuple[float, float], float]]:
    """Disks that cover a box's footprint: a row of near-square cells along its long side,
    each covered by its circumscribed circle."""
    long_side, short_side = max(size[0], size[1]), min(size[0], size[1])
    cells = math.ceil(long_side / short_side - 1e-9)
    length = long_side / cells
    radius = math.hypot(0.5 * length, 0.5 * short_side)
    offsets = (np.arange(cells) + 0.5) * length - 0.5 * long_side
    along_x = size[0] >= size[1]
    disks = []
    for offset in offsets:
        local = _Pose(offset if along_x else 0.0, 0.0 if along_x else offset, 0, 0, 0, 0)
        center = pose.then(local)
        disks.append(((center.x, center.y), radius))
    return disks


def _upright(pose: _Pose) -> bool:
    return abs(pose.roll) <= _TILT_TOLERANCE and abs(pose.pitch) <= _TILT_TOLERANCE


def _collision_disks(
    model: str, collision: ElementTree.Element, pose: _Pose, cover: bool
) -> list[tuple[tuple[float, float], float, float]]:
    """(centre, radius, height) of the disks one collision element stands for."""
    where = f"model {model!r}"
    geometry = collision.find("geometry")
    shapes = [] if geometry is None else list(geometry)
    if len(shapes) != 1:
        raise _Refused(where, "a <collision> must hold one <geometry> shape")
    shape = shapes[0]
    if shape.tag == "plane":
        return []
    upright = _upright(pose)
    if shape.tag == "cylinder":
        radius = _positive(shape, "radius", where, "cylinder")
        height = _positive(shape, "length", where, "cylinder")
        if not upright:
            raise _Refused(where, "a tilted cylinder is not an upright obstacle")
        return [((pose.x, pose.y), radius, height)]
    if cover and shape.tag == "sphere":
        radius = _positive(shape, "radius", where, "sphere")
        return [((pose.x, pose.y), radius, pose.z + radius)] if pose.z + radius > 0 else []
    if cover and shape.tag == "box":
        size_element = shape.find("size")
        if size_element is None:
            raise _Refused(where, "box has no <size>")
        size = _numbers(size_element, where, 3)
        if min(size) <= 0:
            raise _Refused(where, f"box <size> must be > 0, got {size_element.text!r}")
        if not upright:
            raise _Refused(where, "a tilted box cannot be covered by upright cylinders")
        return [(center, radius, size[2]) for center, radius in _box_cover(pose, size)]
    covered = " (--cover-shapes covers boxes and spheres by disks)" if not cover else ""
    raise _Refused(where, f"a <{shape.tag}> is not a cylinder{covered}")


def _moving(world: ElementTree.Element) -> str | None:
    """Why `world` has moving obstacles (DynaBARN), or None if every model is static."""
    actor = world.find("actor")
    if actor is not None:
        return f"actor {actor.get('name')!r}"
    for model in world.iter("model"):
        plugin = model.find("plugin")
        if plugin is not None:
            return f"model {model.get('name')!r} is driven by plugin {plugin.get('filename')!r}"
        static = model.find("static")
        if static is not None and (static.text or "").strip() not in ("1", "true"):
            return f"model {model.get('name')!r} is not static"
    return None


# The start tags that make a world move, and their attributes. A match of `_TAG` stops at
# the next "<" or ">", so that one pass over the text reads each character once.
_TAG = re.compile(r"<(actor|model|plugin)\b([^<>]*)")
_ATTRIBUTE = re.compile(r"""\b(name|filename)\s*=\s*(?:"([^"]*)"|'([^']*)')""")


def _moving_in_text(text: str) -> str | None:
    """`_moving` for a file that is not well-formed XML, read from its text in one pass: an
    actor anywhere, or else the first plugin after a model's start tag."""
    model: str | None = None
    plugin: str | None = None
    for tag in _TAG.finditer(text):
        attributes = {a[1]: a[2] if a[2] is not None else a[3] for a in _ATTRIBUTE.finditer(tag[2])}
        if tag[1] == "actor":
            return f"actor {attributes.get('name')!r}"
        if tag[1] == "model":
            model = attributes.get("name", model)
        elif plugin is None and model is not None and "filename" in attributes:
            plugin = f"model {model!r} is driven by plugin {attributes['filename']!r}"
    return plugin


def _moving_error(source: str, moving: str) -> SdfError:
    return SdfError(
        source,
        None,
        f"moving obstacles ({moving}): a dynamic world such as DynaBARN's cannot be imported; "
        "only static cylinders can",
    )


def _cylinders(world: ElementTree.Element, cover: bool) -> list[Cylinder]:
    for include in world.findall("include"):
        uri = (include.findtext("uri") or "").strip()
        if uri not in _SCENERY:
            raise _Refused(f"include {uri!r}", "an included model cannot be read; inline it")
    state_poses = {}
    for state in world.findall("state"):
        for model in state.findall("model"):
            name = model.get("name", "")
            if model.find("pose") is not None:
                state_poses[name] = _pose(model, f"state model {name!r}")
    cylinders = []
    for model in world.findall("model"):
        name = model.get("name", "")
        where = f"model {name!r}"
        model_pose = state_poses.get(name) or _pose(model, where)
        for link in model.findall("link"):
            link_pose = model_pose.then(_pose(link, where))
            for collision in link.findall("collision"):
                pose = link_pose.then(_pose(collision, where))
                disks = _collision_disks(name, collision, pose, cover)
                # `_Pose.then` composes upright frames only: under a tilted model or link,
                # tilts that cancel out would leave a disk upright but misplaced.
                if disks and not (_upright(model_pose) and _upright(link_pose)):
                    raise _Refused(where, "a tilted model or link frame is not supported")
                for center, radius, height in disks:
                    cylinders.append(Cylinder(name, center, radius, height))
    return cylinders


def read_sdf(
    path: str | os.PathLike[str],
    *,
    cover: bool = False,
    max_bytes: int = megabytes(DEFAULT_MAX_SDF_MB),
) -> SdfWorld:
    """The upright cylinders of the Gazebo SDF world at `path`.

    The file is read and parsed in time linear in its size, within `max_bytes`.

    Parameters
    ----------
    path : str or path-like
        An SDF file (``.world`` or ``.sdf``) with one ``<world>``; errors name it as given.
    cover : bool
        Cover boxes and spheres by disks instead of refusing them: a sphere by the disk of
        its radius, a box by a row of disks, each the circumscribed circle of one
        near-square cell of the box's footprint (a cover, so it is never smaller).
    max_bytes : int
        Largest file [bytes] read (``testbed import --max-sdf-mb``).

    Returns
    -------
    SdfWorld

    Raises
    ------
    SdfError
        Naming the file and the model: invalid XML (with its line), no ``<world>``, moving
        obstacles (an actor, a model driven by a plugin or not static, as in DynaBARN), a
        shape other than a cylinder (unless `cover`), a cylinder without a radius or length,
        a tilted one (or one under a tilted model or link frame), or a model included by URI.
    sim.errors.LimitError
        If the file holds more than `max_bytes`.
    """
    source = os.fspath(path)
    try:
        data = read_bounded(source, max_bytes)
    except FileNotFoundError as err:
        raise SdfError(source, None, "file not found") from err
    except FileTooLargeError as err:
        raise LimitError(source, "--max-sdf-mb", str(err)) from err
    except OSError as err:
        raise SdfError(source, None, f"cannot read: {err.strerror}") from err
    try:
        root = parse_xml(data)
    except ElementTree.ParseError as err:
        # Gazebo's own parser is lenient, and DynaBARN's worlds are not well-formed XML:
        # say what the world is rather than where its XML breaks.
        moving = _moving_in_text(data.decode("utf-8", errors="replace"))
        if moving is not None:
            raise _moving_error(source, moving) from err
        line, column = err.position
        reason = str(err).split(": line ")[0]
        raise SdfError(source, f"line {line}, column {column}", f"invalid XML: {reason}") from err
    world = root if root.tag == "world" else root.find("world")
    if world is None:
        raise SdfError(source, None, "no <world> element: not a Gazebo SDF world")
    moving = _moving(world)
    if moving is not None:
        raise _moving_error(source, moving)
    try:
        cylinders = _cylinders(world, cover)
    except _Refused as err:
        raise SdfError(source, err.field, err.reason) from None
    return SdfWorld(Path(source), tuple(cylinders))


def expand_world_files(sources: list[str]) -> list[Path]:
    """SDF files named by `sources`: files as given, folders searched (not recursively) for
    `SDF_SUFFIXES`, in name order.

    Raises
    ------
    BadInputError
        If a source does not exist or a folder holds no world.
    """
    files: list[Path] = []
    for source in sources:
        path = Path(source)
        try:
            if path.is_dir():
                found = sorted(
                    p for p in path.iterdir() if p.suffix in SDF_SUFFIXES and p.is_file()
                )
                if not found:
                    raise BadInputError(f"{source}: no {' or '.join(SDF_SUFFIXES)} files in it")
                files += found
            elif path.is_file():
                files.append(path)
            else:
                raise BadInputError(f"{source}: no such file or folder")
        except OSError as err:  # a folder that cannot be listed, a name too long
            raise BadInputError(f"{source}: cannot read: {err.strerror}") from err
    return list(dict.fromkeys(files))


def world_scenario_data(
    file: str | os.PathLike[str],
    *,
    barn: BarnProtocol | None = None,
    start: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None,
    cover: bool = False,
    max_bytes: int | None = None,
) -> dict:
    """The scenario tables of one SDF world file, as `import_worlds` writes them (see it
    for the arguments); `sim.core.scenario.parse_scenario` validates them.

    Raises
    ------
    SdfError, InputFileError
        If the world or its BARN path file cannot be read.
    BadInputError
        Without `barn` and without a start and goal.
    """
    if barn is None and (start is None or goal is None):
        raise BadInputError("import: give --start and --goal, or --barn for the BARN protocol")
    path = Path(file)
    world = read_sdf(path, cover=cover, **({} if max_bytes is None else {"max_bytes": max_bytes}))
    data: dict = {"name": printable(path.stem)}
    if barn is not None:
        data |= barn.scenario_data(barn.reference_length(path))
    else:
        heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
        data |= {"robot": {"start": list(start), "heading": heading},
                 "goal": {"position": list(goal)}}  # fmt: skip
    data["obstacles"] = world.obstacles()
    return data


def import_worlds(
    sources: list[str],
    out: str | os.PathLike[str],
    *,
    barn: BarnProtocol | None = None,
    start: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None,
    cover: bool = False,
    progress=None,
    max_bytes: int = megabytes(DEFAULT_MAX_SDF_MB),
    force: bool = False,
) -> list[Path]:
    """Convert SDF worlds to scenario files in folder `out`, one ``<file stem>.toml`` each.

    Every world is read, converted and validated as a scenario before the first file is
    written, so a refused world leaves nothing behind. A scenario is named after its file,
    with any character a name may not print (a control character, a byte that is not UTF-8)
    escaped; the file keeps the world's own stem.

    Parameters
    ----------
    sources : list of str
        SDF files and folders of them (see `expand_world_files`).
    out : path-like
        Output folder; made if missing.
    barn : BarnProtocol or None
        Apply the BARN challenge's start, goal, success radius, time limit and metric, with
        the reference length of each world's ``path_N.npy``.
    start, goal : tuple of float or None
        Start and goal positions [m] of a world imported without `barn`; the robot starts
        facing the goal.
    cover : bool
        Cover boxes and spheres by disks (see `read_sdf`).
    progress : callable or None
        Called with each file's path as its reading starts.
    max_bytes : int
        Largest SDF file [bytes] read (see `read_sdf`).
    force : bool
        Replace an existing file in `out` that is not a scenario file.

    Returns
    -------
    list of pathlib.Path
        The files written, in input order.

    Raises
    ------
    SdfError, InputFileError, sim.core.scenario.ScenarioError
        For the first world that cannot be imported, naming its file.
    BadInputError
        Without `barn` and without a start and goal; if two worlds share a file stem; if
        `out` is a file, or a file in it is an input or (without `force`) not a scenario.
    sim.errors.OutputError
        If `out` cannot be made.
    """
    if barn is None and (start is None or goal is None):
        raise BadInputError("import: give --start and --goal, or --barn for the BARN protocol")
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise BadInputError(f"{os.fspath(out)}: exists and is not a folder; --out names a folder")
    files = expand_world_files(sources)
    documents: dict[Path, str] = {}
    for file in files:
        if progress is not None:
            progress(file)
        target = folder / f"{file.stem}.toml"
        if target in documents:
            shown = printable(file.stem)
            raise BadInputError(f"{file}: a second world named {shown!r} (both to {target})")
        check_output(target, SCENARIO_FILE, inputs=files, force=force)
        data = world_scenario_data(
            file, barn=barn, start=start, goal=goal, cover=cover, max_bytes=max_bytes
        )
        # Validated as the written file will be read; errors name the SDF it came from.
        parse_scenario(data, os.fspath(file))
        protocol = " with the BARN protocol" if barn is not None else ""
        documents[target] = scenario_toml(
            data, comment=f"Imported from the Gazebo world {file.name}{protocol}."
        )
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"cannot make the folder {os.fspath(out)}: {err.strerror}") from err
    for target, text in documents.items():
        atomic_write_text(target, text)
    return list(documents)
