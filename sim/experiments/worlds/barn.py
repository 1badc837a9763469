"""The BARN challenge's protocol (its ``run.py``): start, goal, success radius and time limit of
its 300 static worlds, and the reference path length that its navigation metric scores against.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.core.scenario.specs import METRIC_LOWER_CLIP
from sim.errors import InputFileError

__all__ = [
    "CELL",
    "GOAL",
    "HEADING",
    "MAX_TIME",
    "METRIC_VERSIONS",
    "ROBOT",
    "ROBOT_SPEED",
    "START",
    "SUCCESS_RADIUS",
    "BarnProtocol",
    "cells_to_world",
    "reference_length",
    "reference_path_file",
]

#: Start position (x, y) [m] in the world frame, and heading [rad].
START = (-2.25, 3.0)
HEADING = 1.57
#: Goal position [m]: 10 m further along +y.
GOAL = (START[0], START[1] + 10.0)
#: Distance [m] to the goal within which a run succeeds.
SUCCESS_RADIUS = 1.0
#: Simulated time [s] after which a run fails.
MAX_TIME = 100.0
#: Side [m] of a grid cell of the path files, the diameter of BARN's cylinders.
CELL = 0.15
#: The reference speed [m/s] that turns the path length into t_opt (a Jackal's top speed).
REFERENCE_SPEED = 2.0
#: The challenge's robot (`robot.model`) and the speed [m/s] it is driven at.
ROBOT = "jackal"
ROBOT_SPEED = 2.0
#: The versions of the challenge's metric, newest first (`sim.core.scenario.MetricSpec`).
METRIC_VERSIONS: tuple[int, ...] = tuple(METRIC_LOWER_CLIP)

_WORLD_INDEX = re.compile(r"world_(\d+)$")


def cells_to_world(cells: np.ndarray) -> np.ndarray:
    """Path-file grid cells (i, j) as world points [m]: ``x = 0.15 i − 0.075 − 4.5``,
    ``y = 0.15 j + 5.075``, as the challenge's ``path_coord_to_gazebo_coord``.

    Examples
    --------
    >>> cells_to_world(np.array([[0, 0], [30, 1]])).round(3).tolist()
    [[-4.575, 5.075], [-0.075, 5.225]]
    """
    cells = np.asarray(cells, dtype=float)
    return np.column_stack([cells[:, 0] * CELL - 0.075 - 4.5, cells[:, 1] * CELL + 5.075])


def reference_length(cells: np.ndarray) -> float:
    """Length [m] of the reference path: `START`, the path's cells in world coordinates,
    `GOAL`, joined by straight lines, as the challenge measures it."""
    points = np.vstack([START, cells_to_world(cells), GOAL])
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def reference_path_file(world: str | os.PathLike[str]) -> Path:
    """Where the reference path of BARN world file `world` (``world_N.world``) is:
    ``path_N.npy`` beside it or in a ``path_files`` folder beside it, as the challenge keeps
    them.

    Raises
    ------
    InputFileError
        If the file name has no index or neither file exists.
    """
    path = Path(world)
    match = _WORLD_INDEX.search(path.stem)
    if match is None:
        raise InputFileError(
            os.fspath(world), None, "a BARN world is named world_N.world, N its index"
        )
    name = f"path_{int(match[1])}.npy"
    for candidate in (path.parent / name, path.parent / "path_files" / name):
        if candidate.is_file():
            return candidate
    raise InputFileError(
        os.fspath(world), None, f"no reference path {name} beside it or in path_files/"
    )


def _read_cells(path: Path) -> np.ndarray:
    try:
        cells = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as err:
        raise InputFileError(os.fspath(path), None, f"not a NumPy path file: {err}") from err
    if cells.ndim != 2 or cells.shape[1] != 2 or not len(cells):
        raise InputFileError(
            os.fspath(path), None, f"must hold grid cells of shape (n, 2), got {cells.shape}"
        )
    if not np.issubdtype(cells.dtype, np.number) or not np.isfinite(cells).all():
        raise InputFileError(os.fspath(path), None, "must hold finite numbers")
    return cells


@dataclass(frozen=True, slots=True)
class BarnProtocol:
    """The challenge's protocol applied to an imported world: its robot at its speed, its
    start and goal, its goal rule and time limit, and its metric.

    Parameters
    ----------
    metric_version : int
        The challenge's version of the metric (`METRIC_VERSIONS`): 2024 scores arrival
        times against ``clip(t, 2 t_opt, 8 t_opt)``, 2022 against ``clip(t, 4 t_opt,
        8 t_opt)``.

    Examples
    --------
    >>> BarnProtocol().scenario_data(1.0)["goal"]
    {'position': [-2.25, 13.0], 'tolerance': 1.0, 'rule': 'barn'}
    """

    metric_version: int = 2024

    def __post_init__(self) -> None:
        if self.metric_version not in METRIC_VERSIONS:
            versions = ", ".join(map(str, METRIC_VERSIONS))
            raise ValueError(
                f"metric version: must be one of {versions}, got {self.metric_version!r}"
            )

    def reference_length(self, world: str | os.PathLike[str]) -> float:
        """The reference length [m] of BARN world file `world`, from its path file."""
        return reference_length(_read_cells(reference_path_file(world)))

    def scenario_data(self, length: float) -> dict[str, Any]:
        """The scenario tables of the protocol, for a world of reference length `length` [m]."""
        return {
            "robot": {
                "start": list(START), "heading": HEADING, "model": ROBOT, "speed": ROBOT_SPEED,
            },
            "goal": {"position": list(GOAL), "tolerance": SUCCESS_RADIUS, "rule": "barn"},
            "sim": {"max_time": MAX_TIME},
            "metric": {
                "reference_length": length,
                "reference_speed": REFERENCE_SPEED,
                "version": self.metric_version,
            },
        }  # fmt: skip


# --- the worlds: bundled with the package, or read from the challenge's folder ----------------

#: Worlds in the benchmark, and the challenge's evaluation split of them (0, 6, ..., 294).
WORLD_COUNT = 300
TEST_SPLIT: tuple[int, ...] = tuple(range(0, WORLD_COUNT, 6))
#: The bundle's file, in the bundled scenarios' ``barn/`` folder.
BUNDLE_NAME = "worlds.npz"


@dataclass(frozen=True, slots=True)
class BarnWorld:
    """One static BARN world, as the protocol needs it.

    Attributes
    ----------
    index : int
        Its number N (``world_N.world``).
    obstacles : ndarray, shape (n, 4)
        Its cylinders: x [m], y [m], radius [m] and height [m], in file order.
    cells : ndarray, shape (m, 2)
        Its reference path in the path file's grid cells.
    """

    index: int
    obstacles: np.ndarray
    cells: np.ndarray

    @property
    def name(self) -> str:
        return f"world_{self.index}"

    @property
    def reference_length(self) -> float:
        """Length [m] of the reference path, as `reference_length` measures it."""
        return reference_length(self.cells)

    def scenario_data(self, protocol: BarnProtocol) -> dict[str, Any]:
        """The scenario document of this world under `protocol`."""
        data: dict[str, Any] = {"name": self.name}
        data |= protocol.scenario_data(self.reference_length)
        data["obstacles"] = [
            {"center": [float(x), float(y)], "radius": float(r), "height": float(h)}
            for x, y, r, h in self.obstacles
        ]
        return data


def read_world_folder(folder: str | os.PathLike[str]) -> dict[int, BarnWorld]:
    """The static worlds of a folder laid out as the challenge's ``jackal_helper/worlds/BARN``:
    ``world_N.world`` files, each with its ``path_N.npy`` beside it or in ``path_files/``.

    Raises
    ------
    InputFileError
        If the folder holds no BARN world, or a world or its path file cannot be read.
    """
    root = Path(folder)
    worlds = {}
    for file in sorted(root.glob("world_*.world")):
        index = _index_of(file)
        if index is None:
            continue
        worlds[index] = _read_world(file, index)
    if not worlds:
        raise InputFileError(os.fspath(folder), None, "holds no BARN world (world_N.world)")
    return dict(sorted(worlds.items()))


def read_world(folder: str | os.PathLike[str], index: int) -> BarnWorld | None:
    """World `index` of a folder laid out as `read_world_folder` reads it, alone; None if the
    folder has no ``world_<index>.world``.

    Raises
    ------
    InputFileError
        If the world or its path file cannot be read.
    """
    file = Path(folder) / f"world_{int(index)}.world"
    return _read_world(file, int(index)) if file.is_file() else None


def _read_world(file: Path, index: int) -> BarnWorld:
    from sim.experiments.worlds.gazebo import read_sdf

    cylinders = read_sdf(file).cylinders
    obstacles = np.array([(*c.center, c.radius, c.height) for c in cylinders], dtype=float).reshape(
        -1, 4
    )
    return BarnWorld(index, obstacles, _read_cells(reference_path_file(file)))


def _index_of(path: Path) -> int | None:
    match = _WORLD_INDEX.search(path.stem)
    return int(match[1]) if match else None


def write_bundle(worlds: dict[int, BarnWorld], path: str | os.PathLike[str]) -> None:
    """Write `worlds` as one compressed NumPy archive (see `read_bundle`), whole or not at
    all."""
    from sim.core.output import PendingFile

    ordered = [worlds[k] for k in sorted(worlds)]
    arrays = {
        "index": np.array([w.index for w in ordered], dtype=np.int64),
        "obstacle_counts": np.array([len(w.obstacles) for w in ordered], dtype=np.int64),
        "obstacles": np.vstack([w.obstacles for w in ordered]).astype(float),
        "cell_counts": np.array([len(w.cells) for w in ordered], dtype=np.int64),
        "cells": np.vstack([w.cells for w in ordered]).astype(np.int64),
    }
    with PendingFile(path, suffix=".npz") as pending:
        assert pending.temporary is not None
        np.savez_compressed(pending.temporary, **arrays)
        pending.commit()


def read_bundle(path: str | os.PathLike[str]) -> dict[int, BarnWorld]:
    """The worlds of a bundle that `write_bundle` wrote, by index.

    Raises
    ------
    InputFileError
        If the file is not such a bundle.
    """
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
        index, cells, obstacles = arrays["index"], arrays["cells"], arrays["obstacles"]
        counts, cell_counts = arrays["obstacle_counts"], arrays["cell_counts"]
    except (OSError, ValueError, KeyError) as err:
        raise InputFileError(os.fspath(path), None, f"not a BARN world bundle: {err}") from err
    shapes = (index.ndim, counts.ndim, cell_counts.ndim, obstacles.ndim, cells.ndim)
    if (
        shapes != (1, 1, 1, 2, 2) or obstacles.shape[1] != 4 or cells.shape[1] != 2
        or not all(np.issubdtype(a.dtype, np.integer) for a in (index, counts, cell_counts))
        or not len(index) == len(counts) == len(cell_counts)
        or (counts < 0).any() or (cell_counts < 0).any()
        or counts.sum() != len(obstacles) or cell_counts.sum() != len(cells)
    ):  # fmt: skip
        raise InputFileError(
            os.fspath(path), None, "not a BARN world bundle: its counts and arrays disagree"
        )
    if not cell_counts.all():
        raise InputFileError(os.fspath(path), None, "not a BARN world bundle: a world has no path")
    splits = np.cumsum(counts)[:-1]
    cell_splits = np.cumsum(cell_counts)[:-1]
    return {
        int(k): BarnWorld(int(k), own_obstacles, own_cells)
        for k, own_obstacles, own_cells in zip(
            index, np.split(obstacles, splits), np.split(cells, cell_splits), strict=True
        )
    }


def bundled_worlds() -> dict[int, BarnWorld]:
    """The BARN worlds that ship with the package (see ``scenarios/barn/README.md``)."""
    from sim.core.scenario import builtin_scenarios

    return read_bundle(builtin_scenarios() / "barn" / BUNDLE_NAME)
