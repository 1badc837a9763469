"""The BARN challenge's protocol (its ``run.py``): start, goal, success radius and time limit of
its 300 static worlds, and the reference path length that its navigation metric scores against.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim.errors import InputFileError

__all__ = [
    "CELL",
    "GOAL",
    "HEADING",
    "MAX_TIME",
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
    """The challenge's protocol applied to an imported world.

    Parameters
    ----------
    clip_factor : float
        Arrival times are scored against ``clip(t, 2 t_opt, clip_factor · t_opt)``: 8 in
        the current ``run.py``, 4 in older versions.

    Examples
    --------
    >>> BarnProtocol().scenario_data(1.0)["goal"]
    {'position': [-2.25, 13.0], 'tolerance': 1.0}
    """

    clip_factor: float = 8.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.clip_factor) and self.clip_factor >= 2):
            raise ValueError(f"clip_factor: must be >= 2, got {self.clip_factor}")

    def reference_length(self, world: str | os.PathLike[str]) -> float:
        """The reference length [m] of BARN world file `world`, from its path file."""
        return reference_length(_read_cells(reference_path_file(world)))

    def scenario_data(self, length: float) -> dict[str, Any]:
        """The scenario tables of the protocol, for a world of reference length `length` [m]."""
        return {
            "robot": {"start": list(START), "heading": HEADING},
            "goal": {"position": list(GOAL), "tolerance": SUCCESS_RADIUS},
            "sim": {"max_time": MAX_TIME},
            "metric": {
                "reference_length": length,
                "reference_speed": REFERENCE_SPEED,
                "clip_factor": self.clip_factor,
            },
        }
