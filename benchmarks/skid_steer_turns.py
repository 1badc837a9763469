"""How PyBullet turns a four-wheel skid-steer robot: asked curvature against driven, under
the wheels' Coulomb forces and under Bullet's own friction.

The bundled four-wheel Jackal (assets/jackal.urdf) holds, from rest, the rims of
the steady turn `sim.core.skid` solves for a speed and a curvature. After a settling time the
benchmark samples, at every step, the body's curvature (yaw rate over speed) and its drift
(its velocity's angle off its heading, out of the turn), and prints their means and the
curvature's spread, under three frictions of the wheels on the ground: ``forces`` (Coulomb's
law applied as forces, `sim.core.tyres`, what the bench uses), and Bullet's own constraint,
``cone`` (its friction cone) and ``pyramid`` (``enableConeFriction=0``, each of a contact's two
friction directions clamped on its own). A mean near the asked curvature says the model's
rims are right; the spread says how far the turn swings.

Usage::

    python benchmarks/skid_steer_turns.py [--speeds 0.5 1.0 1.5] [--curvatures 0.5 1 2 3]
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pybullet

from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.skid import SkidTurn
from sim.core.world import World

FOUR_WHEELS = ROBOT_MODELS["jackal"]
FRICTIONS = ("forces", "cone", "pyramid")


def driven_turn(
    geometry, speed: float, curvature: float, friction: str, settle: float, seconds: float
) -> tuple[np.ndarray, np.ndarray]:
    """The body's curvature [1/m] and drift [rad] at each step after `settle` s, over
    `seconds` s, with the rims of the steady turn at `speed` [m/s] and `curvature`."""
    rims = SkidTurn.of(geometry).rim_speeds(curvature, speed)
    left, right = (rim / geometry.wheel_radius for rim in rims)
    curvatures, drifts = [], []
    with World() as world:
        world.add_robot(geometry, (0.0, 0.0), 0.0)
        if friction != "forces":
            world.wheel_friction.release()
            pybullet.setPhysicsEngineParameter(
                enableConeFriction=int(friction == "cone"), physicsClientId=world.client
            )
        for step in range(round((settle + seconds) / world.timestep)):
            world.set_wheel_speeds(left, right)
            world.step()
            if step * world.timestep >= settle:
                vx, vy, yaw_rate = world.robot_velocity()
                heading = world.robot_pose()[2]
                forward = math.cos(heading) * vx + math.sin(heading) * vy
                sideways = -math.sin(heading) * vx + math.cos(heading) * vy
                curvatures.append(yaw_rate / max(forward, 1e-9))
                drifts.append(-math.atan2(sideways, forward))
    return np.array(curvatures), np.array(drifts)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5],
                        help="body speeds [m/s] (default: 0.5 1.0 1.5)")  # fmt: skip
    parser.add_argument("--curvatures", type=float, nargs="+", default=[0.5, 1.0, 2.0, 3.0],
                        help="asked curvatures [1/m] (default: 0.5 1 2 3)")  # fmt: skip
    parser.add_argument("--frictions", nargs="+", choices=FRICTIONS, default=list(FRICTIONS))
    parser.add_argument("--settle", type=float, default=1.5, help="seconds before sampling")
    parser.add_argument("--seconds", type=float, default=8.0, help="seconds sampled")
    args = parser.parse_args(argv)
    geometry = load_robot_geometry(FOUR_WHEELS)
    table = SkidTurn.of(geometry)
    print(
        f"{FOUR_WHEELS.name}: skid factor {geometry.skid_factor:.3f}; driven curvature "
        f"[1/m], mean ± standard deviation, and mean drift [rad], over {args.seconds:g} s "
        f"after {args.settle:g} s"
    )
    print(
        f"{'speed':>5} {'asked':>5} {'drift':>6} "
        + " ".join(f"{name:>13} {'/ asked':>7} {'drift':>6}" for name in args.frictions)
    )
    for speed in args.speeds:
        for curvature in args.curvatures:
            cells = []
            for friction in args.frictions:
                driven, drift = driven_turn(
                    geometry, speed, curvature, friction, args.settle, args.seconds
                )
                cells.append(
                    f"{driven.mean():6.2f} ± {driven.std():4.2f} {driven.mean() / curvature:7.2f} "
                    f"{drift.mean():6.3f}"
                )
            model_drift = table.at(curvature, speed)[2]
            print(f"{speed:5.2f} {curvature:5.2f} {model_drift:6.3f} " + " ".join(cells))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
