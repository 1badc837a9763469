"""What the robot's motors, tyres and body allow along a path: the bounds of its speed profile.

The model, in SI units, for a robot of wheel radius ``r``, half track ``b``, mass ``m``, yaw
inertia ``I`` (about the base origin), wheel spin inertia ``J``, friction ``μ`` between the
driven wheels and the ground, and its centre of mass ``z`` above the ground and ``x_c``
ahead of the axle, standing on its driven wheels and on supports (casters) at ``x_k``
(all read from the URDF by `sim.core.robot.load_robot_geometry`). The robot drives a path
of curvature ``κ`` at speed ``v`` and acceleration ``a``; wheel ``j`` is the left
(``σ = -1``) or the right (``σ = +1``) one.

- **Rim speed.** Each wheel's rim runs at ``u_j = v (1 + σ b κ)``, within the wheel speed
  limit: ``v ≤ u_max / (1 + b |κ|)``. This also bounds the yaw rate ``|ω| = v |κ| ≤ u_max / b``.
- **Wheel loads.** Speeding up at ``a`` moves the weight's line of action back to
  ``x_a = x_c - a z / g`` (taken at ``a / headroom``); the lever rule between the axle and
  the supports on that side (their mean ``x_k``) gives the share ``s(a) = 1 - x_a / x_k`` of
  the weight on the driven wheels, 1 with ``x_a`` on the axle, and nothing where no support
  is on that side (the robot would tip). A lateral acceleration ``a_y = v² κ`` moves
  ``m a_y z / (2 b)`` from the inner wheel to the outer one:
  ``N_j = m g s(a) / 2 + σ m a_y z / (2 b)``.
- **Lateral acceleration.** ``v² |κ| ≤ min(μ g s(0), g s(0) b / z)``: what the driven
  wheels' grip holds (the casters carry almost none), or what leaves the inner wheel on the
  ground.
- **Traction.** The wheels share the lateral force in proportion to their loads, each using
  the fraction ``a_y / (μ g s(a))`` of its friction circle; what is left for pushing or
  braking is ``B_j = μ N_j sqrt(1 - (a_y / (μ g s(a)))²)``, and ``|F_j| ≤ B_j``.
- **Torque.** Along a segment the yaw acceleration is ``a κ``, so the ground forces are
  ``F_R + F_L = m a`` and ``b (F_R - F_L) = I a κ``: ``F_j = a (m + σ I κ / b) / 2``. Wheel ``j``
  needs the torque ``τ_j = r F_j + J u̇_j / r = a c_j`` with
  ``c_j = r (m + σ I κ / b) / 2 + J (1 + σ b κ) / r``. A motor that pushes its wheel the way it
  turns (``τ_j ω_j > 0``) gives at most its torque-speed line at the wheel's speed
  ``ω_j = u_j / r``, ``T(ω) = min(τ_max, τ_stall (1 - |ω| / ω_0))``; one that holds it back
  gives its full limit ``τ_max`` (`sim.core.robot.RobotGeometry.motor_torques`, which the
  simulated motors follow). So ``|a| ≤ min_j T_j / |c_j|``, smaller the faster the robot
  goes.
- **Yaw at a curvature step.** Where a line meets an arc (or one arc another) the curvature
  of a G1 path jumps by ``Δκ``, and with it the rims' speed difference
  ``u_R - u_L = 2 b v κ``. No wheel changes its speed at once: the robot turns its curvature
  over some length ``ℓ`` instead, and a curvature ramp of length ``ℓ`` centred on the step
  leaves the path by ``|Δκ| ℓ² / 24`` (the shift of a clothoid). With a deviation budget
  ``e``, ``ℓ = sqrt(24 e / |Δκ|)``, and over it the yaw acceleration is
  ``ω̇ = v² |Δκ| / ℓ``, each rim's ``b ω̇``. The wheels need ``|τ| = ω̇ (r I / (2 b) + J b / r)``
  each: the wheel that speeds up within its torque-speed line at the faster of its speeds
  either side of the step, the other within ``τ_max``; and the ground forces
  ``I ω̇ / (2 b)`` within ``B_j`` at the larger lateral acceleration of the two sides. That
  bounds ``v`` over the ramp, ``±ℓ / 2`` about the step.

- **Skid steer.** A robot on four driven wheels, two a side ``l`` apart, slides them
  sideways to turn. With Coulomb friction and equal loads, the yaw moment of the sliding
  wheels balances only when the rims run ``χ = 1 + (l / w)²`` times as fast as a two-wheeled
  robot's for the same yaw rate (`sim.core.robot.RobotGeometry.skid_factor`): ``b`` becomes
  ``χ b`` in the rim speeds and wheel commands. Each sliding wheel spends the share
  ``f = (l / w) / sqrt(1 + (l / w)²)`` of its friction along its rim, so that while the
  robot turns each side needs the scrub torque ``τ_scrub = r μ (m g s / 2) f`` (the outer
  side pushes it, the inner side holds it back), at any yaw rate. The outer side's
  torque-speed line must give it: ``v (1 + χ b |κ|) ≤ r ω_0 (1 - τ_scrub / τ_stall)``
  (``scrub``), and it comes off the torque left for speeding up and for the yaw at a
  curvature step; the grip left for pushing shrinks by ``f``. On a turn its body drifts
  out of the turn, which its heading must lead the path by: the steady turn's drift is
  held within a bound (``drift``, `sim.core.skid.SkidTurn.drift_limit`); where the
  curvature steps the drift steps with it, and within ``±ℓ / 2`` of the step the speed
  keeps the slide off the path, while the heading turns it in, within a budget (``drift``,
  `sim.core.skid.SkidTurn.step_limit`).

Every bound is taken at a `headroom` fraction of its limit (rim speed, torques, friction,
tip-over), so that the tracking feedback has wheel speed and torque left to correct what
the physics adds. What the model leaves out: rolling resistance and the casters' drag, the
time the body takes to pitch onto a support, and slip (the wheels roll).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.core.robot import GRAVITY, RobotGeometry

__all__ = [
    "JOIN_DEVIATION",
    "LIMIT_NAMES",
    "WHEEL_SPEED_HEADROOM",
    "DriveModel",
    "largest_feasible",
]

#: Fraction of each limit (wheel speed, torque, friction, tip-over) the speed profile may
#: use; the rest is left to the feedback, which could not correct a robot already driving
#: its wheels at their limit.
WHEEL_SPEED_HEADROOM = 0.9
#: Deviation budget [m] of a curvature step: the clothoid shift ``|Δκ| ℓ² / 24`` that sets the
#: length ``ℓ`` over which the robot turns into a new curvature.
JOIN_DEVIATION = 0.002
#: The bounds of the speed profile, by the names warnings give them.
LIMIT_NAMES = ("rim", "scrub", "lateral", "yaw", "drift", "torque", "traction")


def largest_feasible(
    feasible: Callable[[float], bool], top: float, halvings: int = 30, cells: int = 1
) -> float:
    """The end of the interval from zero over which `feasible` holds, within ``[0, top]``.

    With one cell, `feasible` must hold from zero up to some value and not beyond it: `top`
    if it holds there, else that value by bisection to within ``top / 2**halvings``. With
    `cells` equal steps, the first step whose end fails is found first and bisected, so that
    a `feasible` that fails and then holds again further on is cut where it first fails (to
    within a step's resolution). 0.0 when `feasible` fails everywhere past zero."""
    step = top / cells
    low = 0.0
    for k in range(1, cells):
        if not feasible(k * step):
            top = k * step
            break
        low = k * step
    if feasible(top):
        return top
    high = top
    for _ in range(halvings):
        middle = 0.5 * (low + high)
        if feasible(middle):
            low = middle
        else:
            high = middle
    return low


@dataclass(frozen=True, slots=True)
class DriveModel:
    """The robot's limits as the speed profile uses them, each already scaled by the
    headroom (see the module's docstring for the equations).

    Attributes
    ----------
    wheel_radius : float
        ``r`` [m].
    half_track : float
        ``b`` [m], half the distance between the wheels' contact points.
    mass : float
        ``m`` [kg].
    yaw_inertia : float
        ``I`` [kg m²] about the base origin.
    wheel_inertia : float
        ``J`` [kg m²] of one wheel about its axle.
    rim_speed : float
        Headroom times the wheels' rim speed limit [m/s].
    torque_limit : float
        Headroom times each drive's torque limit ``τ_max`` [N m].
    stall_torque : float
        Headroom times the torque-speed line's torque at rest ``τ_stall`` [N m].
    no_load_speed : float
        ``ω_0`` [rad/s], where the torque-speed line reaches zero.
    friction : float
        Headroom times the driven wheels' friction coefficient ``μ`` [-].
    com_height : float
        ``z`` [m], the centre of mass above the ground.
    com_offset : float
        ``x_c`` [m], the centre of mass ahead of the axle.
    front_support, rear_support : float
        Mean x [m] of the supports ahead of (``> 0``) and behind (``< 0``) the axle; NaN
        where there is none.
    headroom : float
        The fraction of each limit used [-].
    skid_factor : float
        ``χ`` [-], how much wider than its track a skid-steer robot turns
        (`sim.core.robot.RobotGeometry.skid_factor`); 1 for two wheels.
    wheelbase : float
        Distance [m] between a skid-steer robot's front and rear wheels; 0 for two wheels.
    scrub_torque : float
        Torque [N m] each side of a skid-steer robot needs to keep its wheels sliding
        sideways while it turns: ``r μ (m g s / 2) f``, pushed by the outer side and held
        back by the inner one, at any yaw rate (Coulomb friction); 0 for two wheels.
    scrub_share : float
        ``f`` [-], the share of a sliding wheel's friction along its rim,
        ``(l / w) / sqrt(1 + (l / w)²)``.
    """

    wheel_radius: float
    half_track: float
    mass: float
    yaw_inertia: float
    wheel_inertia: float
    rim_speed: float
    torque_limit: float
    stall_torque: float
    no_load_speed: float
    friction: float
    com_height: float
    com_offset: float = 0.0
    front_support: float = math.nan
    rear_support: float = math.nan
    headroom: float = WHEEL_SPEED_HEADROOM
    skid_factor: float = 1.0
    wheelbase: float = 0.0
    scrub_torque: float = 0.0
    scrub_share: float = 0.0

    @classmethod
    def of(cls, geometry: RobotGeometry, headroom: float = WHEEL_SPEED_HEADROOM) -> DriveModel:
        """The model of the robot `geometry` describes, using `headroom` of each limit.

        Examples
        --------
        >>> from sim.core.robot import load_robot_geometry
        >>> model = DriveModel.of(load_robot_geometry())
        >>> round(model.rim_speed, 3), round(model.torque_acceleration(0.0, 0.0), 1)
        (0.891, 26.7)
        """
        if not 0 < headroom <= 1:
            raise ValueError(f"headroom: must be in (0, 1], got {headroom}")
        front = [x for x in geometry.supports if x > 0]
        rear = [x for x in geometry.supports if x < 0]
        wheels = geometry.wheels_per_side
        # A skid-steer robot's sliding wheels, turning: the share of each one's friction
        # along its rim, (l / w) / sqrt(1 + (l / w)²), on the weight its side carries.
        ratio = geometry.wheelbase / geometry.track_width
        scrub = ratio / math.sqrt(1.0 + ratio * ratio)
        weight = geometry.mass * GRAVITY * geometry.drive_load_share
        return cls(
            wheel_radius=geometry.wheel_radius,
            half_track=0.5 * geometry.track_width,
            mass=geometry.mass,
            yaw_inertia=geometry.yaw_inertia,
            wheel_inertia=wheels * geometry.wheel_inertia,
            rim_speed=headroom * geometry.max_wheel_rim_speed,
            torque_limit=headroom * wheels * geometry.motor_force,
            stall_torque=headroom * wheels * geometry.stall_torque,
            no_load_speed=geometry.no_load_speed,
            friction=headroom * geometry.wheel_friction,
            com_height=geometry.com_height,
            com_offset=geometry.com_offset,
            front_support=float(np.mean(front)) if front else math.nan,
            rear_support=float(np.mean(rear)) if rear else math.nan,
            headroom=float(headroom),
            skid_factor=geometry.skid_factor,
            wheelbase=geometry.wheelbase,
            scrub_torque=scrub * geometry.wheel_radius * geometry.wheel_friction * weight / 2,
            scrub_share=scrub,
        )

    def line_torque(self, wheel_speed: float) -> float:
        """Torque [N m] a motor gives speeding its wheel up at `wheel_speed` [rad/s]:
        ``min(τ_max, τ_stall (1 - |ω| / ω_0))``, at least zero (headroom included)."""
        drive = self.stall_torque * (1.0 - abs(wheel_speed) / self.no_load_speed)
        return min(self.torque_limit, max(0.0, drive))

    def load_share(self, accel: float = 0.0) -> float:
        """Share [-] of the weight on the driven wheels while the robot speeds up at
        `accel` [m/s²] (brakes, if negative): ``s(a)``.

        Examples
        --------
        >>> from sim.core.robot import load_robot_geometry
        >>> model = DriveModel.of(load_robot_geometry())  # a caster 75 mm behind the axle
        >>> round(model.load_share(), 3), round(model.load_share(2.0), 3)
        (0.704, 0.588)
        """
        # The headroom applies to the tipping: the shift is taken 1 / headroom times larger.
        x = self.com_offset - accel * self.com_height / (GRAVITY * self.headroom)
        if abs(x) <= 0.5 * self.wheelbase:
            return 1.0  # between a skid-steer robot's front and rear wheels
        support = self.rear_support if x < 0.0 else self.front_support
        if math.isnan(support):
            return 0.0  # it would tip over its axle
        return min(1.0, max(0.0, 1.0 - x / support))

    @property
    def grip(self) -> float:
        """Headroom times the acceleration [m/s²] the driven wheels' grip gives the robot
        at a steady speed: ``μ g s(0)``."""
        return self.friction * GRAVITY * self.load_share()

    @property
    def tip(self) -> float:
        """Headroom times the lateral acceleration [m/s²] at which the inner wheel would
        lift: ``g s(0) b / z``."""
        if self.com_height <= 0:
            return math.inf
        return self.headroom * GRAVITY * self.load_share() * self.half_track / self.com_height

    @property
    def lateral_acceleration(self) -> float:
        """The lateral acceleration [m/s²] the robot may reach: ``min(μ g s(0), g s(0) b / z)``."""
        return min(self.grip, self.tip)

    @property
    def tips_first(self) -> bool:
        """True when tipping over, not grip, bounds the lateral acceleration."""
        return self.tip < self.grip

    @property
    def turn_half_track(self) -> float:
        """Half the track [m] the rims turn the robot about: ``χ b``, with the skid factor
        ``χ`` of a skid-steer robot (`RobotGeometry.skid_factor`), ``b`` otherwise."""
        return self.skid_factor * self.half_track

    @property
    def yaw_lever(self) -> float:
        """Torque [N m] each side needs per rad/s² of yaw acceleration at a steady speed:
        ``r I / (2 b) + J χ b / r``."""
        r, b = self.wheel_radius, self.half_track
        return r * self.yaw_inertia / (2.0 * b) + self.wheel_inertia * self.turn_half_track / r

    def rim_limit(self, curvature: np.ndarray) -> np.ndarray:
        """Speed [m/s] at which the outer rim reaches its limit, for each curvature [1/m]."""
        return self.rim_speed / (1.0 + self.turn_half_track * np.abs(curvature))

    def lateral_limit(self, curvature: np.ndarray) -> np.ndarray:
        """Speed [m/s] at which the lateral acceleration reaches its limit (infinite on a
        line), for each curvature [1/m]."""
        with np.errstate(divide="ignore"):
            return np.sqrt(self.lateral_acceleration / np.abs(curvature))

    def traction_budgets(
        self, speed: float, curvature: float, accel: float = 0.0
    ) -> tuple[float, float]:
        """The friction force [N] the left and right driven wheel have left for pushing or
        braking, at `speed` [m/s] on `curvature` [1/m] while speeding up at `accel`
        [m/s²]: ``B_j``."""
        share = self.load_share(accel)
        grip = self.friction * GRAVITY * share
        lateral = speed * speed * curvature  # a_y, signed
        used = abs(lateral) / grip if grip > 0 else math.inf
        if used >= 1.0:
            return 0.0, 0.0
        left = math.sqrt(1.0 - used * used)
        rest = 0.5 * self.mass * grip  # μ N at a steady speed on a line
        moved = 0.5 * self.mass * lateral * self.com_height / self.half_track * self.friction
        # A turning skid-steer robot's sliding wheels already spend the scrub's share along
        # their rims.
        left *= 1.0 - (self.scrub_share if curvature else 0.0)
        return max(0.0, rest - moved) * left, max(0.0, rest + moved) * left

    def _wheel_forces(self, curvature: float) -> tuple[tuple[float, float, float], ...]:
        """Per wheel: its rim speed per m/s of v, and its ground force [N] and torque
        [N m] per m/s² of a, on `curvature` [1/m]."""
        r, b = self.wheel_radius, self.half_track
        m = self.mass
        yaw = self.yaw_inertia * curvature / b
        turn = self.turn_half_track
        wheels = []
        for side in (-1.0, 1.0):
            share = 1.0 + side * turn * curvature
            force = 0.5 * (m + side * yaw)  # F_j per m/s² of a
            wheels.append((share, force, r * force + self.wheel_inertia * share / r))
        return tuple(wheels)

    def torque_acceleration(
        self, speed: float, curvature: float, *, braking: bool = False
    ) -> float:
        """The largest acceleration [m/s²] (its magnitude, when `braking`) the motors give at
        `speed` [m/s] on `curvature` [1/m]; zero if they cannot even hold it there."""
        r = self.wheel_radius
        direction = -1.0 if braking else 1.0
        scrub = self.scrub_torque if curvature else 0.0
        turn = 1.0 if curvature > 0 else -1.0
        torque = math.inf
        for side, (share, _, c) in zip((-1.0, 1.0), self._wheel_forces(curvature), strict=True):
            # Torque in the wheel's direction of turning: direction · a · c, and the outer
            # side's scrub pushed, the inner side's held back.
            way = 1.0 if share >= 0.0 else -1.0
            slope = direction * c * way
            held = side * turn * scrub * way
            pushing = self.line_torque(speed * share / r)
            if held > pushing or -held > self.torque_limit:
                return 0.0
            if slope > 0.0:
                torque = min(torque, (pushing - held) / slope)
            elif slope < 0.0:
                torque = min(torque, (self.torque_limit + held) / -slope)
        return torque

    @property
    def scrub_rim_speed(self) -> float:
        """The outer rims' speed [m/s] up to which the torque-speed line still gives a
        skid-steer robot's scrub torque: ``r ω_0 (1 - τ_scrub / τ_stall)`` (infinite for
        two wheels)."""
        if not self.scrub_torque:
            return math.inf
        if self.scrub_torque >= self.torque_limit:
            return 0.0
        return (
            self.wheel_radius * self.no_load_speed * (1.0 - self.scrub_torque / self.stall_torque)
        )

    def scrub_limit(self, curvature: np.ndarray) -> np.ndarray:
        """Speed [m/s] at which the outer side's torque-speed line no longer gives the
        scrub torque of a skid-steer robot's turn, for each curvature [1/m] (infinite on a
        line, and for two wheels)."""
        curvature = np.abs(np.asarray(curvature, dtype=float))
        limit = self.scrub_rim_speed / (1.0 + self.turn_half_track * curvature)
        return np.where(curvature > 0, limit, np.inf)

    def traction_acceleration(
        self, speed: float, curvature: float, *, braking: bool = False, cap: float = math.inf
    ) -> float:
        """The largest acceleration [m/s²] (its magnitude, when `braking`) the driven wheels'
        grip gives at `speed` [m/s] on `curvature` [1/m], sought up to `cap` [m/s²]: infinite
        if `cap` itself keeps every wheel within its grip."""
        forces = [abs(force) for _, force, _ in self._wheel_forces(curvature)]
        sign = -1.0 if braking else 1.0

        def grips(a: float) -> bool:
            budgets = self.traction_budgets(speed, curvature, sign * a)
            return all(a * f <= budget for f, budget in zip(forces, budgets, strict=True))

        high = cap if math.isfinite(cap) else self.friction * GRAVITY
        found = largest_feasible(grips, high)  # `high` itself only where it grips
        return math.inf if math.isfinite(cap) and found == high else found

    def join_limit(self, before: float, after: float, ramp: float | None = None) -> float:
        """The speed [m/s] at which the step from curvature `before` to `after` [1/m] can be
        turned over `ramp` [m] (default `join_ramp`'s; infinite when they are equal).

        Examples
        --------
        >>> from sim.core.robot import ROBOT_MODELS, load_robot_geometry
        >>> jackal = DriveModel.of(load_robot_geometry(ROBOT_MODELS["jackal"]))
        >>> round(jackal.join_limit(0.0, 2.5), 2), round(jackal.join_limit(2.5, -2.5), 2)
        (0.87, 0.58)
        """
        step = abs(after - before)
        if step == 0.0:
            return math.inf
        if ramp is None:
            ramp = self.join_ramp(before, after)
        if not ramp > 0:
            return 0.0
        per_speed2 = step / ramp  # ω̇ / v²
        b, r = self.turn_half_track, self.wheel_radius
        # Rim speed per m/s of v of the wheel that speeds up (the outer one of the new turn).
        side = 1.0 if after > before else -1.0
        fastest = max(abs(1.0 + side * b * before), abs(1.0 + side * b * after)) / r
        steepest = max(abs(before), abs(after))
        lever = self.yaw_lever
        force = 0.5 * self.yaw_inertia / self.half_track  # ground force per rad/s² of ω̇

        def feasible(v: float) -> bool:
            turn = per_speed2 * v * v
            torque = min(self.line_torque(v * fastest), self.torque_limit) - self.scrub_torque
            grip = min(self.traction_budgets(v, steepest))
            return turn * lever <= torque and turn * force <= grip

        return largest_feasible(feasible, self.rim_speed, halvings=50)

    @staticmethod
    def join_ramp(before: float, after: float, deviation: float = JOIN_DEVIATION) -> float:
        """Length [m] over which the robot turns from curvature `before` to `after` [1/m]:
        ``sqrt(24 e / |Δκ|)``, for a deviation budget `deviation` [m]."""
        step = abs(after - before)
        return math.sqrt(24.0 * deviation / step) if step > 0 else 0.0

    def yaw_acceleration(self, speed: float = 0.0) -> float:
        """The yaw acceleration [rad/s²] the motors give at `speed` [m/s] on a line: the
        wheel that speeds up within its torque-speed line, less a skid-steer robot's scrub,
        ``(T(v / r) - τ_scrub) / (r I / (2 b) + J χ b / r)``; at rest, turning in place."""
        spare = self.line_torque(speed / self.wheel_radius) - self.scrub_torque
        return max(0.0, spare) / self.yaw_lever
