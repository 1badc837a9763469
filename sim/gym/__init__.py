"""Learning-based navigation on the testbed's worlds, physics and records.

`NavigationEnv` is a gymnasium environment built on the run loop's own pieces (the world, the
state read from the physics, the lidar, the observers that judge arrival and contacts);
`PolicyNavigator` runs any callable policy as a navigator of that loop, so that the commands
that run navigators run it too.

gymnasium is an optional extra (``pip install '.[gym]'``), imported only by the environment:
`PolicyNavigator`, `run_policy` and the observation and action maps need nothing beyond the
testbed. With gymnasium installed, importing this package registers the environment as
`ENV_ID`, and ``gymnasium.make("sim.gym:diffbot_testbed/Navigation-v0")`` imports it first.
"""

from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING, Any

from sim.errors import FailureError
from sim.gym.interface import (
    ACTION_MODES,
    DEFAULT_CONTROL_RATE,
    GOAL_FRAMES,
    ActionMap,
    GymInputError,
    ObservationMap,
    RewardWeights,
    default_lidar,
)
from sim.gym.policy import PolicyNavigator, PolicyRunner, load_policy, policy_name, run_policy

if TYPE_CHECKING:
    from sim.gym.env import NavigationEnv

__all__ = [
    "ACTION_MODES",
    "DEFAULT_CONTROL_RATE",
    "ENV_ID",
    "GOAL_FRAMES",
    "ActionMap",
    "GymInputError",
    "GymnasiumMissingError",
    "NavigationEnv",
    "ObservationMap",
    "PolicyNavigator",
    "PolicyRunner",
    "RewardWeights",
    "default_lidar",
    "load_policy",
    "policy_name",
    "register_envs",
    "run_policy",
]

#: The environment's id in gymnasium's registry.
ENV_ID = "diffbot_testbed/Navigation-v0"
#: Where gymnasium finds the environment's class.
ENTRY_POINT = "sim.gym.env:NavigationEnv"
_INSTALL = "pip install '.[gym]' (or pip install 'diffbot-testbed[gym]')"


class GymnasiumMissingError(FailureError, ImportError):
    """gymnasium, which the environment needs, is not installed."""


def require_gymnasium() -> Any:
    """The gymnasium module.

    Raises
    ------
    GymnasiumMissingError
        If gymnasium is not installed, with the command that installs it.
    """
    try:
        import gymnasium
    except ImportError as err:
        raise GymnasiumMissingError(
            f"the gymnasium environment needs gymnasium >= 1.0: {_INSTALL}"
        ) from err
    return gymnasium


def register_envs() -> None:
    """Register `NavigationEnv` with gymnasium as `ENV_ID`, once.

    Raises
    ------
    GymnasiumMissingError
        If gymnasium is not installed.
    """
    gymnasium = require_gymnasium()
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT)


def __getattr__(name: str) -> Any:
    if name == "NavigationEnv":
        require_gymnasium()
        from sim.gym.env import NavigationEnv

        return NavigationEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


with contextlib.suppress(GymnasiumMissingError):
    register_envs()
