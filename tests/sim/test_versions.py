"""The versions every result records: read from the installed distributions, one line each."""

from __future__ import annotations

import platform
from importlib import metadata

import pytest

from sim import versions as module
from sim.versions import describe, made_with, version, versions


def test_the_versions_are_the_installed_distributions_testbed_first():
    found = versions()
    assert list(found) == ["diffbot-testbed", "pybullet", "numpy", "python"]
    for name in ("diffbot-testbed", "pybullet", "numpy"):
        assert found[name] == metadata.version(name)
    assert found["python"] == platform.python_version()
    assert version() == found["diffbot-testbed"]


def test_each_call_gives_its_own_dict():
    versions()["numpy"] = "0"
    assert versions()["numpy"] == metadata.version("numpy")


def test_a_distribution_not_installed_says_so(monkeypatch):
    real = metadata.version

    def without_numpy(name):
        if name == "numpy":
            raise metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(module.metadata, "version", without_numpy)
    module._found.cache_clear()
    try:
        assert versions()["numpy"] == "not installed"
        assert versions()["pybullet"] == real("pybullet")
    finally:
        module._found.cache_clear()
    monkeypatch.undo()
    assert versions()["numpy"] == real("numpy")


@pytest.mark.parametrize(
    ("found", "line"),
    [
        ({"diffbot-testbed": "1.2", "pybullet": "3", "python": "3.11"},
         "diffbot-testbed 1.2 (pybullet 3, python 3.11)"),
        ({"numpy": "2", "diffbot-testbed": "1.2"}, "diffbot-testbed 1.2 (numpy 2)"),
        ({"diffbot-testbed": "1.2"}, "diffbot-testbed 1.2"),
        ({"numpy": "2"}, "diffbot-testbed unrecorded (numpy 2)"),
    ],
)  # fmt: skip
def test_describe_puts_the_testbed_first_and_the_rest_in_their_order(found, line):
    assert describe(found) == line


def test_made_with_lists_each_set_of_versions_once_in_the_order_met():
    old = {"diffbot-testbed": "0.1.0", "numpy": "1.26.4"}
    new = {"diffbot-testbed": "0.2.0", "numpy": "2.0.0"}
    records = [{"versions": new}, {"status": "error"}, {"versions": old}, {"versions": new}]
    assert made_with(records) == [
        "diffbot-testbed 0.2.0 (numpy 2.0.0)",
        "unrecorded versions",
        "diffbot-testbed 0.1.0 (numpy 1.26.4)",
    ]
    assert made_with([]) == []
