"""What pytest collects across the repository: the doctests of a module whose optional
dependency is not installed are left out, not collection errors."""

import importlib.util

#: Modules that import an optional extra at import time, by the module they need.
_NEEDS = {"sim/gym/env.py": "gymnasium"}

collect_ignore = [
    path for path, module in _NEEDS.items() if importlib.util.find_spec(module) is None
]
