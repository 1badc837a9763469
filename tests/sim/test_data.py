"""The data folders of `sim.data`: read from the checkout here, and mapped into the package by
pyproject.toml for the wheel (tests/test_packaging.py reads them from an installed one)."""

from __future__ import annotations

import tomllib

import pytest

import sim
import sim.data
from sim.core.robot import ROBOT_MODELS
from sim.core.scenario import builtin_scenarios
from sim.data import FOLDERS, folder
from sim.errors import FailureError
from tests import ROOT

SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_each_folder_is_the_checkouts_own_when_running_from_source():
    assert [folder(name) for name in FOLDERS] == [ROOT / name for name in FOLDERS]
    assert sim.scenarios == builtin_scenarios() == ROOT / "scenarios"
    assert {path.parent for path in ROBOT_MODELS.values()} == {ROOT / "assets"}
    assert all(path.is_file() for path in ROBOT_MODELS.values())


def test_pyproject_maps_each_folder_and_its_subfolders_into_sim_data():
    assert SETUPTOOLS["package-dir"] == {f"sim.data.{name}": name for name in FOLDERS}
    subfolders = {
        f"sim.data.{'.'.join(path.relative_to(ROOT).parts)}"
        for name in FOLDERS
        for path in [ROOT / name, *(ROOT / name).rglob("*")]
        if path.is_dir() and path.name != "__pycache__"
    }
    packages = set(SETUPTOOLS["packages"])
    assert subfolders <= packages
    assert {p for p in packages if not p.startswith(("planner", "sim"))} == set()
    assert subfolders <= set(SETUPTOOLS["package-data"])


def test_an_unknown_folder_is_refused_with_the_known_ones():
    with pytest.raises(ValueError, match=r"^no bundled data folder 'barn'; there are assets, "):
        folder("barn")


def test_a_folder_in_neither_place_is_a_one_line_failure(tmp_path, monkeypatch):
    monkeypatch.setattr(sim.data, "_ROOT", tmp_path)
    (tmp_path / "assets").mkdir()  # a folder of that name, but no checkout around it
    with pytest.raises(FailureError) as raised:
        folder("assets")
    message = str(raised.value)
    assert message.startswith("the bundled folder 'assets' is missing from ")
    assert message.endswith("; reinstall diffbot-testbed") and "\n" not in message
