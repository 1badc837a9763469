"""Scenario files (TOML): one schema table drives their validation, the README table and
``testbed schema``.

A scenario is a disk robot and its goal, the planner's settings, circular obstacles and the
simulation's settings, all in SI units (metres, seconds, radians). The package is split by
job: `specs` (the value types), `schema` (the table of keys), `load` (reading a file) and
`write` (writing one).
"""

from sim.core.scenario.load import (
    builtin_scenarios,
    load_scenario,
    parse_override,
    parse_scenario,
)
from sim.core.scenario.schema import (
    FIELDS,
    ROBOT_MODEL_NAMES,
    SECTIONS,
    Field,
    FieldKind,
    Limit,
    Section,
)
from sim.core.scenario.specs import (
    CompareSpec,
    FieldSpec,
    GoalSpec,
    LidarSpec,
    MetricSpec,
    ObstacleSpec,
    PlannerSpec,
    RobotSpec,
    Scenario,
    ScenarioError,
    SimSpec,
)
from sim.core.scenario.values import Point
from sim.core.scenario.write import scenario_toml

__all__ = [
    "FIELDS",
    "ROBOT_MODEL_NAMES",
    "SECTIONS",
    "CompareSpec",
    "Field",
    "FieldKind",
    "FieldSpec",
    "GoalSpec",
    "LidarSpec",
    "Limit",
    "MetricSpec",
    "ObstacleSpec",
    "PlannerSpec",
    "Point",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "Section",
    "SimSpec",
    "builtin_scenarios",
    "load_scenario",
    "parse_override",
    "parse_scenario",
    "scenario_toml",
]

# The error is named where users import it from, in tracebacks.
ScenarioError.__module__ = __name__
