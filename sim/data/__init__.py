"""The data the package carries: the robots' URDFs and the bundled scenarios.

Each is a folder at the top of the repository (``assets/``, ``scenarios/``) that the wheel
installs inside this package, as ``sim/data/assets/`` and ``sim/data/scenarios/``
(``package-dir`` in pyproject.toml), so that installing the testbed adds no import package
but `planner` and `sim`. `folder` finds each one in the installed package, or else in the
source checkout this package was imported from (an editable install, or the repository's
root on ``sys.path``).

A new folder of data is named in `FOLDERS` and in pyproject.toml's ``package-dir`` and
``package-data``; a test checks that the three agree and that the wheel carries it.

>>> (folder("assets") / "diffbot.urdf").is_file()
True
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from sim.errors import FailureError

__all__ = ["FOLDERS", "folder"]

#: The folders of data the package carries, each named as at the top of the repository.
FOLDERS: tuple[str, ...] = ("assets", "scenarios")

# The folder that holds `sim`: a source checkout when its pyproject.toml is there too.
_ROOT = Path(__file__).resolve().parents[2]


def folder(name: str) -> Path:
    """The folder of bundled data `name`, found from any working folder.

    Parameters
    ----------
    name : str
        One of `FOLDERS`.

    Returns
    -------
    Path
        The installed ``sim/data/NAME``, or the checkout's ``NAME/`` when running from source.

    Raises
    ------
    ValueError
        If `name` is not one of `FOLDERS`.
    FailureError
        If the folder is in neither place: a broken installation.

    Examples
    --------
    >>> (folder("scenarios") / "paper" / "shortest_path.toml").is_file()
    True
    """
    if name not in FOLDERS:
        raise ValueError(f"no bundled data folder {name!r}; there are {', '.join(FOLDERS)}")
    installed = resources.files(__name__).joinpath(name)
    if installed.is_dir():
        return Path(str(installed))
    checkout = _ROOT / name
    if (_ROOT / "pyproject.toml").is_file() and checkout.is_dir():
        return checkout
    raise FailureError(
        f"the bundled folder {name!r} is missing from {Path(__file__).parent}; "
        "reinstall diffbot-testbed"
    )
