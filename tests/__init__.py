"""The test suite, laid out like the packages it tests: planner/, sim/core, sim/experiments,
sim/media and sim/cli."""

from pathlib import Path

#: The repository's root folder, and the paper's scenarios in it.
ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "paper"


def __getattr__(name: str):
    # Imported on first use, so that the planner's tests load no simulation module.
    if name == "StepLog":
        from tests.recording import StepLog

        return StepLog
    raise AttributeError(name)
