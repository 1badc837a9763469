"""BARN worlds: the path file's grid in world coordinates, the reference length by a second
sum, where path files are looked for, and the bundle read back as it was written."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from sim.errors import InputFileError
from sim.experiments.worlds.barn import (
    GOAL,
    START,
    BarnProtocol,
    BarnWorld,
    bundled_worlds,
    cells_to_world,
    read_bundle,
    read_world,
    read_world_folder,
    reference_length,
    reference_path_file,
    write_bundle,
)
from tests import ROOT

BARN = ROOT / "tests" / "data" / "barn"


def _length(cells) -> float:
    """START, each cell's centre, GOAL, joined by straight lines, summed one by one."""
    points = [(-2.25, 3.0)] + [(0.15 * i - 4.575, 0.15 * j + 5.075) for i, j in cells]
    points.append((-2.25, 13.0))
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))


def test_the_protocol_s_start_and_goal_are_the_challenge_s():
    assert (START, GOAL) == ((-2.25, 3.0), (-2.25, 13.0))


@pytest.mark.parametrize("cell", [(0, 0), (30, 1), (15, 2), (7, 44), (-3, 5)])
def test_each_cell_is_0_15_m_wide_from_the_grid_s_corner(cell):
    (point,) = cells_to_world(np.array([cell]))
    assert point == pytest.approx((0.15 * cell[0] - 4.575, 0.15 * cell[1] + 5.075), abs=1e-12)


def test_a_straight_path_is_as_long_as_its_ends_apart():
    # Cells at x = -2.25 m: i = 15.5 is not a cell, so take the column i = 15 (x = -2.325).
    cells = np.array([(15, j) for j in range(0, 30)])
    first, last = cells_to_world(cells[[0, -1]])
    expected = math.dist(START, first) + math.dist(first, last) + math.dist(last, GOAL)
    assert reference_length(cells) == pytest.approx(expected, rel=1e-12)
    assert reference_length(cells) == pytest.approx(_length(cells), rel=1e-12)


def test_every_bundled_world_s_length_is_the_sum_of_its_steps():
    worlds = bundled_worlds()
    assert len(worlds) == 6
    for index, world in worlds.items():
        assert world.index == index and world.name == f"world_{index}"
        assert world.reference_length == pytest.approx(_length(world.cells), rel=1e-12)
        assert world.obstacles.shape[1] == 4 and len(world.obstacles) > 0


def test_a_world_s_scenario_takes_each_cylinder_s_columns_in_order():
    world = BarnWorld(7, np.array([[1.0, 2.0, 0.075, 0.5], [3.0, -4.0, 0.2, 1.0]]),
                      np.array([[15, 0], [15, 1]]))  # fmt: skip
    data = world.scenario_data(BarnProtocol(2022))
    assert data["name"] == "world_7"
    assert data["obstacles"] == [
        {"center": [1.0, 2.0], "radius": 0.075, "height": 0.5},
        {"center": [3.0, -4.0], "radius": 0.2, "height": 1.0},
    ]
    assert data["metric"] == {"reference_length": pytest.approx(_length(world.cells)),
                              "reference_speed": 2.0, "version": 2022}  # fmt: skip
    assert data["robot"] == {"start": [-2.25, 3.0], "heading": 1.57, "model": "jackal",
                             "speed": 2.0}  # fmt: skip
    assert data["sim"] == {"max_time": 100.0}
    with pytest.raises(ValueError, match="metric version: must be one of"):
        BarnProtocol(2023)


# --- path files and folders --------------------------------------------------------------------


def _folder(tmp_path, worlds=(0,), beside=(0,), inside=()):
    source = (BARN / "world_0.world").read_text()
    for index in worlds:
        (tmp_path / f"world_{index}.world").write_text(source)
    (tmp_path / "path_files").mkdir(exist_ok=True)
    for index in beside:
        np.save(tmp_path / f"path_{index}.npy", np.array([(15, index), (15, index + 1)]))
    for index in inside:
        np.save(tmp_path / "path_files" / f"path_{index}.npy", np.array([(14, index)]))
    return tmp_path


def test_a_path_file_beside_the_world_wins_over_one_in_path_files(tmp_path):
    _folder(tmp_path, worlds=(3, 12), beside=(3,), inside=(3, 12))
    assert reference_path_file(tmp_path / "world_3.world") == tmp_path / "path_3.npy"
    assert reference_path_file(tmp_path / "world_12.world") == (
        tmp_path / "path_files" / "path_12.npy"
    )
    with pytest.raises(InputFileError, match=r"no reference path path_5\.npy"):
        reference_path_file(tmp_path / "world_5.world")
    with pytest.raises(InputFileError, match=r"named world_N\.world"):
        reference_path_file(tmp_path / "world.world")
    assert reference_path_file(tmp_path / "world_012.world") == (
        tmp_path / "path_files" / "path_12.npy"
    )


def test_a_folder_s_worlds_are_read_by_number_each_with_its_own_path(tmp_path):
    _folder(tmp_path, worlds=(10, 2, 0, 1), beside=(10, 2, 0, 1))
    (tmp_path / "world_x.world").write_text("not a world")
    (tmp_path / "world_-1.world").write_text("no number, and named before the others")
    worlds = read_world_folder(tmp_path)
    assert list(worlds) == [0, 1, 2, 10]
    for index, world in worlds.items():
        assert world.index == index
        assert world.cells.tolist() == [[15, index], [15, index + 1]]
        assert world.obstacles.shape == (len(worlds[1].obstacles), 4)
    assert read_world(tmp_path, 2).cells.tolist() == [[15, 2], [15, 3]]
    assert read_world(tmp_path, 4) is None


def test_a_world_without_cylinders_has_no_obstacles(tmp_path):
    (tmp_path / "world_0.world").write_text("<sdf><world name='w'></world></sdf>")
    np.save(tmp_path / "path_0.npy", np.array([(15, 0)]))
    world = read_world(tmp_path, 0)
    assert world.obstacles.shape == (0, 4)


def test_a_folder_without_worlds_is_refused(tmp_path):
    with pytest.raises(InputFileError, match="holds no BARN world"):
        read_world_folder(tmp_path)


@pytest.mark.parametrize(
    ("cells", "message"),
    [
        (np.zeros((0, 2)), r"shape \(n, 2\), got \(0, 2\)"),
        (np.zeros((3, 3)), r"shape \(n, 2\), got \(3, 3\)"),
        (np.zeros(4), r"shape \(n, 2\), got \(4,\)"),
        (np.zeros((3, 1)), r"shape \(n, 2\), got \(3, 1\)"),
        (np.zeros((2, 2, 2)), r"shape \(n, 2\), got \(2, 2, 2\)"),
        (np.array([[1.0, np.nan]]), "finite numbers"),
        (np.array([["a", "b"]]), "finite numbers"),
    ],
)
def test_a_path_file_that_is_not_cells_is_refused(tmp_path, cells, message):
    np.save(tmp_path / "path_0.npy", cells)
    with pytest.raises(InputFileError, match=message):
        BarnProtocol().reference_length(tmp_path / "world_0.world")


def test_the_protocol_s_length_is_its_path_file_s(tmp_path):
    cells = np.array([(15, 0), (16, 5), (10, 20)])
    np.save(tmp_path / "path_0.npy", cells)
    assert BarnProtocol().reference_length(tmp_path / "world_0.world") == pytest.approx(
        _length(cells), rel=1e-12
    )
    (tmp_path / "path_0.npy").write_bytes(b"junk")
    with pytest.raises(InputFileError, match="not a NumPy path file"):
        BarnProtocol().reference_length(tmp_path / "world_0.world")


# --- the bundle --------------------------------------------------------------------------------


def test_a_bundle_reads_back_every_world_as_written(tmp_path):
    rng = np.random.default_rng(3)
    worlds = {
        index: BarnWorld(index, rng.normal(size=(n, 4)), rng.integers(0, 30, size=(m, 2)))
        for index, n, m in ((12, 3, 5), (0, 1, 1), (294, 7, 2), (6, 0, 4))
    }
    write_bundle(worlds, tmp_path / "b.npz")
    back = read_bundle(tmp_path / "b.npz")
    assert list(back) == [0, 6, 12, 294]
    for index, world in worlds.items():
        assert back[index].index == index
        assert np.array_equal(back[index].obstacles, world.obstacles)
        assert np.array_equal(back[index].cells, world.cells)


def _bundle_arrays():
    return {
        "index": np.array([0, 6]), "obstacle_counts": np.array([1, 2]),
        "obstacles": np.zeros((3, 4)), "cell_counts": np.array([2, 1]),
        "cells": np.zeros((3, 2), dtype=np.int64),
    }  # fmt: skip


@pytest.mark.parametrize(
    "change",
    [
        {"index": np.array([0, 6, 12])},
        {"obstacle_counts": np.array([1, 1])},
        {"cell_counts": np.array([3, 1])},
        {"obstacle_counts": np.array([4, -1])},
        {"obstacle_counts": np.array([1.0, 2.0])},
        {"index": np.array([0])},
        {"index": np.array([[0, 6]])},
        {"obstacle_counts": np.array([2, 2])},
        {"cell_counts": np.array([1, 1])},
        {"cell_counts": np.array([3])},
        {"cell_counts": np.array([2, 1, 0])},
        {"cell_counts": np.array([4, -1])},
        {"obstacles": np.zeros((3, 3))},
        {"obstacles": np.zeros((3, 5))},
        {"obstacles": np.zeros(12)},
        {"cells": np.zeros((3, 1), dtype=np.int64)},
        {"cells": np.zeros((3, 3), dtype=np.int64)},
        {"cells": np.zeros((3, 2, 1), dtype=np.int64)},
    ],
)
def test_a_bundle_whose_counts_and_arrays_disagree_is_refused(tmp_path, change):
    np.savez(tmp_path / "bad.npz", **{**_bundle_arrays(), **change})
    with pytest.raises(InputFileError, match="its counts and arrays disagree"):
        read_bundle(tmp_path / "bad.npz")
    np.savez(tmp_path / "good.npz", **_bundle_arrays())
    assert [len(w.obstacles) for w in read_bundle(tmp_path / "good.npz").values()] == [1, 2]


def _mark(path):
    """Unpickled, a `_Marker` calls this: the file it makes shows that it was."""
    Path(path).touch()
    return 0


class _Marker:
    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return _mark, (self.path,)


def test_a_bundle_holding_pickled_objects_is_refused_unread(tmp_path):
    marker = tmp_path / "unpickled"
    index = np.array([_Marker(marker), 6], dtype=object)
    np.savez(tmp_path / "pickled.npz", **{**_bundle_arrays(), "index": index})
    with pytest.raises(InputFileError, match="not a BARN world bundle"):
        read_bundle(tmp_path / "pickled.npz")
    assert not marker.exists()


def test_a_bundle_of_a_world_without_a_path_is_refused_and_one_without_obstacles_read(tmp_path):
    np.savez(tmp_path / "pathless.npz", **{**_bundle_arrays(), "cell_counts": np.array([3, 0])})
    with pytest.raises(InputFileError, match="a world has no path"):
        read_bundle(tmp_path / "pathless.npz")
    bare = {**_bundle_arrays(), "obstacle_counts": np.array([0, 3])}
    np.savez(tmp_path / "bare.npz", **bare)
    assert [len(w.obstacles) for w in read_bundle(tmp_path / "bare.npz").values()] == [0, 3]


def test_a_bundle_of_all_300_worlds_reads_back(tmp_path):
    worlds = {k: BarnWorld(k, np.full((k % 3, 4), float(k)), np.full((1 + k % 2, 2), k))
              for k in range(300)}  # fmt: skip
    write_bundle(worlds, tmp_path / "all.npz")
    back = read_bundle(tmp_path / "all.npz")
    assert list(back) == list(range(300))
    assert all(np.array_equal(back[k].obstacles, w.obstacles) for k, w in worlds.items())
    assert all(np.array_equal(back[k].cells, w.cells) for k, w in worlds.items())


def test_the_protocol_and_a_world_are_values_not_to_be_changed():
    world = BarnWorld(0, np.zeros((0, 4)), np.zeros((1, 2)))
    for value, name in ((BarnProtocol(), "metric_version"), (world, "index")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(value, name, 1)


def test_a_file_that_is_not_a_bundle_is_refused(tmp_path):
    np.savez(tmp_path / "other.npz", index=np.arange(2))
    with pytest.raises(InputFileError, match="not a BARN world bundle"):
        read_bundle(tmp_path / "other.npz")


def test_the_test_split_is_every_sixth_of_the_benchmark_s_300_worlds():
    from sim.experiments.worlds import barn

    assert barn.WORLD_COUNT == 300
    assert tuple(k for k in range(300) if k % 6 == 0) == barn.TEST_SPLIT
    assert len(barn.TEST_SPLIT) == 50 and barn.TEST_SPLIT[-1] == 294
