"""Plugins for tests: a distribution written into a folder on ``sys.path``, with a module and
entry points in the group ``diffbot_testbed.planners`` (or another, such as
``diffbot_testbed.navigators``), as pip would leave it."""

from __future__ import annotations

import sys
import textwrap
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from planner import registry


def forget_plugins() -> None:
    """Drop the registries' cached entry points and loaded methods and navigators (the
    navigators' only if loaded: the planner's tests import no simulation module)."""
    registry._plugins.cache_clear()
    registry.method_info.cache_clear()
    navigators = sys.modules.get("sim.core.navigators")
    if navigators is not None:
        navigators._plugins.cache_clear()
        navigators.navigator_info.cache_clear()


def write_distribution(
    folder: Path,
    name: str,
    module_source: str,
    entry_points: Mapping[str, str],
    group: str = registry.ENTRY_POINT_GROUP,
) -> Path:
    """Write module `name` and a ``NAME-0.1.dist-info`` with `entry_points` in `group` into
    `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.py").write_text(textwrap.dedent(module_source))
    info = folder / f"{name}-0.1.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    lines = [f"[{group}]"]
    lines += [f"{key} = {value}" for key, value in entry_points.items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    return folder


@contextmanager
def plugins_on_path(folder: Path) -> Iterator[None]:
    """Put `folder` on ``sys.path`` with the registry's caches cleared, and undo both."""
    sys.path.insert(0, str(folder))
    forget_plugins()
    try:
        yield
    finally:
        sys.path.remove(str(folder))
        for module in [m for m, v in sys.modules.items() if _loaded_from(v, folder)]:
            del sys.modules[module]
        forget_plugins()


def _loaded_from(module, folder: Path) -> bool:
    path = getattr(module, "__file__", None)
    return path is not None and Path(path).is_relative_to(folder)
