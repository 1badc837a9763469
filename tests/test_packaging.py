"""What the distribution carries and how it installs: the sdist and the wheel built from it,
and the wheel installed alone in a fresh environment and run from a folder outside the
repository."""

from __future__ import annotations

import json
import os
import platform
import shutil
import site
import subprocess
import sys
import tarfile
import tomllib
import venv
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

from sim.core.robot import ROBOT_MODELS
from sim.data import FOLDERS
from tests import ROOT

PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
VERSION = PROJECT["version"]
DIST_INFO = f"diffbot_testbed-{VERSION}.dist-info"

_NOT_SOURCE = shutil.ignore_patterns(
    ".git", "build", "dist", "*.egg-info", "__pycache__", ".*_cache", ".hypothesis", "out",
    ".mutation",
)  # fmt: skip


def _data_files() -> set[str]:
    """The files of the data folders as the wheel must hold them, under sim/data/."""
    return {
        f"sim/data/{path.relative_to(ROOT).as_posix()}"
        for name in FOLDERS
        for path in (ROOT / name).rglob("*")
        if path.is_file() and "__pycache__" not in path.parts
    }


@pytest.fixture(scope="module")
def dists(tmp_path_factory) -> tuple[Path, Path]:
    """The sdist of a copy of this tree and the wheel built from that sdist, as
    ``python -m build`` makes them; without isolation, so nothing is downloaded."""
    folder = tmp_path_factory.mktemp("dists")
    source = folder / "source"
    shutil.copytree(ROOT, source, ignore=_NOT_SOURCE)
    subprocess.run(
        [sys.executable, "-m", "build", "--no-isolation", "--outdir", str(folder / "dist"),
         str(source)],
        check=True, capture_output=True,
    )  # fmt: skip
    (sdist,) = (folder / "dist").glob("*.tar.gz")
    (wheel,) = (folder / "dist").glob("*.whl")
    return sdist, wheel


@pytest.fixture(scope="module")
def wheel_names(dists) -> list[str]:
    with zipfile.ZipFile(dists[1]) as archive:
        return archive.namelist()


def test_the_wheel_installs_no_import_package_but_planner_and_sim(dists, wheel_names):
    assert {name.split("/")[0] for name in wheel_names} == {"planner", "sim", DIST_INFO}
    with zipfile.ZipFile(dists[1]) as archive:
        assert archive.read(f"{DIST_INFO}/top_level.txt").decode().split() == ["planner", "sim"]


def test_the_wheel_carries_the_robots_the_scenarios_and_the_type_markers(wheel_names):
    names = set(wheel_names)
    data = {name for name in names if name.startswith("sim/data/") and not name.endswith(".py")}
    assert data == _data_files()
    assert {f"sim/data/assets/{path.name}" for path in ROBOT_MODELS.values()} <= data
    assert "sim/data/scenarios/paper/shortest_path.toml" in data
    assert "sim/data/scenarios/baselines.json" in data
    assert {"planner/py.typed", "sim/py.typed", "sim/data/__init__.py"} <= names
    assert not any(name.startswith(("tests/", "assets/", "scenarios/")) for name in names)


def test_the_wheel_metadata_has_the_licence_the_version_and_the_classifiers(dists, wheel_names):
    (licence,) = [n for n in wheel_names if n.startswith(DIST_INFO) and "LICENSE" in n]
    with zipfile.ZipFile(dists[1]) as archive:
        assert archive.read(licence) == (ROOT / "LICENSE").read_bytes()
        fields = archive.read(f"{DIST_INFO}/METADATA").decode().split("\n\n")[0]
    lines = fields.splitlines()
    assert f"Version: {VERSION}" in lines and "License-Expression: MIT" in lines
    classifiers = [line.removeprefix("Classifier: ") for line in lines if "Classifier: " in line]
    assert classifiers == PROJECT["classifiers"] and "Typing :: Typed" in classifiers
    assert b"The diffbot-testbed authors" in (ROOT / "LICENSE").read_bytes()


def test_the_sdist_carries_the_changelog_the_tests_and_every_licence(dists):
    with tarfile.open(dists[0]) as archive:
        names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
    assert {
        "pyproject.toml", "README.md", "LICENSE", "CHANGELOG.md", "MANIFEST.in",
        "tests/data/barn/LICENSE", "tests/data/barn/world_0.world", "docs/architecture.md",
        "examples/corridor.toml",
    } <= names  # fmt: skip
    assert {name.removeprefix("sim/data/") for name in _data_files()} <= names


# --- the wheel installed alone ----------------------------------------------------------------


@pytest.fixture(scope="module")
def installed(dists, tmp_path_factory) -> Path:
    """A fresh environment with only the wheel installed in it, no dependency: its python."""
    environment = tmp_path_factory.mktemp("venv")
    venv.create(environment, with_pip=True)
    python = environment / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "--quiet",
         str(dists[1])],
        check=True, capture_output=True,
    )  # fmt: skip
    return python


@pytest.fixture(scope="module")
def elsewhere(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("elsewhere")


def _in(folder: Path, *command: str | Path) -> subprocess.CompletedProcess[str]:
    """`command` run in `folder`, outside the repository, with nothing put on the path."""
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return subprocess.run(
        [str(part) for part in command], cwd=folder, env=clean, capture_output=True, text=True
    )


@pytest.mark.parametrize("name", ["assets", "scenarios"])
def test_the_installed_wheel_adds_no_generic_top_level_package(installed, elsewhere, name):
    result = _in(elsewhere, installed, "-c", f"import {name}")
    assert result.returncode == 1
    assert result.stderr.splitlines()[-1] == f"ModuleNotFoundError: No module named '{name}'"


def test_the_installed_wheel_finds_its_data_inside_sim(installed, elsewhere):
    code = "import sim.data; print(sim.data.folder('assets')); print(sim.data.folder('scenarios'))"
    result = _in(elsewhere, installed, "-c", code)
    assert result.returncode == 0, result.stderr
    site_packages = installed.parent.parent.resolve()
    assets, scenarios = (Path(line).resolve() for line in result.stdout.splitlines())
    assert assets.is_relative_to(site_packages) and assets.parts[-3:] == ("sim", "data", "assets")
    assert (assets / "diffbot.urdf").is_file() and (scenarios / "baselines.json").is_file()


@pytest.fixture(scope="module")
def with_dependencies(installed) -> Path:
    """The fresh environment given this interpreter's site-packages as plain folders on its
    path, for the wheel's dependencies: their .pth files (such as the hook of an editable
    install of this project) do not run, so only the wheel provides planner and sim."""
    (purelib,) = installed.parent.parent.glob("lib/python*/site-packages")
    folders = [*site.getsitepackages(), site.getusersitepackages()]
    (purelib / "_dependencies.pth").write_text("".join(f"{f}\n" for f in folders))
    return installed


def test_the_installed_testbed_says_its_version(with_dependencies, elsewhere):
    result = _in(elsewhere, with_dependencies.parent / "testbed", "--version")
    assert result.returncode == 0 and result.stderr == ""
    assert result.stdout == (
        f"diffbot-testbed {VERSION} (pybullet {metadata.version('pybullet')}, "
        f"numpy {metadata.version('numpy')}, python {platform.python_version()})\n"
    )


def test_the_installed_testbed_runs_a_bundled_scenario_from_another_folder(
    with_dependencies, elsewhere
):
    code = (
        "import sim, sim.data.scenarios, sim.core.scenario as s; "
        "print(sim.scenarios / 'paper' / 'shortest_path.toml'); print(s.__file__)"
    )
    where = _in(elsewhere, with_dependencies, "-c", code)
    assert where.returncode == 0, where.stderr
    scenario, module = where.stdout.splitlines()
    site_packages = with_dependencies.parent.parent.resolve()
    assert all(Path(p).resolve().is_relative_to(site_packages) for p in (scenario, module))
    testbed = with_dependencies.parent / "testbed"
    ran = _in(elsewhere, testbed, "run", scenario, "--method", "exact", "--out", "run.json")
    assert ran.returncode == 0, ran.stderr
    document = json.loads((elsewhere / "run.json").read_text())
    assert document["status"] == "arrived"
    assert document["versions"]["diffbot-testbed"] == VERSION
    for bundled in sorted(Path(scenario).parent.glob("*.toml")):
        planned = _in(elsewhere, testbed, "plan", bundled, "--json")
        assert planned.returncode == 0, planned.stderr
        assert json.loads(planned.stdout)["segments"], bundled.name
