"""Steps per second of the gymnasium environment against the bare navigator loop, and of four
asynchronous copies.

One episode, run three ways on the same world, by the same policy, at the same control rate:
"navigator" is `sim.core.runner.drive` with the policy as a `PolicyNavigator` (the run loop
with nothing on top); "env" is `NavigationEnv.reset` and `step` until the episode ends;
"gymnasium.make" is the same through the wrappers `gymnasium.make` adds (order enforcing,
the passive checker). The navigator drives the episode's own scenario (its lidar seed as the
environment drew it), so all three take the same physics steps; each time covers building
the world, the loop and the record. Best of `--repeat` interleaved runs: other load on the
machine only ever slows a run down.

Then `gymnasium.vector.AsyncVectorEnv` with `--copies` copies (one process and one PyBullet
client each) steps `--vector-steps` times under the same policy, autoresetting, against one
copy stepped alone as many times.

The policy is the example gap follower (``examples/gap_follow.py``) unless ``--policy
MODULE:FUNCTION`` names another; the world is a bundled BARN world with the Jackal and the
UST-10 lidar.

Usage::

    python benchmarks/gym_env.py [--world 0] [--rate 10] [--repeat 3] [--copies 4]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def example_policy():
    """The gap follower of ``examples/gap_follow.py``, loaded from its file."""
    spec = importlib.util.spec_from_file_location("gap_follow", ROOT / "examples" / "gap_follow.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # as importlib's recipe has it: dataclasses look it up
    spec.loader.exec_module(module)
    return module.policy


def episode(env, policy, seed: int) -> tuple[int, int, float, str]:
    """One episode of `env` under `policy`: (env steps, physics steps, wall time [s], status)."""
    started = time.perf_counter()
    observation, _ = env.reset(seed=seed)
    count = 0
    while True:
        observation, _, terminated, truncated, info = env.step(policy(observation))
        count += 1
        if terminated or truncated:
            return count, info["steps"], time.perf_counter() - started, info["status"]


def navigator(scenario, policy, rate: float) -> tuple[int, float, str]:
    """The same episode in the bare loop: (physics steps, wall time [s], status)."""
    from sim.core.runner import drive
    from sim.gym import PolicyNavigator
    from sim.gym.record import navigator_result

    started = time.perf_counter()
    driven = drive(scenario, PolicyNavigator(policy, scenario, control_rate=rate),
                   max_time=float(scenario.sim.max_time))  # fmt: skip
    status = navigator_result(scenario, driven, "policy").status.value
    return driven.loop.steps, time.perf_counter() - started, status


def vector_rate(make, policy, copies: int, steps: int) -> tuple[float, float]:
    """Env steps per second of `copies` asynchronous copies, and of one copy alone."""
    import gymnasium

    vector = gymnasium.vector.AsyncVectorEnv([make] * copies)
    try:
        observations, _ = vector.reset(seed=list(range(copies)))
        started = time.perf_counter()
        for _ in range(steps):
            actions = np.stack([
                policy({key: value[k] for key, value in observations.items()})
                for k in range(copies)
            ])  # fmt: skip
            observations, *_ = vector.step(actions)
        together = copies * steps / (time.perf_counter() - started)
    finally:
        vector.close()
    env = make()
    try:
        observation, _ = env.reset(seed=0)
        started = time.perf_counter()
        for _ in range(steps):
            observation, _, terminated, truncated, _ = env.step(policy(observation))
            if terminated or truncated:
                observation, _ = env.reset()
        alone = steps / (time.perf_counter() - started)
    finally:
        env.close()
    return together, alone


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", type=int, default=0, help="bundled BARN world (default 0)")
    parser.add_argument("--rate", type=float, default=10.0, help="control rate [Hz]")
    parser.add_argument("--repeat", type=int, default=3, help="best of this many episodes")
    parser.add_argument("--copies", type=int, default=4, help="asynchronous copies")
    parser.add_argument("--vector-steps", type=int, default=200, help="steps of each copy")
    parser.add_argument("--policy", metavar="MODULE:FUNCTION", help="default: the gap follower")
    args = parser.parse_args(argv)

    import gymnasium

    from sim.gym import ENV_ID, load_policy
    from sim.gym.env import NavigationEnv

    policy = load_policy(args.policy) if args.policy else example_policy()
    options = {"world": {"barn": args.world}, "control_rate": args.rate}
    raw = NavigationEnv(**options)
    made = gymnasium.make(ENV_ID, **options)
    best = {"navigator": np.inf, "env": np.inf, "gymnasium.make": np.inf}
    shape = None
    for repeat in range(args.repeat):
        steps, physics, wall, status = episode(raw, policy, seed=repeat)
        best["env"] = min(best["env"], wall)
        scenario = raw.scenario
        bare_physics, bare_wall, bare_status = navigator(scenario, policy, args.rate)
        if (bare_physics, bare_status) != (physics, status):
            raise RuntimeError(f"the navigator's run differs: {bare_physics} {bare_status}")
        best["navigator"] = min(best["navigator"], bare_wall)
        _, made_physics, made_wall, _ = episode(made, policy, seed=repeat)
        if made_physics != physics:
            raise RuntimeError(f"the wrapped environment's run differs: {made_physics} steps")
        best["gymnasium.make"] = min(best["gymnasium.make"], made_wall)
        shape = (steps, physics, status)
    raw.close()
    made.close()
    steps, physics, status = shape
    print(
        f"BARN world {args.world}, {args.rate:g} Hz control, one episode of {steps} steps "
        f"({physics} physics steps, {status}), best of {args.repeat}"
    )
    bare = best["navigator"]
    heads = ("loop", "wall [s]", "steps/s", "physics steps/s", "vs navigator")
    print(f"{heads[0]:>16}  {heads[1]:>8}  {heads[2]:>8}  {heads[3]:>15}  {heads[4]:>12}")
    for name, wall in best.items():
        print(
            f"{name:>16}  {wall:8.3f}  {steps / wall:8.1f}  {physics / wall:15.0f}  "
            f"{bare / wall:12.0%}"
        )
    together, alone = vector_rate(
        lambda: gymnasium.make(ENV_ID, **options), policy, args.copies, args.vector_steps
    )
    print(
        f"AsyncVectorEnv({args.copies}): {together:.1f} env steps/s in all, against "
        f"{alone:.1f} of one copy alone ({together / alone:.2f}x), {args.vector_steps} steps "
        "each, autoresetting"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
