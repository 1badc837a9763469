"""A skid-steer robot's steady turn on Coulomb friction: how fast its rims run, and how far
its body turns off the path to hold the circle.

The model: four wheels at ``(±l/2, ±b)`` about the centre of mass, each carrying ``N = m g / 4``
(load transfer left out), the body at speed ``v`` along its heading on a circle of
curvature ``κ`` (yaw rate ``ω = v κ``). Its origin slides sideways at ``-ω d``: the point
it turns about lies ``d`` ahead of the middle. Wheel ``i`` at ``(x_i, y_i)``, with rim speed
``u_i``, slips at ``s_i = (v - ω y_i - u_i, ω (x_i - d))`` and is pushed by ``-μ N ŝ_i``
(`sim.core.tyres`). The steady turn balances the forces and the yaw moment::

    Σ F_x = m ω² d,    Σ F_y = m v ω,    Σ (x_i F_y,i - y_i F_x,i) = 0.

Divided by ``μ m g``, with ``q = v |ω| / (μ g)`` the share of the grip that holds the robot
on its circle, the directions ``ŝ_i`` depend on ``κ``, ``u_i / v`` and ``d`` alone, so the
solution is a function of ``(κ, q)``:

- the track factor ``χ_q = (u_R - u_L) / (2 b v κ)``, the ``χ = 1 + (l / w)²`` of
  `sim.core.robot.RobotGeometry.skid_factor` at ``q = 0`` and smaller as ``q`` grows;
- the speed factor ``(u_L + u_R) / (2 v)``, the mean rim speed over the body's;
- the drift ``δ = κ d`` [rad]: the body slides outwards at ``δ`` to its heading, so to
  keep its velocity on the path its heading leads the path's tangent by ``δ``.

`SkidTurn.of` solves it by Newton's method on a grid of ``κ b`` and ``q``, continued from
``q = 0``; `SkidTurn.at` interpolates it.

Where the path's curvature steps, so does the drift, by ``Δδ``: the body starts or stops
sliding at once, while its heading can only turn the new drift in with the yaw acceleration
``α`` the motors give. Turned as fast as it can be (``α`` one way, then the other), that
takes ``2 sqrt(Δδ / α)``, over which the velocity points off the path by ``Δδ / 2`` on
average: the body leaves the path by ``e = v |Δδ|^(3/2) / sqrt(α)``. `SkidTurn.step_limit`
is the speed that keeps ``e`` within a budget, and `SkidTurn.drift_limit` the one that keeps
a steady turn's drift within `MAX_DRIFT`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.core.drive import largest_feasible
from sim.core.robot import GRAVITY, RobotGeometry, turning_factor

__all__ = ["DRIFT_DEVIATION", "MAX_DRIFT", "SkidTurn", "turn_forces"]

#: Deviation budget [m] of the drift's step at a curvature step (`SkidTurn.step_limit`): how
#: far the body may slide off the path while its heading turns to the new turn's drift.
DRIFT_DEVIATION = 0.008
#: The largest drift [rad] of a steady turn the speed profile allows (`SkidTurn.drift_limit`):
#: beyond it the physics' drift falls short of the model's by more than the tracking
#: feedback takes up at speed.
MAX_DRIFT = 0.15

#: The grid: ``κ b`` from 0 to this, and ``q`` from 0 to `_MAX_GRIP`.
_MAX_TURN = 2.0
_MAX_GRIP = 0.9
_TURNS = 81
_GRIPS = 46
_NEWTON_STEPS = 40
#: Steps from rest over which `SkidTurn.step_limit` looks for the first speed that breaks
#: its budget.
_SPEED_CELLS = 64
_TOLERANCE = 1e-10


def turn_forces(
    half_wheelbase: float, half_track: float, curvature, rims, offset, transfer=0.0
) -> np.ndarray:
    """The wheels' force and moment sums of a steady turn per ``μ m g``, at ``v = 1``.

    Parameters
    ----------
    half_wheelbase, half_track : float
        ``l / 2`` and ``b`` [m].
    curvature : array_like
        ``κ`` [1/m].
    rims : array_like, shape (..., 2)
        ``u_L / v`` and ``u_R / v`` [-].
    offset : array_like
        ``d`` [m].
    transfer : array_like
        ``q μ z / b`` [-]: each wheel's load is ``(1 - (y / b) q μ z / b) m g / 4``.

    Returns
    -------
    ndarray, shape (..., 3)
        ``Σ F_x``, ``Σ F_y`` and ``Σ M / b``, each over ``μ m g``.
    """
    kappa = np.asarray(curvature, dtype=float)
    rims = np.asarray(rims, dtype=float)
    d = np.asarray(offset, dtype=float)
    transfer = np.asarray(transfer, dtype=float)
    total = np.zeros((*np.broadcast_shapes(kappa.shape, rims.shape[:-1], d.shape), 3))
    for x in (half_wheelbase, -half_wheelbase):
        for side, y in ((0, half_track), (1, -half_track)):
            sx = 1.0 - kappa * y - rims[..., side]
            sy = kappa * (x - d)
            norm = 4.0 * np.maximum(np.hypot(sx, sy), 1e-300) / (1.0 - y / half_track * transfer)
            fx, fy = -sx / norm, -sy / norm
            total[..., 0] += fx
            total[..., 1] += fy
            total[..., 2] += (x * fy - y * fx) / half_track
    return total


def _residual(l2: float, b: float, kappa, q, z, lift: float) -> np.ndarray:
    """The steady turn's force and moment imbalance at `z`, with `lift` = ``μ z / b``."""
    forces = turn_forces(l2, b, kappa, z[..., :2], z[..., 2], q * lift)
    forces[..., 0] -= q * kappa * z[..., 2]
    forces[..., 1] -= q
    return forces


def _solve(
    l2: float, b: float, kappa: np.ndarray, q: float, z: np.ndarray, lift: float
) -> tuple[np.ndarray, np.ndarray]:
    """Newton's method on the steady turn at each `kappa` and `q`, from `z` (u_L, u_R, d),
    and where it converged with the turn's centre between the axles."""
    for _ in range(_NEWTON_STEPS):
        r = _residual(l2, b, kappa, q, z, lift)
        if np.abs(r).max() < _TOLERANCE:
            break
        jacobian = np.empty((*z.shape, 3))
        for k, h in enumerate((1e-7, 1e-7, 1e-7 * b)):
            dz = z.copy()
            dz[..., k] += h
            jacobian[..., k] = (_residual(l2, b, kappa, q, dz, lift) - r) / h
        step = np.linalg.solve(jacobian, -r[..., None])[..., 0]
        # A damped step keeps the rims' slips from changing sign in one go.
        scale = np.minimum(1.0, 0.5 / np.maximum(np.abs(step).max(axis=-1), 1e-300))
        z = z + scale[..., None] * step
    r = _residual(l2, b, kappa, q, z, lift)
    return z, (np.abs(r).max(axis=-1) < _TOLERANCE) & (np.abs(z[..., 2]) < l2)


@dataclass(frozen=True, slots=True)
class SkidTurn:
    """The steady turn of a skid-steer robot, tabulated over ``κ b`` and ``q`` (see the
    module's docstring).

    Attributes
    ----------
    half_track : float
        ``b`` [m].
    grip : float
        ``μ g`` [m/s²], by which ``v |ω|`` is divided to give ``q``.
    track_factor, speed_factor, drift : ndarray, shape (turns, grips)
        ``χ_q``, the speed factor and ``δ`` [rad] at each grid point (κ ≥ 0).
    steady : ndarray of bool, shape (turns, grips)
        Where the turn is steady, its centre between the axles; past that grip, along each
        row, the table holds the last steady turn's numbers.
    """

    half_track: float
    grip: float
    track_factor: np.ndarray
    speed_factor: np.ndarray
    drift: np.ndarray
    steady: np.ndarray

    @classmethod
    def of(cls, geometry: RobotGeometry) -> SkidTurn:
        """The steady turn of the skid-steer robot `geometry` describes, on its wheels'
        friction on the ground (solved once per wheelbase, track and friction)."""
        return _skid_turn(
            0.5 * geometry.wheelbase, 0.5 * geometry.track_width,
            geometry.wheel_friction, geometry.com_height,
        )  # fmt: skip

    @classmethod
    def solve(
        cls, half_wheelbase: float, half_track: float, friction: float, com_height: float = 0.0
    ) -> SkidTurn:
        """The steady turn of wheels at ``(±half_wheelbase, ±half_track)`` [m] on the
        friction ``μ`` `friction` [-], with the centre of mass `com_height` [m] above the
        ground."""
        l2, b = half_wheelbase, half_track
        kappa = np.linspace(0.0, _MAX_TURN, _TURNS) / b
        chi = turning_factor(2.0 * l2, 2.0 * b)
        turning = kappa[1:]
        z = np.stack([1.0 - chi * b * turning, 1.0 + chi * b * turning, 0.0 * turning], -1)
        table = np.empty((_TURNS, _GRIPS, 3))
        table[0] = (1.0, 1.0, 0.0)  # a straight line, where no turn needs a grip
        steady = np.ones((_TURNS, _GRIPS), dtype=bool)
        held = np.ones(len(turning), dtype=bool)
        for j, q in enumerate(np.linspace(0.0, _MAX_GRIP, _GRIPS)):
            z, solved = _solve(l2, b, turning, float(q), z, friction * com_height / b)
            # Past the grip that holds the circle (the centre reaches an axle), a turn
            # keeps the last steady one's numbers.
            held &= solved
            steady[1:, j] = held
            table[1:, j] = np.where(held[:, None], z, table[1:, j - 1] if j else z)
            z = table[1:, j].copy()
        track = np.full((_TURNS, _GRIPS), chi)
        track[1:] = (table[1:, :, 1] - table[1:, :, 0]) / (2.0 * b * turning[:, None])
        drift = kappa[:, None] * table[..., 2]
        speed_factor = 0.5 * (table[..., 0] + table[..., 1])
        for array in (track, speed_factor, drift, steady):
            array.setflags(write=False)
        return cls(
            half_track=b,
            grip=friction * GRAVITY,
            track_factor=track,
            speed_factor=speed_factor,
            drift=drift,
            steady=steady,
        )

    def rim_speeds(self, curvature: float, speed: float) -> tuple[float, float]:
        """The left and right rims' speeds [m/s] of the steady turn of `curvature` [1/m] at
        `speed` [m/s]: ``v (s ∓ κ χ_q b)``, with ``s`` the speed factor."""
        track, speed_factor, _ = self.at(curvature, speed)
        half = curvature * track * self.half_track
        return speed * (speed_factor - half), speed * (speed_factor + half)

    def step_limit(
        self,
        before: float,
        after: float,
        yaw_acceleration: Callable[[float], float],
        top: float,
        deviation: float = DRIFT_DEVIATION,
    ) -> float:
        """The speed [m/s], at most `top`, at which the step from curvature `before` to
        `after` [1/m] leaves the path by at most `deviation` [m] while the heading turns by
        the drift's step ``Δδ``: ``v |Δδ|^(3/2) ≤ e sqrt(α(v))``, with ``α`` the yaw
        acceleration [rad/s²] `yaw_acceleration` gives at ``v`` (see the module's
        docstring). Where both sides turn the same way the step in drift can shrink again
        at speeds at which the tighter turn's stops growing, so the speed is where the
        budget is first broken, searched over `_SPEED_CELLS` steps from rest."""

        def feasible(v: float) -> bool:
            step = abs(self.at(after, v)[2] - self.at(before, v)[2])
            return v * step**1.5 <= deviation * math.sqrt(max(yaw_acceleration(v), 0.0))

        return largest_feasible(feasible, top, cells=_SPEED_CELLS)

    def drift_limit(self, curvature: float, top: float, max_drift: float = MAX_DRIFT) -> float:
        """The speed [m/s], at most `top`, at which the steady turn of `curvature` [1/m]
        drifts by at most `max_drift` [rad]."""
        return largest_feasible(lambda v: abs(self.at(curvature, v)[2]) <= max_drift, top)

    def at(self, curvature: float, speed: float) -> tuple[float, float, float]:
        """``χ_q``, the speed factor and ``δ`` [rad] of a steady turn of `curvature` [1/m]
        at `speed` [m/s], interpolated (held at the grid's edge beyond it); ``δ`` takes
        the sign of the curvature."""
        turns, grips = self.track_factor.shape
        u = min(abs(curvature) * self.half_track / _MAX_TURN, 1.0) * (turns - 1)
        w = min(speed * speed * abs(curvature) / (self.grip * _MAX_GRIP), 1.0) * (grips - 1)
        i, j = min(int(u), turns - 2), min(int(w), grips - 2)
        fu, fw = u - i, w - j
        values = []
        for array in (self.track_factor, self.speed_factor, self.drift):
            low = array[i, j] + fw * (array[i, j + 1] - array[i, j])
            high = array[i + 1, j] + fw * (array[i + 1, j + 1] - array[i + 1, j])
            values.append(float(low + fu * (high - low)))
        track, speed_factor, drift = values
        return track, speed_factor, math.copysign(drift, curvature)


@functools.lru_cache(maxsize=8)
def _skid_turn(
    half_wheelbase: float, half_track: float, friction: float, com_height: float
) -> SkidTurn:
    return SkidTurn.solve(half_wheelbase, half_track, friction, com_height)
