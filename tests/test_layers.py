"""The import contracts of pyproject.toml hold, and break when a forbidden import is added."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests import ROOT

_LINT = (
    "import sys; from importlinter.cli import lint_imports; sys.exit(lint_imports(no_logo=True))"
)


def _lint(root: Path) -> subprocess.CompletedProcess[str]:
    """Run import-linter on the packages under `root`, with `root`'s pyproject.toml."""
    return subprocess.run(
        [sys.executable, "-c", _LINT],
        cwd=root,
        env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_the_layers_hold():
    result = _lint(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 kept, 0 broken" in result.stdout


@pytest.fixture(scope="module")
def tree_copy(tmp_path_factory) -> Path:
    """The packages and pyproject.toml copied, so that a test may add an import to them."""
    root = tmp_path_factory.mktemp("tree")
    for package in ("planner", "sim"):
        shutil.copytree(
            ROOT / package, root / package, ignore=shutil.ignore_patterns("__pycache__")
        )
    shutil.copy(ROOT / "pyproject.toml", root)
    return root


@pytest.mark.parametrize(
    ("module", "statement", "contract"),
    [
        ("planner/geometry.py", "import sim.core.scenario", "planner knows nothing"),
        ("planner/dda.py", "import pybullet", "planner knows nothing"),
        ("sim/core/output.py", "import sim.cli._common", "sim imports only downward"),
        ("sim/core/runner.py", "from sim.media import video", "sim imports only downward"),
        ("sim/media/figures.py", "import sim.experiments.compare", "sim imports only downward"),
        ("sim/experiments/regress.py", "from sim.cli import main", "sim imports only downward"),
    ],
)
def test_a_forbidden_import_breaks_a_contract(tree_copy, module, statement, contract):
    path = tree_copy / module
    original = path.read_text()
    path.write_text(f"{original}\n{statement}\n")
    try:
        result = _lint(tree_copy)
    finally:
        path.write_text(original)
    assert result.returncode == 1, result.stdout
    assert f"{contract}" in result.stdout and "BROKEN" in result.stdout
    assert "1 broken" in result.stdout


def test_no_library_module_imports_the_command_line():
    """Only sim/cli itself and the ``python -m sim`` entry point may import sim.cli."""
    offenders = [
        path.relative_to(ROOT).as_posix()
        for path in (ROOT / "sim").rglob("*.py")
        if "cli" not in path.relative_to(ROOT / "sim").parts[:1]
        and path.name != "__main__.py"
        and ("sim.cli" in path.read_text())
    ]
    assert offenders == []
