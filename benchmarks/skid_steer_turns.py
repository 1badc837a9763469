"""How steadily PyBullet turns a four-wheel skid-steer robot: asked curvature against driven.

The four-wheel Jackal (`jackal_4wd.urdf` beside this script) holds, from rest, the wheel
speeds that the effective-track model (`RobotGeometry.skid_factor`) gives for a speed and a
curvature. After a settling time the benchmark samples the body's curvature, yaw rate over
speed, at every step, and prints its mean and spread under each of Bullet's friction models:
``cone`` (the default, Coulomb's friction cone) and ``pyramid`` (``enableConeFriction=0``,
each of a contact's two friction directions clamped on its own). A mean near the asked
curvature says the model's track is right; the spread says how far the turn swings.

Usage::

    python benchmarks/skid_steer_turns.py [--speeds 0.5 1.0 1.5] [--curvatures 0.5 1 2 3]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pybullet

from sim.core.robot import load_robot_geometry
from sim.core.world import World

FOUR_WHEELS = Path(__file__).with_name("jackal_4wd.urdf")
FRICTION_MODELS = {"cone": 1, "pyramid": 0}


def driven_curvatures(
    geometry, speed: float, curvature: float, friction: str, settle: float, seconds: float
) -> np.ndarray:
    """The body's curvature [1/m] at each step after `settle` s, over `seconds` s, with the
    wheels held at the speeds the effective track gives for `speed` [m/s] and `curvature`."""
    half_track = geometry.skid_factor * geometry.track_width / 2
    left = speed * (1 - half_track * curvature) / geometry.wheel_radius
    right = speed * (1 + half_track * curvature) / geometry.wheel_radius
    samples = []
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        pybullet.setPhysicsEngineParameter(
            enableConeFriction=FRICTION_MODELS[friction], physicsClientId=world.client
        )
        for step in range(round((settle + seconds) / world.timestep)):
            world.set_wheel_speeds(left, right)
            world.step()
            if step * world.timestep >= settle:
                vx, vy, yaw_rate = world.robot_velocity()
                samples.append(yaw_rate / max(math.hypot(vx, vy), 1e-9))
    return np.array(samples)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5],
                        help="body speeds [m/s] (default: 0.5 1.0 1.5)")  # fmt: skip
    parser.add_argument("--curvatures", type=float, nargs="+", default=[0.5, 1.0, 2.0, 3.0],
                        help="asked curvatures [1/m] (default: 0.5 1 2 3)")  # fmt: skip
    parser.add_argument("--settle", type=float, default=1.5, help="seconds before sampling")
    parser.add_argument("--seconds", type=float, default=8.0, help="seconds sampled")
    args = parser.parse_args(argv)
    geometry = load_robot_geometry(FOUR_WHEELS)
    print(
        f"{FOUR_WHEELS.name}: skid factor {geometry.skid_factor:.3f}; driven curvature "
        f"[1/m], mean ± standard deviation over {args.seconds:g} s after {args.settle:g} s"
    )
    print(
        f"{'speed [m/s]':>11} {'asked':>6} "
        + " ".join(f"{name:>13} {'/ asked':>7}" for name in FRICTION_MODELS)
    )
    for speed in args.speeds:
        for curvature in args.curvatures:
            cells = []
            for friction in FRICTION_MODELS:
                driven = driven_curvatures(
                    geometry, speed, curvature, friction, args.settle, args.seconds
                )
                cells.append(
                    f"{driven.mean():6.2f} ± {driven.std():4.2f} {driven.mean() / curvature:7.2f}"
                )
            print(f"{speed:11.2f} {curvature:6.2f} " + " ".join(cells))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
