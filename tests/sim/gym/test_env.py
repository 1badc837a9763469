"""The gymnasium environment: gymnasium's own checker on a scenario, a BARN world and generated
worlds; seeded resets; an episode under a policy is that policy's drive, record for record;
terminations read from the physics and the reward's terms found a second way; rendering,
closing, registration and four asynchronous copies."""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
import warnings

import numpy as np
import pytest

from sim.core.runner import run
from sim.core.scenario import parse_scenario
from sim.experiments.sweep import TIMING_KEYS
from sim.experiments.worlds.generate import CellularSpec, WorldSpec
from sim.gym import ENV_ID, GymInputError, run_policy
from tests import ROOT
from tests.sim.gym import AHEAD, WALL, policies

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from sim.gym.env import NavigationEnv  # noqa: E402

GENERATED = {"generator": WorldSpec(seed=5).params()}
CONFIGURATIONS = {
    "scenario": {"world": str(ROOT / "scenarios" / "paper" / "shortest_path.toml"),
                 "lidar": {"beams": 60}},
    "barn": {"world": {"barn": 100}},
    "generated": {"world": GENERATED, "start_jitter": (0.1, 0.2)},
}  # fmt: skip


def _scenario(data, **overrides):
    return parse_scenario(data, f"{data['name']}.toml", overrides or None)


def _episode(env, policy, seed=0):
    """Run one episode of `env` under `policy`; the steps' (reward, info) and the last info."""
    observation, info = env.reset(seed=seed)
    steps = []
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        steps.append((reward, info))
        if terminated or truncated:
            return steps, terminated, truncated


@pytest.mark.parametrize("name", sorted(CONFIGURATIONS))
def test_gymnasiums_checker_passes_without_a_warning(name):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(ENV_ID, render_mode="rgb_array", **CONFIGURATIONS[name])
        check_env(env.unwrapped)
        env.close()
    assert [str(w.message) for w in caught] == []


def test_two_resets_with_one_seed_give_the_same_world_start_and_scan():
    options = {"world": GENERATED, "start_jitter": (0.2, 0.5), "lidar": {"beams": 90}}
    with NavigationEnv(**options) as env, NavigationEnv(**options) as other:
        first, _ = env.reset(seed=11)
        scenario = env.scenario
        after = env.step([0.4, 0.2])[0]
        again, _ = other.reset(seed=11)
        assert other.scenario == scenario
        for key in first:
            assert np.array_equal(first[key], again[key]), key
        stepped = other.step([0.4, 0.2])[0]
        assert all(np.array_equal(after[key], stepped[key]) for key in after)
        different, _ = env.reset(seed=12)
        assert env.scenario.name != scenario.name
        assert env.scenario.robot.start != scenario.robot.start
        assert not np.array_equal(first["scan"], different["scan"])


def test_an_unseeded_reset_draws_the_next_world_of_the_seeded_generator():
    with NavigationEnv(GENERATED) as env, NavigationEnv(GENERATED) as other:
        env.reset(seed=3)
        other.reset(seed=3)
        env.reset()
        other.reset()
        assert env.scenario == other.scenario
        env.reset(options={"world_index": 7})
        assert env.scenario.name == WorldSpec(seed=5).name(7)


@pytest.mark.parametrize(
    ("world", "policy"),
    [(AHEAD, policies.to_goal), (WALL, policies.straight), ({"barn": 0}, policies.straight)],
    ids=["arrives", "collides", "barn-rule"],
)
def test_an_episode_under_a_policy_is_that_policys_drive(world, policy):
    world = _scenario(world) if "name" in world else world
    with NavigationEnv(world, agent="policy:test") as env:
        steps, terminated, truncated = _episode(env, policy, seed=4)
        record = steps[-1][1]["record"]
        scenario = env.scenario
    driven = run_policy(scenario, policy, name="policy:test").to_json()
    assert terminated and not truncated
    same = {key for key in record if key not in TIMING_KEYS}
    assert {key: record[key] for key in same} == {key: driven[key] for key in same}
    assert record["steps"] == driven["steps"] > 0


def test_a_collision_read_from_the_physics_terminates_and_costs_its_penalty():
    weights = {"progress": 2.0, "time": 1.0, "collision": 7.0}
    with NavigationEnv(_scenario(WALL), reward=weights) as env:
        env.reset(seed=0)
        world = env.episode.world
        x, y, _ = world.robot_pose()
        while True:
            before = math.dist((x, y), (2.0, 0.0))
            _, reward, terminated, truncated, info = env.step([0.5, 0.0])
            x, y, _ = world.robot_pose()  # the pose from PyBullet itself
            progress = before - math.dist((x, y), (2.0, 0.0))
            terms = info["reward_terms"]
            assert terms["progress"] == pytest.approx(2.0 * progress, abs=1e-12)
            assert reward == pytest.approx(sum(terms.values()), abs=1e-12)
            if terminated or truncated:
                break
            assert terms["time"] == pytest.approx(-0.1) and terms["collision"] == 0.0
        touching = world.obstacle_contacts()
    assert terminated and not truncated and info["status"] == "collided"
    assert terms["collision"] == -7.0 and terms["arrival"] == 0.0
    assert [c.obstacle for c in touching] == [0] and info["contacts"] == 1
    (contact,) = info["record"]["contacts"]
    assert contact["obstacle"] == 0 and contact["time"] == pytest.approx(info["time"])


def test_arrival_by_the_goal_rule_terminates_with_the_bonus():
    with NavigationEnv(_scenario(AHEAD), reward={"arrival": 4.0}) as env:
        steps, terminated, truncated = _episode(env, policies.to_goal)
    _, info = steps[-1]
    assert terminated and not truncated and info["arrived"] and info["status"] == "arrived"
    assert info["reward_terms"]["arrival"] == 4.0
    assert all(step_info["reward_terms"]["arrival"] == 0.0 for _, step_info in steps[:-1])
    record = info["record"]
    assert 0 < record["arrival_time"] <= info["time"] and record["nav_metric"] is None
    assert record.keys() == run(_scenario(AHEAD)).to_json().keys()


def test_the_time_limit_truncates_and_a_finished_episode_must_be_reset():
    with NavigationEnv(_scenario(AHEAD), max_time=0.45, control_rate=8.0) as env:
        with pytest.raises(gymnasium.error.ResetNeeded, match="no episode"):
            env.step([0.0, 0.0])
        steps, terminated, truncated = _episode(env, policies.still)
        assert truncated and not terminated and steps[-1][1]["status"] == "timeout"
        # 0.45 s at 8 Hz: 30 physics steps a command, the fourth cut at the limit, 108 steps.
        assert [info["steps"] for _, info in steps] == [30, 60, 90, 108]
        with pytest.raises(gymnasium.error.ResetNeeded, match="the episode is over"):
            env.step([0.0, 0.0])


def test_a_step_takes_one_control_period_of_simulated_time():
    with NavigationEnv(_scenario(AHEAD), control_rate=8.0) as env:
        env.reset(seed=0)
        times = [env.step([0.1, 0.0])[4]["time"] for _ in range(3)]
    assert times == pytest.approx([0.125, 0.25, 0.375]) and env.period == 0.125


def test_the_render_is_the_top_view_with_the_robot_drawn():
    with NavigationEnv(_scenario(WALL), render_mode="rgb_array", render_size=(160, 120)) as env:
        env.reset(seed=0)
        first = env.render()
        for _ in range(5):
            env.step([0.5, 0.0])
        later = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    robot = np.all(first == (20, 60, 200), axis=2)  # the overlay's ROBOT_RGB
    assert robot.sum() > 10 and not np.array_equal(first, later)
    with NavigationEnv(_scenario(WALL)) as env:
        env.reset(seed=0)
        assert env.render() is None


def test_close_is_idempotent_and_the_context_manager_releases_the_client():
    with NavigationEnv(_scenario(AHEAD)) as env:
        env.reset(seed=0)
        world = env.episode.world
        client = env.client
        assert client is not None and not world.closed
        env.reset(seed=1)  # a new episode, a new world; the old one is released
        assert world.closed and env.client is not None
        world = env.episode.world
    assert world.closed and env.client is None
    env.close()
    env.close()


def test_the_registered_environment_makes_with_its_defaults():
    spec = gymnasium.spec(ENV_ID)
    assert spec.entry_point == "sim.gym.env:NavigationEnv"
    env = gymnasium.make(ENV_ID)
    assert env.unwrapped.scenario.name == "world_0"  # BARN's first bundled world
    assert env.observation_space["scan"].shape == (720,)
    env.close()


def test_a_fresh_interpreter_makes_the_environment_by_its_module_prefixed_id():
    code = (
        "import gymnasium; "
        "env = gymnasium.make('sim.gym:diffbot_testbed/Navigation-v0', world={'barn': 100}); "
        "observation, info = env.reset(seed=0); print(env.unwrapped.scenario.name, "
        "observation['scan'].shape); env.close()"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["world_100", "(720,)"]


def test_without_gymnasium_the_package_imports_and_the_environment_says_what_to_install():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import sim.gym\n"
        "print(sim.gym.PolicyNavigator.__name__)\n"
        "try:\n    sim.gym.NavigationEnv\n"
        "except sim.gym.GymnasiumMissingError as error:\n    print(error)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "PolicyNavigator" and "pip install '.[gym]'" in lines[1]


def test_the_gym_extra_and_the_test_extra_install_gymnasium_1():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    assert "gymnasium>=1.0" in extras["gym"] and "gymnasium>=1.0" in extras["test"]


def test_four_asynchronous_copies_step_together_as_four_serial_ones():
    options = {"world": GENERATED, "lidar": {"beams": 30}}
    seeds = [1, 2, 3, 4]
    actions = np.array([[0.3, 0.1], [0.5, -0.2], [0.2, 0.0], [0.4, 0.3]], dtype=np.float32)
    make = [lambda: gymnasium.make(ENV_ID, **options) for _ in seeds]
    vector = gymnasium.vector.AsyncVectorEnv(make)
    try:
        observations, _ = vector.reset(seed=seeds)
        for _ in range(3):
            stepped = vector.step(actions)
        clients = vector.get_attr("client")
        processes = {process.pid for process in vector.processes if process.is_alive()}
    finally:
        vector.close()
    assert len(processes) == 4 and all(client is not None for client in clients)
    for k, seed in enumerate(seeds):
        with NavigationEnv(**options) as env:
            alone, _ = env.reset(seed=seed)
            assert np.array_equal(alone["scan"], observations["scan"][k])
            for _ in range(3):
                step = env.step(actions[k])
        assert np.array_equal(step[0]["goal"], stepped[0]["goal"][k]) and step[1] == stepped[1][k]
    assert len({tuple(goal) for goal in observations["goal"]}) == 4  # four different worlds


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"render_mode": "human"}, "render_mode: must be one of rgb_array"),
        ({"start_jitter": (-0.1, 0.0)}, "start_jitter: distance must be finite and >= 0"),
        ({"control_rate": 0}, "control_rate"),
        ({"max_time": -1.0}, "max_time"),
        ({"action_mode": "tank"}, "action_mode"),
        ({"goal_frame": "spherical"}, "goal_frame"),
        ({"world": 3}, "world: must be a Scenario, a scenario file"),
        ({"world": {"barn": 1}}, "BARN world 1 is not in the bundled worlds"),
        ({"world": {"barn": 0, "seed": 1}}, "unknown key 'seed'"),
        ({"world": CellularSpec(seed=1), "reward": {"speed": 1}}, "unknown weight 'speed'"),
    ],
)
def test_options_that_cannot_be_used_are_refused_by_name(options, message):
    with pytest.raises(GymInputError, match=message):
        NavigationEnv(**options)


def test_a_scenario_object_takes_no_overrides_and_one_world_no_index():
    with pytest.raises(GymInputError, match="give ahead's file"):
        NavigationEnv(_scenario(AHEAD), robot="jackal")
    with NavigationEnv(_scenario(AHEAD)) as env:
        with pytest.raises(GymInputError, match="is one world, not a generator"):
            env.reset(options={"world_index": 2})
        with pytest.raises(GymInputError, match=r"unknown \['speed'\]"):
            env.reset(options={"speed": 2})


def test_the_robot_and_the_lidar_options_change_the_world_and_are_recorded():
    with NavigationEnv({"barn": 100}, robot="turtlebot3_burger", lidar={"beams": 33}) as env:
        observation, _ = env.reset(seed=0)
        assert env.scenario.robot.name == "turtlebot3_burger"
        assert observation["scan"].shape == (33,) == env.observation_space["scan"].shape
        assert env.actions.max_speed == pytest.approx(
            env.scenario.robot.geometry.max_wheel_rim_speed
        )
        assert dict(env.scenario.overrides) == {
            "robot.model": "turtlebot3_burger", "sensor.lidar.beams": 33,
        }  # fmt: skip
