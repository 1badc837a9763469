"""The method registry: built-ins, plugins found through entry points, their options, their
errors, and the trivial tree of a plugin that gives only a trajectory."""

from __future__ import annotations

import importlib.metadata
import math
import sys

import pytest

import planner
from planner import Disk, Line, Problem, Trajectory, registry
from tests.plugins import plugins_on_path, write_distribution

PLUGIN_SOURCE = """
    from dataclasses import dataclass

    import networkx as nx

    import planner

    CALLS = []

    def straight(problem, speed_up=1.0):
        '''The straight line to the goal.'''
        CALLS.append(speed_up)
        return planner.Trajectory([planner.Line(problem.start, problem.goal)])

    def needs(problem, *, width):
        return None

    def anything(problem, **options):
        CALLS.append(options)
        return None

    def raises(problem):
        raise RuntimeError("boom\\non two lines")

    def wrong(problem):
        return [problem.start, problem.goal]

    @dataclass(frozen=True)
    class DetourOptions:
        height: float = 1.0

        def __post_init__(self):
            if self.height <= 0:
                raise planner.PlannerError(f"must be > 0, got {self.height}", "height")

    def _detour(problem, options):
        (x0, y0), (x1, y1) = problem.start, problem.goal
        middle = ((x0 + x1) / 2, (y0 + y1) / 2 + options.height)
        path = planner.Trajectory([planner.Line(problem.start, middle),
                                   planner.Line(middle, problem.goal)])
        graph = nx.DiGraph()
        graph.add_nodes_from([(0, {"pos": problem.start}), (1, {"pos": problem.goal})])
        return path, planner.SearchTree(graph, paths=7)

    DETOUR = planner.Method(_detour, DetourOptions, corners="stop-and-turn")
    NUMBER = 3
"""

ENTRY_POINTS = {
    "t:straight": "fake_planners:straight",
    "t:needs": "fake_planners:needs",
    "t:anything": "fake_planners:anything",
    "t:raises": "fake_planners:raises",
    "t:wrong": "fake_planners:wrong",
    "t:detour": "fake_planners:DETOUR",
    "t:number": "fake_planners:NUMBER",
    "t:missing": "no_such_module:solve",
}

PROBLEM = Problem((0.0, 0.0), (4.0, 0.0), (Disk((2.0, 0.0), 0.5),), inflation=0.1)
OPEN = Problem((0.0, 0.0), (4.0, 0.0), (Disk((2.0, 3.0), 0.5),), inflation=0.1)


@pytest.fixture
def fake(tmp_path):
    folder = write_distribution(tmp_path / "site", "fake_planners", PLUGIN_SOURCE, ENTRY_POINTS)
    with plugins_on_path(folder):
        yield


def test_the_builtins_come_first_and_keep_their_table():
    assert planner.METHODS == ("tangent-graph", "shortest-distance", "exact")
    assert planner.methods()[:3] == planner.METHODS
    assert {f"ompl:{n}" for n in ("RRTstar", "BITstar", "PRMstar")} <= set(planner.methods())
    assert planner.method_options("shortest-distance")["turn_radius"] > 0
    for name in planner.METHODS:
        assert registry.method_info(name).origin == "built-in"


def test_plugins_are_listed_by_name_without_being_imported(fake):
    names = planner.methods()
    plugins = [n for n in names if n.startswith("t:")]
    assert plugins == sorted(ENTRY_POINTS)
    assert "fake_planners" not in sys.modules
    assert "t:missing" in names  # listed; it fails only when used


def test_entry_points_are_read_once(fake, monkeypatch):
    calls = []
    real = importlib.metadata.entry_points

    def counting(**kwargs):
        calls.append(kwargs)
        return real(**kwargs)

    monkeypatch.setattr(importlib.metadata, "entry_points", counting)
    registry._plugins.cache_clear()
    for _ in range(3):
        planner.methods()
        planner.plan(OPEN, "t:straight")
    assert calls == [{"group": registry.ENTRY_POINT_GROUP}]


def test_a_bare_callable_plans_with_a_trivial_tree(fake):
    result = planner.plan(OPEN, "t:straight", speed_up=2.0)
    module = sys.modules["fake_planners"]
    assert module.CALLS[-1] == 2.0
    assert result.found and result.method == "t:straight"
    assert result.length == pytest.approx(4.0)
    assert result.tree.counts() == {"paths": 1, "nodes": 2, "edges": 1}
    assert result.options == {"speed_up": 2.0}
    origin = registry.method_info("t:straight").origin
    assert origin == "plugin t:straight = fake_planners:straight from fake_planners 0.1"


def test_a_builtins_option_is_ignored_and_any_other_refused(fake):
    assert planner.plan(OPEN, "t:straight", turn_radius=0.4).options == {"speed_up": 1.0}
    with pytest.raises(planner.PluginError, match=r"'t:straight' takes no option 'colour'"):
        planner.plan(OPEN, "t:straight", colour="red")
    with pytest.raises(planner.PluginError, match="needs the option 'width'"):
        planner.plan(OPEN, "t:needs")
    assert planner.method_options("t:needs") == {"width": registry.REQUIRED}


def test_a_callable_with_keyword_options_gets_those_no_builtin_takes(fake):
    result = planner.plan(OPEN, "t:anything", colour="red", turn_radius=0.4)
    assert sys.modules["fake_planners"].CALLS[-1] == {"colour": "red"}
    assert result.status is planner.PlanStatus.NO_PATH
    assert result.tree.counts() == {"paths": 0, "nodes": 1, "edges": 0}


@pytest.mark.parametrize(
    ("method", "message"),
    [
        ("t:raises", "method 't:raises' raised RuntimeError: boom on two lines"),
        ("t:wrong", "method 't:wrong' returned a list; expected a planner.Trajectory"),
        ("t:number", "is a int, not a callable f(problem, **options) or a planner.Method"),
        ("t:missing", "method 't:missing' (plugin t:missing = no_such_module:solve from "
         "fake_planners 0.1) cannot be loaded: ModuleNotFoundError: No module named "
         "'no_such_module'"),
    ],
)  # fmt: skip
def test_a_failing_plugin_is_one_line_naming_it(fake, method, message):
    with pytest.raises(planner.PluginError) as caught:
        planner.plan(OPEN, method)
    text = str(caught.value)
    assert message in text
    assert "\n" not in text


def test_a_rich_method_validates_its_options_and_gives_its_tree(fake):
    assert planner.method_options("t:detour") == {"height": 1.0, "fillet": False}
    result = planner.plan(OPEN, "t:detour", height=0.5)
    assert result.tree.paths == 7
    assert not result.trajectory.is_g1()
    assert result.options == {"height": 0.5, "fillet": False}
    with pytest.raises(planner.PluginError, match=r"height: must be > 0, got -1 \(method 't:det"):
        planner.plan(OPEN, "t:detour", height=-1)
    assert planner.check_options("t:detour", height=2.0) == {"height": 2.0, "fillet": False}


def test_the_fillet_option_rounds_a_declared_corner_off(fake):
    sharp = planner.plan(OPEN, "t:detour", height=0.5)
    rounded = planner.plan(OPEN, "t:detour", height=0.5, fillet=True)
    assert rounded.trajectory.is_g1()
    assert rounded.options["fillet"] is True
    assert rounded.length < sharp.length
    assert planner.check_trajectory(OPEN, rounded.trajectory, 1e-6) == []


def test_two_distributions_with_one_name_are_an_error_when_used(tmp_path):
    first = write_distribution(
        tmp_path / "a", "first", "def f(problem): pass\n", {"t:x": "first:f"}
    )
    second = write_distribution(
        tmp_path / "b", "second", "def f(problem): pass\n", {"t:x": "second:f"}
    )
    with plugins_on_path(first), plugins_on_path(second):
        assert "t:x" in planner.methods()
        with pytest.raises(planner.PluginError, match="'t:x' is registered twice"):
            planner.plan(OPEN, "t:x")


def test_unknown_methods_and_options_of_builtins_are_refused_as_before():
    with pytest.raises(planner.UnknownMethodError, match="unknown method 'astar'; choose one of"):
        planner.plan(PROBLEM, "astar")
    with pytest.raises(planner.PlannerError, match="unknown option 'colour'"):
        planner.plan(PROBLEM, "exact", colour="red")
    # One scenario's options work with every built-in method.
    assert planner.plan(PROBLEM, "exact", turn_radius=0.2).found


def test_a_hand_made_plan_has_a_chain_for_a_tree():
    path = Trajectory([Line((0, 0), (2, 0)), Line((2, 0), (4, 0))])
    made = planner.plan_from_trajectory(OPEN, path)
    assert made.method == "hand-made" and made.found
    graph = made.tree.graph
    assert [graph.nodes[n]["pos"] for n in graph.nodes] == [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0)]
    assert sum(graph.edges[e]["length"] for e in graph.edges) == pytest.approx(path.length)
    assert math.isinf(planner.plan_from_trajectory(OPEN, None).length)
