"""Which versions made a result: the testbed's own, and those of the physics engine, numpy and
Python, which the numbers of a run depend on.

Every run's JSON (`sim.core.runner.RunResult.to_json`, so every line of a sweep), the sweep
report, the Planner Arena database and ``testbed --version`` take them from here. The
testbed's version is its installed distribution's, which is pyproject.toml's ``version``:
the one place it is written.

>>> sorted(versions())
['diffbot-testbed', 'numpy', 'pybullet', 'python']
"""

from __future__ import annotations

import functools
import platform
from collections.abc import Iterable, Mapping
from importlib import metadata
from typing import Any

__all__ = ["DISTRIBUTION", "NOT_INSTALLED", "describe", "made_with", "version", "versions"]

#: The testbed's distribution name.
DISTRIBUTION = "diffbot-testbed"
#: The version given for a distribution that is not installed.
NOT_INSTALLED = "not installed"

# The distributions recorded, the testbed first, in the order they are printed.
_RECORDED = (DISTRIBUTION, "pybullet", "numpy")


@functools.cache
def _found() -> tuple[tuple[str, str], ...]:
    found = []
    for name in _RECORDED:
        try:
            found.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            found.append((name, NOT_INSTALLED))
    return (*found, ("python", platform.python_version()))


def versions() -> dict[str, str]:
    """The versions of the testbed, pybullet, numpy and python in this process, by name.

    Examples
    --------
    >>> versions()["python"] == platform.python_version()
    True
    """
    return dict(_found())


def version() -> str:
    """The testbed's version, as installed (``"not installed"`` when run from an uninstalled
    source tree)."""
    return versions()[DISTRIBUTION]


def describe(found: Mapping[str, str]) -> str:
    """`found` (as `versions` gives it) as one line: the testbed, then the others.

    Examples
    --------
    >>> describe({"diffbot-testbed": "0.1.0", "pybullet": "3.2.7", "numpy": "2.4.6",
    ...           "python": "3.11.7"})
    'diffbot-testbed 0.1.0 (pybullet 3.2.7, numpy 2.4.6, python 3.11.7)'
    """
    others = ", ".join(f"{name} {value}" for name, value in found.items() if name != DISTRIBUTION)
    head = f"{DISTRIBUTION} {found.get(DISTRIBUTION, 'unrecorded')}"
    return f"{head} ({others})" if others else head


def made_with(records: Iterable[Mapping[str, Any]]) -> list[str]:
    """The distinct versions that made `records` (results rows with a ``versions`` key), each
    `describe`d, in the order first met; ``"unrecorded versions"`` for rows without one.

    Examples
    --------
    >>> row = {"versions": {"diffbot-testbed": "0.1.0", "numpy": "2.4.6"}}
    >>> made_with([row, row, {"status": "error"}])
    ['diffbot-testbed 0.1.0 (numpy 2.4.6)', 'unrecorded versions']
    """
    seen: dict[str, None] = {}
    for record in records:
        found = record.get("versions")
        seen[describe(found) if isinstance(found, Mapping) else "unrecorded versions"] = None
    return list(seen)
