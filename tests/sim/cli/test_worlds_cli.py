"""The world commands end to end: import, world generate, report and regress --builtin."""

from __future__ import annotations

import json
import re
import shutil
import sqlite3

import pytest

from sim.cli import main
from sim.cli._common import ExitCode
from sim.core.scenario import load_scenario
from tests import ROOT

BARN = ROOT / "tests" / "data" / "barn"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err.strip()


def test_import_writes_one_scenario_per_world_with_every_cylinder(tmp_path, capsys):
    for name in ("world_0.world", "path_0.npy", "world_49.world", "path_49.npy"):
        shutil.copy(BARN / name, tmp_path)
    out = tmp_path / "scenarios"
    assert main(["import", str(tmp_path), "--out", str(out), "--barn"]) == ExitCode.OK
    assert sorted(p.name for p in out.iterdir()) == ["world_0.toml", "world_49.toml"]
    for stem in ("world_0", "world_49"):
        scenario = load_scenario(out / f"{stem}.toml")
        # Each cylinder's <cylinder> element stands twice: in its collision and its visual.
        cylinders = len(re.findall("<cylinder>", (tmp_path / f"{stem}.world").read_text())) // 2
        assert len(scenario.obstacles) == cylinders > 100
        assert scenario.robot.start == (-2.25, 3.0) and scenario.goal.position == (-2.25, 13.0)


def test_import_of_a_dynamic_world_is_refused_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "scenarios"
    code = main(["import", str(BARN / "dynabarn_world_0.world"), "--out", str(out), "--barn"])
    assert code == ExitCode.BAD_INPUT
    assert "moving obstacles" in _one_line(capsys)
    assert not out.exists() or not any(out.iterdir())


def test_world_generate_writes_a_world_that_runs_again(tmp_path, capsys):
    random_world = tmp_path / "random.toml"
    argv = ["world", "generate", "random", "--seed", "3", "--index", "2", "--out"]
    assert main([*argv, str(random_world)]) == ExitCode.OK
    first = load_scenario(random_world)
    assert capsys.readouterr().out == f"wrote {first.name} to {random_world}\n"
    assert first.name.endswith("-s3-00002")
    assert main([*argv, str(tmp_path / "again.toml")]) == ExitCode.OK
    assert load_scenario(tmp_path / "again.toml").obstacles == first.obstacles
    barn_world = tmp_path / "barn.toml"
    assert main(["world", "generate", "barn", "--seed", "1", "--out", str(barn_world)]) == 0
    scenario = load_scenario(barn_world)
    assert scenario.field.bounds is not None and len(scenario.obstacles) > 10
    assert main(["plan", str(barn_world), "--method", "exact"]) == ExitCode.OK


def test_world_generate_from_results_names_a_missing_world(tmp_path, capsys):
    results = tmp_path / "results.jsonl"
    record = {"id": "w#exact", "world": "w", "method": "exact", "status": "arrived"}
    results.write_text(json.dumps(record) + "\n")
    code = main(["world", "generate", "--from", str(results), "--world", "nope", "--out",
                 str(tmp_path / "w.toml")])  # fmt: skip
    assert code == ExitCode.BAD_INPUT
    assert "no generated world named 'nope'" in _one_line(capsys)
    assert not (tmp_path / "w.toml").exists()


@pytest.fixture(scope="module")
def sweep_results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    results = folder / "results.jsonl"
    argv = ["sweep", "--generate", "2", "--seed", "4", "--disks", "3", "5", "-j", "1",
            "--no-progress", "--method", "all", "--out", str(results)]  # fmt: skip
    assert main(argv) == ExitCode.OK
    return results


def test_report_writes_html_csv_and_a_planner_arena_database(sweep_results, tmp_path, capsys):
    html, db = tmp_path / "report.html", tmp_path / "arena.db"
    code = main(["report", str(sweep_results), "--out", str(html), "--planner-arena", str(db)])
    assert code == ExitCode.OK
    runs = sum(1 for line in sweep_results.read_text().splitlines() if line.strip())
    assert runs == 6
    text = html.read_text()
    assert "<html" in text and "http://" not in text and "https://" not in text
    assert len(html.with_suffix(".csv").read_text().splitlines()) == runs + 1
    with sqlite3.connect(db) as connection:
        assert connection.execute("select count(*) from runs").fetchone() == (runs,)
    assert f"wrote {runs} runs to {db}" in capsys.readouterr().out


def test_report_without_an_output_is_bad_input(sweep_results, capsys):
    assert main(["report", str(sweep_results)]) == ExitCode.BAD_INPUT
    assert "give --out" in _one_line(capsys)


def test_regress_builtin_runs_from_any_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["regress", "--builtin", "paper/shortest_path.toml"]) == ExitCode.OK
    out = capsys.readouterr().out
    assert "paper/shortest_path.toml" in out
    assert "OK: 1 run, no regression" in out
