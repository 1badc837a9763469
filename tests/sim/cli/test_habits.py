"""The command line's habits: progress bars only on a terminal, tables that fit 100 columns
(``--wide`` for all), folders made for outputs, a hint where a command is run from the wrong
folder, and numbers in files written as the shortest decimal of their float."""

from __future__ import annotations

import io
import json
import tomllib
from decimal import Decimal

import pytest

from sim.cli import main
from sim.experiments.challenge import BarnSummary
from sim.experiments.challenge import summary_table as barn_table
from sim.experiments.sweep import MethodSummary, summary_table
from sim.experiments.worlds.generate import CellularSpec

SMALL_FLAGS = ["--generate", "2", "--seed", "11", "--disks", "1", "3", "--radius", "0.1", "0.2",
               "--field", "1.6"]  # fmt: skip


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _sweep(tmp_path, *extra) -> int:
    out = tmp_path / "results.jsonl"
    return main(["sweep", *SMALL_FLAGS, "--workers", "1", "--out", str(out), *extra])


def test_a_sweep_draws_no_progress_bar_where_stderr_is_not_a_terminal(tmp_path, capsys):
    assert _sweep(tmp_path) == 0
    captured = capsys.readouterr()
    assert "\r" not in captured.err and "sweep:" not in captured.err
    assert "\r" not in captured.out


def test_a_sweep_draws_its_progress_bar_on_a_terminal(tmp_path, capsys, monkeypatch):
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert _sweep(tmp_path) == 0
    assert "\r" in terminal.getvalue() and "2/2" in terminal.getvalue()
    monkeypatch.undo()
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert _sweep(tmp_path / "again", "--no-progress") == 0
    assert terminal.getvalue() == ""


def _summaries(labels, metric=0.25):
    return [
        MethodSummary(
            label,
            12,
            {"arrived": 9, "collided": 2, "timeout": 1},
            3,
            5.5,
            5.25,
            9.0,
            1.125,
            1.5,
            0.0123,
            0.0456,
            metric,
        )
        for label in labels
    ]


_LONG = ["replan:shortest-distance · turtlebot3_burger 0.22 m/s", "exact · jackal 2 m/s"]


@pytest.mark.parametrize("labels", [["exact", "tangent-graph"], _LONG], ids=["short", "long"])
def test_the_sweep_summary_fits_100_characters_and_names_what_it_left_out(labels):
    table = summary_table(_summaries(labels)).splitlines()
    assert max(map(len, table)) <= 100
    rows = [line for line in table if line.startswith(tuple(labels))]
    assert len(rows) == len(labels)
    # What stays longest: the runs, the success rate, collisions, timeouts and the metric.
    for row, label in zip(rows, labels, strict=True):
        cells = row[len(label) :].split()
        assert cells[:1] == ["12"] and "75.0%" in cells and "0.250" in cells
    assert " ".join(table[-2:]).endswith("--wide shows them")


def test_the_wide_sweep_summary_has_every_column():
    table = summary_table(_summaries(_LONG), width=None).splitlines()
    assert len(table) == 4 and max(map(len, table)) > 100
    assert table[1].split()[1:] == [
        "runs", "arrived", "collided", "timeout", "no_path", "error", "success", "contacts",
        "mean", "median", "p95", "mean", "max", "median", "p95", "metric",
    ]  # fmt: skip
    cells = table[3].split()[-16:]
    assert cells == ["12", "9", "2", "1", "0", "0", "75.0%", "3", "5.500", "5.250", "9.000",
                     "1.125", "1.500", "12.3", "45.6", "0.250"]  # fmt: skip


def test_the_sweep_command_prints_every_column_with_wide(tmp_path, capsys):
    assert _sweep(tmp_path, "--wide") == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2].split()[:9] == ["method", "runs", "arrived", "collided", "timeout", "no_path",
                                  "error", "success", "contacts"]  # fmt: skip
    records = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    arrived = sum(r["status"] == "arrived" for r in records)
    assert out[3].split()[1:3] == [str(len(records)), str(arrived)]
    assert not any("--wide shows them" in line for line in out)


def test_the_barn_summary_fits_100_characters_and_keeps_the_robot_and_its_speed():
    rows = [
        BarnSummary("turtlebot3_burger", "oracle:shortest-distance", 0.22, 2022, 300, 300,
                    0.9, 0.05, 0.05, 8.125, 0.3012),
        BarnSummary("jackal", "oracle:exact", 2.0, 2024, 300, 300, 0.5, 0.25, 0.25, 9.5, 0.25),
    ]  # fmt: skip
    table = barn_table(rows).splitlines()
    assert max(map(len, table)) <= 100
    assert table[2].split()[:3] == ["turtlebot3_burger", "oracle:shortest-distance", "0.22"]
    assert table[2].split()[-5:] == ["0.900", "0.050", "0.050", "8.12", "0.3012"]
    wide = barn_table(rows, width=None).splitlines()
    assert len(wide[1].split()) == 12  # "time [s]" is two words
    assert wide[3].split()[:6] == ["jackal", "oracle:exact", "2", "2024", "300", "300"]


def test_regress_outside_the_repository_suggests_builtin(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["regress"]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1
    assert error.startswith("testbed: scenarios/: no such folder here;")
    assert "give --builtin to check the scenarios bundled with the package" in error


def test_a_barn_like_world_s_file_holds_the_decimals_of_its_cells():
    spec = CellularSpec(seed=5)
    text = spec.toml(0)
    assert "99999" not in text and "00000000" not in text
    document = tomllib.loads(text)
    cell = Decimal(str(spec.cell))
    for obstacle in document["obstacles"]:
        x, y = obstacle["center"]
        # Column k's centre is (k + 1/2) cell, row j's margin + (j + 1/2) cell, in decimals.
        k = round(x / spec.cell - 0.5)
        j = round((y - spec.margin) / spec.cell - 0.5)
        assert repr(x) == f"{(k + Decimal('0.5')) * cell:f}".rstrip("0")
        assert repr(y) == f"{Decimal(str(spec.margin)) + (j + Decimal('0.5')) * cell:f}".rstrip("0")
    assert document["field"]["bounds"][2:] == [4.5, 6.5]
