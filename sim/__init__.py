"""The PyBullet half of the testbed: worlds, the robot, its controller, runs and their tools.

``sim.run(scenario)`` plans and drives one scenario and returns a `RunResult`; the names are
imported on first use, so that ``import sim`` (and the CLI's start-up) stays free of pybullet.

>>> import sim
>>> sorted(sim.STATUSES)
['arrived', 'collided', 'no_path', 'timeout']
>>> (sim.scenarios / "paper" / "shortest_path.toml").is_file()
True
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "STATUSES",
    "RunResult",
    "RunStatus",
    "Scenario",
    "World",
    "load_scenario",
    "run",
    "scenarios",
]

_HOME = {
    "STATUSES": "sim.core.status",
    "RunStatus": "sim.core.status",
    "RunResult": "sim.core.runner",
    "run": "sim.core.runner",
    "World": "sim.core.world",
    "Scenario": "sim.core.scenario",
    "load_scenario": "sim.core.scenario",
}


def __getattr__(name: str) -> Any:
    if name == "scenarios":
        # The folder of the bundled scenarios: sim.scenarios / "paper" / "shortest_path.toml"
        return importlib.import_module("sim.core.scenario").builtin_scenarios()
    try:
        module = _HOME[name]
    except KeyError:
        raise AttributeError(f"module 'sim' has no attribute {name!r}") from None
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(__all__)
