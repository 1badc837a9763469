"""Fixtures shared by every test folder; the hypothesis strategies are in `tests.strategies`."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

#: The smallest scenario that plans and drives: one obstacle between start and goal.
SMALL_SCENARIO = """\
name = "small"

[robot]
start = [0.0, 0.0]
heading = 0.0
speed = 0.5

[goal]
position = [2.0, 0.0]
tolerance = 0.05

[planner]
method = "exact"
clearance = 0.05

[[obstacles]]
center = [1.0, 0.05]
radius = 0.2

[sim]
max_time = 20.0
"""


@pytest.fixture
def scenario_file(tmp_path: Path) -> Callable[..., Path]:
    """Write a scenario file into the test's folder: ``scenario_file(text=SMALL, name=...)``.

    The text is dedented, so a test may indent it; the default is `SMALL_SCENARIO`.
    """

    def write(text: str = SMALL_SCENARIO, name: str = "world.toml") -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
        return path

    return write
