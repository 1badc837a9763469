"""docs/architecture.md stays true: every file and folder it names exists, and every dotted
name it gives (``sim.core.runner.drive``) imports."""

from __future__ import annotations

import importlib
import re

import pytest

from sim.data import FOLDERS
from tests import ROOT

DOC = (ROOT / "docs" / "architecture.md").read_text()
# `sim/core/loop.py`, `assets/`, ... inside backticks, and the layout block's first column.
PATHS = sorted(
    set(re.findall(r"`((?:planner|sim|assets|scenarios|tests|benchmarks|docs)/[\w/.]*)`", DOC))
    | set(re.findall(r"^((?:planner|sim)/[\w/.]*)\s", DOC, re.M))
)
DOTTED = sorted(set(re.findall(r"`((?:planner|sim)\.[\w.]+)", DOC)))


def test_the_document_names_files_and_names():
    assert len(PATHS) >= 15 and len(DOTTED) >= 5


@pytest.mark.parametrize("path", PATHS)
def test_every_file_it_names_exists(path):
    # The wheel installs a data folder as sim/data/NAME; a checkout has it as NAME/.
    for name in FOLDERS:
        path = path.replace(f"sim/data/{name}/", f"{name}/")
    assert (ROOT / path).exists(), path


@pytest.mark.parametrize("name", DOTTED)
def test_every_dotted_name_it_gives_imports(name):
    parts = name.split(".")
    for split in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:split]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[split:]:
            target = getattr(target, attribute)
        return
    pytest.fail(f"{name} does not import")
