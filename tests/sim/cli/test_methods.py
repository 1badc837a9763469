"""``testbed methods`` and ``testbed schema --methods``: every method listed with its origin,
corners and options; a broken plugin listed with its error."""

from __future__ import annotations

import json

from sim.cli import main
from sim.cli._common import ExitCode
from tests.plugins import plugins_on_path, write_distribution


def test_every_method_is_listed_with_its_origin_corners_and_options(capsys):
    assert main(["methods"]) == ExitCode.OK
    out = capsys.readouterr().out
    for name in ("tangent-graph", "shortest-distance", "exact", "ompl:BITstar"):
        assert f"\n{name} " in f"\n{out}"
    assert "from: built-in; corners: none" in out
    assert "options: turn_radius=0.3, max_nodes=20000" in out
    assert "from: bundled, needs the [ompl] extra; corners: stop-and-turn" in out


def test_one_method_is_described_option_by_option(capsys):
    assert main(["methods", "ompl:RRTConnect"]) == ExitCode.OK
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "ompl:RRTConnect: OMPL's RRT-Connect (geometric, R²)"
    assert "corners: stop-and-turn" in lines
    assert any(line.startswith("  time_limit (default 1.0): Planning time [s]") for line in lines)
    assert any(line.startswith("  fillet (default False): Round each corner off") for line in lines)


def test_an_unknown_method_is_refused(capsys):
    assert main(["methods", "ompl:RRT*"]) == ExitCode.BAD_INPUT
    assert "unknown method 'ompl:RRT*'" in capsys.readouterr().err


def test_a_broken_plugin_is_listed_with_its_error(tmp_path, capsys):
    folder = write_distribution(
        tmp_path, "broken_planner", "raise ImportError('needs libfoo')\n",
        {"broken:one": "broken_planner:solve"},
    )  # fmt: skip
    with plugins_on_path(folder):
        assert main(["methods", "--json"]) == ExitCode.OK
        entries = {entry["name"]: entry for entry in json.loads(capsys.readouterr().out)}
        assert "cannot be loaded: ImportError: needs libfoo" in entries["broken:one"]["error"]
        assert entries["exact"]["origin"] == "built-in"
        assert main(["methods", "broken:one"]) == ExitCode.BAD_INPUT
        assert capsys.readouterr().err.count("\n") == 1


def test_the_schema_lists_each_methods_options(capsys):
    assert main(["schema", "--methods"]) == ExitCode.OK
    rows = capsys.readouterr().out.splitlines()
    assert rows[0] == "| Method | Option | Default | Description |"
    assert any(
        row.startswith("| `ompl:BITstar` | `planner.seed` | `1` | Seed of OMPL") for row in rows
    )
    assert any(
        row.startswith("| `shortest-distance` | `planner.turn_radius` | `0.3` |") for row in rows
    )
