"""A throw-away copy of the repository to mutate, so that the working tree is never touched
and can be edited while a mutation run goes on."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

#: The repository this script belongs to.
ROOT = Path(__file__).resolve().parents[2]


@contextmanager
def repository_copy() -> Iterator[Path]:
    """A temporary copy of the files git knows of (tracked or not ignored), removed after."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    with tempfile.TemporaryDirectory(prefix="mutation-") as folder:
        copy = Path(folder)
        for name in filter(None, (os.fsdecode(entry) for entry in listed)):
            source = ROOT / name
            if source.is_file():
                (copy / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, copy / name)
        yield copy


def pytest_command(tests: Sequence[str]) -> list[str]:
    """The pytest command that runs `tests`, stopping at the first failure."""
    return [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]


def environment(copy: Path) -> dict[str, str]:
    """The environment of a test run in `copy`: its packages first on the path, not the
    installed ones, and no third-party pytest plugins, whose loading doubles the time of a
    short run (the tests need none; hypothesis runs without its plugin)."""
    return {
        **os.environ,
        "PYTHONPATH": str(copy),
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1",
    }
