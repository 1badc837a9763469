"""The table of navigators: names and their errors, the oracle's factory, and plugins of the
entry-point group ``diffbot_testbed.navigators`` loaded by name, run through the whole
testbed, and failing with their own names."""

from __future__ import annotations

import json

import pytest

from sim.cli import main
from sim.cli._common import ExitCode
from sim.core.navigation import PathFollower
from sim.core.navigators import (
    ENTRY_POINT_GROUP,
    NavigatorError,
    NavigatorPluginError,
    make_navigator,
    navigator_info,
    navigator_names,
    with_lidar,
)
from sim.core.replan import ReplanNavigator
from sim.core.runner import run
from sim.core.scenario import parse_scenario
from tests.plugins import plugins_on_path, write_distribution

PLUGIN = """
from sim.core.loop import WheelCommand


class Straight:
    '''Both wheels at one speed: straight ahead, seeing nothing.'''

    period = 0.05

    def __init__(self, speed):
        self.speed = speed

    def command(self, observation):
        return WheelCommand(self.speed, self.speed)


def straight(scenario, speed=5.0):
    return Straight(float(speed))


def broken(scenario, **options):
    raise RuntimeError("no wheels")


def nothing(scenario, **options):
    return 42


NOT_A_FACTORY = 3
"""


def _scenario(lidar: bool = False):
    data = {
        "name": "plugged",
        "robot": {"start": [0.0, 0.0], "heading": 0.0},
        "goal": {"position": [1.0, 0.0], "tolerance": 0.1},
        "sim": {"max_time": 3.0},
    }
    if lidar:
        data["sensor"] = {"lidar": {"beams": 90}}
    return parse_scenario(data, "plugged.toml")


@pytest.fixture
def plugins(tmp_path):
    entry_points = {
        "t:straight": "navplug:straight",
        "t:broken": "navplug:broken",
        "t:nothing": "navplug:nothing",
        "t:constant": "navplug:NOT_A_FACTORY",
        "t:missing": "navplug_gone:straight",
    }
    folder = write_distribution(tmp_path / "site", "navplug", PLUGIN, entry_points,
                                group=ENTRY_POINT_GROUP)  # fmt: skip
    with plugins_on_path(folder):
        yield


def test_names_and_unknown_names():
    names = navigator_names()
    assert names[:4] == ("oracle:<method>", "replan:<method>", "dwa", "dwa-fast")
    with pytest.raises(NavigatorError, match=r"unknown navigator 'dvva'; choose one of oracle"):
        navigator_info("dvva")
    with pytest.raises(NavigatorError, match=r"unknown method 'exakt'; choose one of"):
        navigator_info("replan:exakt")
    info = navigator_info("replan:tangent-graph")
    assert (info.method, info.senses, info.oracle) == ("tangent-graph", True, False)
    assert navigator_info("oracle:exact").oracle and not navigator_info("oracle:exact").senses


def test_factories_make_what_the_names_say():
    scenario = _scenario()
    assert isinstance(make_navigator("oracle:exact", scenario), PathFollower)
    sensing = with_lidar(scenario)
    assert sensing.lidar.beams == 720 and with_lidar(sensing) is sensing
    replan = make_navigator("replan:exact", sensing, scan_period=0.2)
    assert isinstance(replan, ReplanNavigator) and replan.options.scan_period == 0.2
    with pytest.raises(NavigatorError, match="replan:exact: unknown option 'colour'"):
        make_navigator("replan:exact", sensing, colour="red")
    with pytest.raises(NavigatorError, match="dwa: unknown option 'colour'"):
        make_navigator("dwa", sensing, colour="red")
    with pytest.raises(NavigatorError, match="oracle:exact: takes no options"):
        make_navigator("oracle:exact", scenario, speed=1)


def test_an_oracle_navigator_is_the_run_of_its_method():
    scenario = _scenario()
    by_name = run(scenario, navigator="oracle:exact").to_json()
    by_method = run(scenario, "exact").to_json()
    for document in (by_name, by_method):
        for key in ("wall_time", "realtime_factor", "plan_time_s", "cycle_time_mean",
                    "cycle_time_p99", "cycle_time_max", "versions"):  # fmt: skip
            document.pop(key)
    assert by_name == by_method and by_name["navigator"] == "oracle:exact"


def test_a_plugin_navigator_drives_and_is_named(plugins, tmp_path):
    info = navigator_info("t:straight")
    assert info.origin.startswith("plugin t:straight = navplug:straight from navplug 0.1")
    assert "t:straight" in navigator_names()
    result = run(_scenario(lidar=True), navigator="t:straight", navigator_options={"speed": 6})
    assert result.navigator == "t:straight" and result.method == "t:straight"
    assert result.navigator_options == (("speed", 6),)
    assert result.status == "arrived" or result.driven_length > 0.5
    assert result.replans is None and result.map_error is None
    assert result.cycle_time_mean is not None and result.warnings == ()


def test_the_command_line_runs_a_plugin(plugins, tmp_path, scenario_file, capsys):
    path = scenario_file()
    out = tmp_path / "run.json"
    code = main(["run", str(path), "--navigator", "t:straight", "--out", str(out)])
    assert code in (ExitCode.OK, ExitCode.FAILURE)
    document = json.loads(out.read_text())
    assert document["navigator"] == "t:straight"


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("t:broken", r"navigator 't:broken' \(plugin t:broken = navplug:broken from navplug "
                     r"0.1\) raised RuntimeError: no wheels"),
        ("t:nothing", r"navigator 't:nothing' .* returned a int, not a navigator"),
        ("t:constant", r"navigator 't:constant' .* is a int, not a factory"),
        ("t:missing", r"navigator 't:missing' .* cannot be loaded: ModuleNotFoundError"),
    ],
)  # fmt: skip
def test_a_broken_plugin_fails_with_its_own_name(plugins, name, message):
    with pytest.raises(NavigatorPluginError, match=message):
        make_navigator(name, with_lidar(_scenario()))


def test_the_command_line_names_a_broken_plugin(plugins, scenario_file, capsys):
    code = main(["run", str(scenario_file()), "--navigator", "t:broken"])
    assert code == ExitCode.BAD_INPUT
    assert "navigator 't:broken'" in capsys.readouterr().err
