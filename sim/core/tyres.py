"""Coulomb friction between a skid-steer robot's wheels and the ground, applied as forces.

A skid-steer robot turns by sliding its wheels sideways, so how it turns is set by the
direction of each wheel's friction: Coulomb's law puts it against the slip, the velocity of
the wheel's material over the ground at the contact. Bullet's friction constraint does not:

- under its friction cone, the impulse that would stop a wheel's slip in one step is
  clamped to ``μ N``, and that impulse points almost wholly sideways (a wheel's spin is
  far lighter than the body it drags), so the rims lose their grip along the path: held at
  the wheel speeds of a 1.19 /m turn, the four-wheel Jackal turns 0.33–0.69 of it;
- with its two friction directions clamped apart (``enableConeFriction=0``), each one
  gives ``±μ N`` whatever the slip, and the point the robot turns about jumps from one
  axle to the other: its turn swings by ±15 % and its middle drifts sideways.

So a skid-steer robot's wheels get no Bullet friction at all, and before each physics step
every contact point of a wheel gets the force ::

    F = -μ N ŝ min(1, |s| / v_s)

with ``s`` the slip (the contact point's velocity on the wheel, less its normal part; the
bodies it touches stand still), ``N`` that point's normal force in the last step and ``μ``
the wheel's friction coefficient times the ground's. Above the slip speed ``v_s`` it is
Coulomb's law; below, the force falls off linearly, so that a robot at rest is held
instead of chattering (an explicit force cannot be a constraint). With it the Jackal held at
the rims of a steady turn (`sim.core.skid`) turns without a swing, within 1 % of it at
0.5 m/s up to 3 /m (``benchmarks/skid_steer_turns.py``). The forces act on every contact of
the wheels, the obstacles' too, with the ground's friction.
"""

from __future__ import annotations

import math

from sim.core.quiet import import_pybullet

pybullet = import_pybullet()

__all__ = ["SLIP_SPEED", "WheelFriction"]

#: ``v_s`` [m/s]: below this slip speed the friction force falls off linearly to zero.
SLIP_SPEED = 0.05


class WheelFriction:
    """The Coulomb friction forces of one robot's wheels, applied before each step.

    Parameters
    ----------
    client : int
        The PyBullet physics client.
    body : int
        The robot's body.
    wheel_links : sequence of int
        The links whose contacts get the friction (the driven wheels); their own Bullet
        friction is set to zero here.
    friction : float
        ``μ`` [-], the wheels' friction coefficient times the ground's.
    slip_speed : float
        ``v_s`` [m/s].
    """

    __slots__ = ("_body", "_client", "_friction", "_links", "_mu", "_released", "_slip_speed")

    def __init__(
        self,
        client: int,
        body: int,
        wheel_links,
        friction: float,
        slip_speed: float = SLIP_SPEED,
    ) -> None:
        if not (math.isfinite(friction) and friction >= 0):
            raise ValueError(f"friction: must be finite and >= 0, got {friction}")
        if not (math.isfinite(slip_speed) and slip_speed > 0):
            raise ValueError(f"slip_speed: must be finite and > 0, got {slip_speed}")
        self._client = client
        self._body = body
        self._links = tuple(int(link) for link in wheel_links)
        self._mu = float(friction)
        self._slip_speed = float(slip_speed)
        self._released = False
        self._friction = [
            pybullet.getDynamicsInfo(body, link, physicsClientId=client)[1] for link in self._links
        ]
        for link in self._links:
            pybullet.changeDynamics(body, link, lateralFriction=0.0, physicsClientId=client)

    def release(self) -> None:
        """Give the wheels back their own Bullet friction and apply no more forces: what
        `benchmarks/skid_steer_turns.py` compares the forces with."""
        self._released = True
        for link, friction in zip(self._links, self._friction, strict=True):
            pybullet.changeDynamics(
                self._body, link, lateralFriction=friction, physicsClientId=self._client
            )

    def forces(self) -> list[tuple[int, tuple[float, float, float], tuple[float, float, float]]]:
        """Each contact point's friction force: (link, force [N], point [m]), in the world
        frame, from the contacts and normal forces of the last step."""
        client, body = self._client, self._body
        states = pybullet.getLinkStates(
            body, self._links, computeLinkVelocity=1, physicsClientId=client
        )
        by_link = {link: state for link, state in zip(self._links, states, strict=True)}
        mu, slip_speed = self._mu, self._slip_speed
        out = []
        for contact in pybullet.getContactPoints(bodyA=body, physicsClientId=client):
            link, normal_force = contact[3], contact[9]
            state = by_link.get(link)
            if state is None or normal_force <= 0.0:
                continue
            (cx, cy, cz), (vx, vy, vz), (wx, wy, wz) = state[0], state[6], state[7]
            px, py, pz = contact[5]
            nx, ny, nz = contact[7]
            rx, ry, rz = px - cx, py - cy, pz - cz
            # The velocity of the wheel's material at the point: v + w x r.
            sx = vx + wy * rz - wz * ry
            sy = vy + wz * rx - wx * rz
            sz = vz + wx * ry - wy * rx
            normal = sx * nx + sy * ny + sz * nz
            sx, sy, sz = sx - normal * nx, sy - normal * ny, sz - normal * nz
            scale = -mu * normal_force / max(math.sqrt(sx * sx + sy * sy + sz * sz), slip_speed)
            out.append((link, (scale * sx, scale * sy, scale * sz), (px, py, pz)))
        return out

    def apply(self) -> None:
        """Apply the friction forces for the next step (Bullet clears them after it)."""
        if self._released:
            return
        client, body = self._client, self._body
        for link, force, point in self.forces():
            pybullet.applyExternalForce(
                body, link, force, point, pybullet.WORLD_FRAME, physicsClientId=client
            )
