"""Planning budgets from a scenario file: a cut search says so in the summary, the JSON and
the no-path error."""

from __future__ import annotations

import json

from sim.cli import main
from sim.cli._common import ExitCode

WORLD = """\
[robot]
start = [0, 0]

[goal]
position = [4, 0]

[planner]
{planner}

[[obstacles]]
center = [2, 0]
radius = 0.5

[[obstacles]]
center = [3, 0.8]
radius = 0.3
"""


def test_max_nodes_from_the_file_cuts_the_tree_and_the_summary_says_so(scenario_file, capsys):
    path = scenario_file(WORLD.format(planner='method = "tangent-graph"\nmax_nodes = 3'))
    assert main(["plan", str(path), "--json"]) == ExitCode.OK
    document = json.loads(capsys.readouterr().out)
    assert document["cut"] == "max_nodes 3 reached"
    assert document["tree"]["nodes"] == 3
    assert main(["plan", str(path)]) == ExitCode.OK
    assert capsys.readouterr().out.rstrip().endswith("; search cut: max_nodes 3 reached")


def test_a_time_limit_too_short_for_any_path_is_no_path_naming_the_cut(scenario_file, capsys):
    path = scenario_file(WORLD.format(planner='method = "exact"\ntime_limit = 1e-6'))
    assert main(["plan", str(path)]) == ExitCode.NO_PATH
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.rstrip().endswith("the search was cut: time_limit 1e-06 s reached")


def test_an_invalid_budget_in_the_file_is_one_line_naming_the_key(scenario_file, capsys):
    path = scenario_file(WORLD.format(planner='method = "exact"\nmax_nodes = 0'))
    assert main(["plan", str(path)]) == ExitCode.BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "max_nodes" in err and "Traceback" not in err
