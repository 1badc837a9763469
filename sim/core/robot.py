"""The differential-drive robot: its geometry and motors read from the URDF, and its PyBullet body.

The URDF is the one place where wheel radius, track width, footprint, masses and motor limits
are written; everything else reads them from `RobotGeometry`.

Motor convention: each driven joint's ``<limit effort>`` is the drive's torque limit [N m]
and ``<limit velocity>`` the wheel speed the drive is commanded within [rad/s]; an optional
``<motor stall_torque="..." no_load_speed="..."/>`` child of the joint gives the motor's
torque-speed line at the wheel (gearbox included). Without it the line runs from ``effort`` at
rest to zero at ``velocity``.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.core.quiet import captured
from sim.core.resources import DEFAULT_MAX_URDF_MB, megabytes, parse_xml, read_bounded
from sim.data import folder
from sim.errors import BadInputError

__all__ = [
    "DEFAULT_URDF",
    "GRAVITY",
    "ROBOT_MODELS",
    "LinkFriction",
    "RobotBody",
    "RobotDescriptionError",
    "RobotGeometry",
    "load_robot",
    "load_robot_geometry",
    "turning_factor",
]

#: The bundled robots by `robot.model` name, in the package's data folder `assets`.
ROBOT_MODELS: dict[str, Path] = {
    name: folder("assets") / f"{name}.urdf" for name in ("diffbot", "turtlebot3_burger", "jackal")
}
#: The default robot.
DEFAULT_URDF: Path = ROBOT_MODELS["diffbot"]
#: Gravitational acceleration [m/s²] of the world and of the traction limit.
GRAVITY = 9.81
#: Friction coefficient of the ground [-]; PyBullet multiplies it with each link's.
GROUND_FRICTION = 1.0

# Points sampled on each rim of a cylinder when measuring the footprint: the reach of a
# tilted rim is found to within radius * (1 - cos(pi / 360)), about 4e-5 of the radius.
_RIM_SAMPLES = 360


class RobotDescriptionError(BadInputError):
    """A URDF that does not describe a two-wheeled differential-drive robot.

    The message names the file and the element at fault.
    """


def turning_factor(wheelbase: float, track_width: float) -> float:
    """``χ = 1 + (l / w)²`` [-] for wheels ``l`` apart along the robot and ``w`` across
    (`RobotGeometry.skid_factor`); 1 with no wheelbase."""
    return 1.0 + (wheelbase / track_width) ** 2 if wheelbase else 1.0


@dataclass(frozen=True, slots=True)
class LinkFriction:
    """Friction coefficients of one link, from its URDF ``<contact>`` element.

    Attributes
    ----------
    link : str
        Link name.
    lateral, rolling, spinning : float
        Coulomb friction coefficient [-], rolling and spinning friction [m].
    """

    link: str
    lateral: float
    rolling: float
    spinning: float


@dataclass(frozen=True, slots=True)
class RobotGeometry:
    """What the controller and the planner need to know about the robot, read from its URDF.

    Attributes
    ----------
    urdf : pathlib.Path
        The file it was read from.
    wheel_radius : float
        Radius of the driven wheels [m].
    track_width : float
        Distance between the two wheel contact points [m].
    footprint_radius : float
        Radius of the smallest circle about the base origin that holds every collision
        shape, seen from above [m].
    left_wheel_joint, right_wheel_joint : str
        Names of the driven (continuous) joints; left is the one at positive y (the front
        one of a side's two).
    max_wheel_speed : float
        Wheel speed limit [rad/s], the smaller ``<limit velocity>`` of the two joints.
    motor_force : float
        Torque limit [N m] of each wheel's drive, the smaller ``<limit effort>``.
    stall_torque : float
        Torque [N m] the motor gives at the wheel at rest (``<motor stall_torque>``).
    no_load_speed : float
        Wheel speed [rad/s] at which the motor's torque falls to zero
        (``<motor no_load_speed>``).
    mass : float
        Total mass [kg] of every link.
    drive_load_share : float
        Fraction [-] of the robot's weight the driven wheels carry at rest: from the centre
        of mass and the other ground supports (casters), by the lever rule along x.
    yaw_inertia : float
        Moment of inertia [kg m²] of the whole robot about the vertical axis through the
        base origin (every link's ``<inertia>``, moved there by the parallel-axis rule).
    wheel_inertia : float
        Moment of inertia [kg m²] of one driven wheel about its axle (the larger of the two).
    com_height : float
        Height [m] of the centre of mass above the ground, the robot standing on its wheels.
    com_offset : float
        x [m] of the centre of mass ahead of the axle (negative behind it).
    supports : tuple of float
        x [m] ahead of the axle of each ground support other than the driven wheels (the
        collision spheres of the other links: casters).
    left_wheel_joints, right_wheel_joints : tuple of str
        Every driven joint of a side, the front one first: one, or two for a robot that
        skid-steers on four wheels (both of a side driven alike).
    wheelbase : float
        Distance [m] along x between a side's front and rear wheel; 0 with one a side.
    wheel_links : tuple of str
        Names of the driven wheels' links, the left side's first.
    friction : tuple of LinkFriction
        The friction of every link that has a ``<contact>`` element.
    """

    urdf: Path
    wheel_radius: float
    track_width: float
    footprint_radius: float
    left_wheel_joint: str
    right_wheel_joint: str
    max_wheel_speed: float
    motor_force: float
    stall_torque: float
    no_load_speed: float
    mass: float
    drive_load_share: float = 1.0
    wheel_links: tuple[str, ...] = ("", "")
    friction: tuple[LinkFriction, ...] = ()
    yaw_inertia: float = 0.0
    wheel_inertia: float = 0.0
    com_height: float = 0.0
    com_offset: float = 0.0
    supports: tuple[float, ...] = ()
    left_wheel_joints: tuple[str, ...] = ()
    right_wheel_joints: tuple[str, ...] = ()
    wheelbase: float = 0.0

    @property
    def wheels_per_side(self) -> int:
        """How many driven wheels each side has: 1, or 2 for a skid-steer robot."""
        return max(1, len(self.left_wheel_joints))

    @property
    def skid_factor(self) -> float:
        """How much wider than its track a skid-steer robot turns [-]: ``1 + (l / w)²`` for
        wheelbase ``l`` and track ``w``, 1 with one wheel a side.

        Turning, each wheel of a skid-steer robot slides sideways on the ground. With every
        wheel on Coulomb friction and an equal load, the yaw moment of the sliding wheels is
        zero only when the rims turn ``1 + (l / w)²`` times as fast as a two-wheeled robot's
        would for the same yaw rate (its wheels are at ``(±l / 2, ±w / 2)``, and a slip of
        ``ω ((χ - 1) w / 2, ±l / 2)`` balances the moments ``(χ - 1) (w / 2)²`` and
        ``(l / 2)²``): the effective track is ``χ w``.
        """
        return turning_factor(self.wheelbase, self.track_width)

    @property
    def turning_track(self) -> float:
        """The track [m] the rims turn the robot about, ``χ w`` (`skid_factor`): what turns
        a yaw rate into wheel speeds and back, as ROS's diff_drive_controller takes its
        ``wheel_separation_multiplier`` (1.5 for the Jackal); the track itself with one
        wheel a side."""
        return self.skid_factor * self.track_width

    @property
    def max_wheel_rim_speed(self) -> float:
        """Ground speed [m/s] of a wheel turning at `max_wheel_speed`."""
        return self.max_wheel_speed * self.wheel_radius

    @property
    def wheel_friction(self) -> float:
        """Friction coefficient [-] of the driven wheels on the ground (PyBullet's product)."""
        by_link = {f.link: f.lateral for f in self.friction}
        return GROUND_FRICTION * min(by_link.get(link, 1.0) for link in self.wheel_links)

    @property
    def max_accel(self) -> float:
        """Largest acceleration [m/s²] the robot can reach on a line: the smaller of what the
        two drives' torque limit pushes its mass to and what the wheels' grip transmits
        (wheel inertia and rolling friction ignored)."""
        torque = min(self.motor_force, self.stall_torque)
        motors = 2.0 * torque / (self.wheel_radius * self.mass)
        traction = self.wheel_friction * GRAVITY * self.drive_load_share
        return min(motors, traction)

    def line_torque(self, speed: float) -> float:
        """Torque [N m] the motor gives, speeding its wheel up, at wheel speed `speed`
        [rad/s] (either sign): its torque-speed line ``stall_torque · (1 - |ω| /
        no_load_speed)``, at least zero and at most `motor_force`.

        Examples
        --------
        >>> g = load_robot_geometry()
        >>> g.line_torque(0.0), round(g.line_torque(-g.no_load_speed / 2), 4), g.line_torque(40.0)
        (0.5, 0.25, 0.0)
        """
        drive = self.stall_torque * (1.0 - abs(speed) / self.no_load_speed)
        return min(self.motor_force, max(0.0, drive))

    def motor_torques(
        self, commanded: tuple[float, float], current: tuple[float, float]
    ) -> tuple[float, float]:
        """Torque [N m] each wheel motor can give towards its commanded speed [rad/s], at its
        current speed [rad/s].

        Speeding a wheel up in its direction of turning follows the motor's torque-speed line
        (`line_torque`); braking it (or reversing) gets the full torque limit `motor_force`.

        Examples
        --------
        >>> g = load_robot_geometry()
        >>> [round(t, 4) for t in g.motor_torques((30.0, 0.0), (g.no_load_speed / 2, 5.0))]
        [0.25, 0.5]
        """
        torques = []
        for target, speed in zip(commanded, current, strict=True):
            if target * speed >= 0.0 and abs(target) > abs(speed):
                torques.append(self.line_torque(speed))
            else:
                torques.append(self.motor_force)
        return torques[0], torques[1]

    def wheel_speeds(self, v: float, omega: float) -> tuple[float, float]:
        """Left and right wheel speeds [rad/s] for body speed `v` [m/s] and yaw rate `omega`
        [rad/s]: ``(v ∓ ω·turning_track/2) / r_wheel``.

        Examples
        --------
        >>> g = load_robot_geometry(DEFAULT_URDF)
        >>> [round(w, 3) for w in g.wheel_speeds(0.33, 0.0)]
        [10.0, 10.0]
        """
        half = 0.5 * omega * self.turning_track
        return ((v - half) / self.wheel_radius, (v + half) / self.wheel_radius)


# --- URDF parsing --------------------------------------------------------------------------


def _error(urdf: os.PathLike[str] | str, where: str, reason: str) -> RobotDescriptionError:
    return RobotDescriptionError(f"{os.fspath(urdf)}: {where}: {reason}")


def _floats(text: str | None, count: int, default: float = 0.0) -> tuple[float, ...]:
    if text is None:
        return (default,) * count
    values = tuple(float(v) for v in text.split())
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ValueError(f"expected {count} finite numbers, got {text!r}")
    return values


def _origin_matrix(element: ET.Element | None) -> np.ndarray:
    """The 4x4 transform of a URDF ``<origin xyz rpy>`` (rpy applied as Rz·Ry·Rx)."""
    transform = np.eye(4)
    if element is None:
        return transform
    x, y, z = _floats(element.get("xyz"), 3)
    roll, pitch, yaw = _floats(element.get("rpy"), 3)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    transform[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    transform[:3, 3] = (x, y, z)
    return transform


def _number(element: ET.Element, attribute: str, urdf, where: str) -> float:
    text = element.get(attribute)
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise _error(urdf, where, f"{attribute} must be a number, got {text!r}") from err
    if not math.isfinite(value) or value <= 0:
        raise _error(urdf, where, f"{attribute} must be finite and > 0, got {text!r}")
    return value


def _geometry_points(geometry: ET.Element, urdf, where: str) -> np.ndarray:
    """Points (homogeneous, shape (n, 4)) whose convex hull bounds a collision shape, in the
    shape's own frame; spheres are returned as their centre (their reach is added later)."""
    shape = next(iter(geometry), None)
    if shape is None:
        raise _error(urdf, where, "<geometry> is empty")
    if shape.tag == "cylinder":
        radius = _number(shape, "radius", urdf, f"{where}.cylinder")
        length = _number(shape, "length", urdf, f"{where}.cylinder")
        angle = np.linspace(0.0, 2.0 * math.pi, _RIM_SAMPLES, endpoint=False)
        rim = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1)
        top = np.column_stack([rim, np.full(len(rim), 0.5 * length), np.ones(len(rim))])
        bottom = top * [1, 1, -1, 1]
        return np.vstack([top, bottom])
    if shape.tag == "box":
        try:
            size = _floats(shape.get("size"), 3)
        except ValueError as err:
            raise _error(urdf, f"{where}.box", f"size: {err}") from err
        half = 0.5 * np.asarray(size)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.column_stack([corners * half, np.ones(8)])
    if shape.tag == "sphere":
        return np.array([[0.0, 0.0, 0.0, 1.0]])
    raise _error(
        urdf,
        where,
        f"<{shape.tag}> collision shapes are not supported; use cylinder, box "
        "or sphere, or give the footprint as robot.radius in the scenario",
    )


def _link_transforms(root: ET.Element, base: str, urdf) -> dict[str, np.ndarray]:
    """Transform from each link frame to the base frame, with every joint at zero."""
    children: dict[str, list[tuple[str, np.ndarray]]] = {}
    for joint in root.findall("joint"):
        parent = joint.find("parent")
        child = joint.find("child")
        if parent is None or child is None:
            raise _error(urdf, f"joint {joint.get('name')!r}", "needs <parent> and <child>")
        try:
            origin = _origin_matrix(joint.find("origin"))
        except ValueError as err:
            raise _error(urdf, f"joint {joint.get('name')!r}.origin", str(err)) from err
        children.setdefault(parent.get("link", ""), []).append((child.get("link", ""), origin))
    transforms = {base: np.eye(4)}
    pending = [base]
    while pending:
        above = pending.pop()
        for below, origin in children.get(above, []):
            transforms[below] = transforms[above] @ origin
            pending.append(below)
    return transforms


def _collision_reach(link: ET.Element, to_base: np.ndarray, urdf) -> float:
    """Largest horizontal distance [m] from the base origin to the link's collision shapes."""
    reach = 0.0
    name = link.get("name")
    for index, collision in enumerate(link.findall("collision")):
        where = f"link {name!r}.collision[{index}]"
        geometry = collision.find("geometry")
        if geometry is None:
            raise _error(urdf, where, "missing <geometry>")
        try:
            frame = to_base @ _origin_matrix(collision.find("origin"))
        except ValueError as err:
            raise _error(urdf, f"{where}.origin", str(err)) from err
        points = _geometry_points(geometry, urdf, f"{where}.geometry") @ frame.T
        extra = 0.0
        sphere = geometry.find("sphere")
        if sphere is not None:
            extra = _number(sphere, "radius", urdf, f"{where}.geometry.sphere")
        reach = max(reach, float(np.hypot(points[:, 0], points[:, 1]).max()) + extra)
    return reach


def _wheel_radius(link: ET.Element, urdf) -> float:
    name = link.get("name")
    for collision in link.findall("collision"):
        cylinder = collision.find("geometry/cylinder")
        if cylinder is not None:
            return _number(cylinder, "radius", urdf, f"link {name!r}.collision.cylinder")
    raise _error(urdf, f"link {name!r}", "a driven wheel needs a cylinder collision shape")


def _link_friction(link: ET.Element, urdf) -> LinkFriction | None:
    contact = link.find("contact")
    if contact is None:
        return None
    name = link.get("name", "")
    values = {}
    for key in ("lateral_friction", "rolling_friction", "spinning_friction"):
        element = contact.find(key)
        text = element.get("value") if element is not None else "0"
        try:
            value = float(text)  # type: ignore[arg-type]
        except (TypeError, ValueError) as err:
            raise _error(urdf, f"link {name!r}.contact.{key}", f"not a number: {text!r}") from err
        if not (math.isfinite(value) and value >= 0):
            raise _error(urdf, f"link {name!r}.contact.{key}", f"must be >= 0, got {text!r}")
        values[key] = value
    return LinkFriction(
        name, values["lateral_friction"], values["rolling_friction"], values["spinning_friction"]
    )


@dataclass(frozen=True, slots=True)
class _Wheel:
    joint: str
    link: str
    position: np.ndarray
    radius: float
    max_speed: float
    effort: float
    stall_torque: float
    no_load_speed: float


def _wheel(joint: ET.Element, links, transforms, urdf) -> _Wheel:
    """A driven wheel: its joint must turn the wheel about +y (forward is +x)."""
    name = joint.get("name", "")
    child_element = joint.find("child")
    child = child_element.get("link", "") if child_element is not None else ""
    if child not in links or child not in transforms:
        raise _error(urdf, f"joint {name!r}.child", f"unknown link {child!r}")
    axis_element = joint.find("axis")
    try:
        # URDF's default axis is x.
        axis = _floats(axis_element.get("xyz") if axis_element is not None else "1 0 0", 3)
    except ValueError as err:
        raise _error(urdf, f"joint {name!r}.axis", str(err)) from err
    axis_in_base = transforms[child][:3, :3] @ np.asarray(axis)
    norm = float(np.linalg.norm(axis_in_base))
    if norm == 0 or abs(axis_in_base[1] - norm) > 1e-6 * norm:
        raise _error(urdf, f"joint {name!r}.axis", "a driven wheel must turn about +y")
    limit = joint.find("limit")
    if limit is None:
        raise _error(urdf, f"joint {name!r}", "a driven wheel needs <limit effort velocity>")
    max_speed = _number(limit, "velocity", urdf, f"joint {name!r}.limit")
    effort = _number(limit, "effort", urdf, f"joint {name!r}.limit")
    motor = joint.find("motor")
    stall, no_load = effort, max_speed
    if motor is not None:
        stall = _number(motor, "stall_torque", urdf, f"joint {name!r}.motor")
        no_load = _number(motor, "no_load_speed", urdf, f"joint {name!r}.motor")
        if no_load < max_speed:
            raise _error(
                urdf, f"joint {name!r}.motor", f"no_load_speed {no_load:g} is below the "
                f"joint's velocity limit {max_speed:g}: the wheel could never reach it",
            )  # fmt: skip
    return _Wheel(
        joint=name,
        link=child,
        position=transforms[child][:3, 3],
        radius=_wheel_radius(links[child], urdf),
        max_speed=max_speed,
        effort=effort,
        stall_torque=stall,
        no_load_speed=no_load,
    )


@dataclass(frozen=True, slots=True)
class _Inertial:
    """One link's ``<inertial>``: its mass [kg], frame in the base frame, and inertia tensor
    [kg m²] about its centre of mass in the base frame's axes."""

    link: str
    mass: float
    position: np.ndarray
    inertia: np.ndarray


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _inertials(links, transforms, urdf) -> list[_Inertial]:
    """Every link's ``<inertial>``, moved into the base frame (a missing ``<inertia>`` is a
    point mass)."""
    found = []
    for name, link in links.items():
        inertial = link.find("inertial")
        if inertial is None or name not in transforms:
            continue
        mass_element = inertial.find("mass")
        if mass_element is None:
            raise _error(urdf, f"link {name!r}.inertial", "missing <mass>")
        mass = _number(mass_element, "value", urdf, f"link {name!r}.inertial.mass")
        try:
            frame = transforms[name] @ _origin_matrix(inertial.find("origin"))
        except ValueError as err:
            raise _error(urdf, f"link {name!r}.inertial.origin", str(err)) from err
        tensor = np.zeros((3, 3))
        element = inertial.find("inertia")
        if element is not None:
            values = {}
            for key in _INERTIA_KEYS:
                text = element.get(key, "0")
                try:
                    values[key] = float(text)
                except ValueError as err:
                    where = f"link {name!r}.inertial.inertia"
                    raise _error(urdf, where, f"{key} must be a number, got {text!r}") from err
            tensor = np.array([
                [values["ixx"], values["ixy"], values["ixz"]],
                [values["ixy"], values["iyy"], values["iyz"]],
                [values["ixz"], values["iyz"], values["izz"]],
            ])  # fmt: skip
        rotation = frame[:3, :3]
        found.append(_Inertial(name, mass, frame[:3, 3], rotation @ tensor @ rotation.T))
    if sum(item.mass for item in found) <= 0:
        raise _error(urdf, "robot", "no link has an <inertial> mass")
    return found


def _mass_and_centre(inertials: list[_Inertial]) -> tuple[float, np.ndarray]:
    """Total mass [kg] and centre of mass [m] in the base frame."""
    total = float(sum(item.mass for item in inertials))
    moment = np.sum([item.mass * item.position for item in inertials], axis=0)
    return total, moment / total


def _yaw_inertia(inertials: list[_Inertial]) -> float:
    """Moment of inertia [kg m²] about the base frame's z axis through its origin."""
    return float(
        sum(
            item.inertia[2, 2] + item.mass * (item.position[0] ** 2 + item.position[1] ** 2)
            for item in inertials
        )
    )


def _supports(links, transforms, wheels) -> tuple[float, ...]:
    """x [m] of the ground supports other than the driven wheels (the collision spheres of
    the other links, casters), relative to the axle."""
    wheel_links = {wheel.link for wheel in wheels}
    axle = float(np.mean([wheel.position[0] for wheel in wheels]))
    return tuple(
        float((transforms[name] @ _origin_matrix(collision.find("origin")))[0, 3]) - axle
        for name, link in links.items()
        if name not in wheel_links and name in transforms
        for collision in link.findall("collision")
        if collision.find("geometry/sphere") is not None
    )


def _drive_load_share(supports: tuple[float, ...], com_offset: float) -> float:
    """Share of the weight on the driven wheels: the lever rule along x between the axle
    and the mean x of the other ground supports."""
    if not supports:
        return 1.0
    caster = float(np.mean(supports))
    if abs(caster) < 1e-9:
        return 1.0
    return float(min(1.0, max(0.0, (com_offset - caster) / -caster)))


def load_robot_geometry(
    urdf: str | os.PathLike[str] = DEFAULT_URDF,
    *,
    max_bytes: int = megabytes(DEFAULT_MAX_URDF_MB),
) -> RobotGeometry:
    """Read a differential-drive robot's geometry and motor limits from its URDF.

    The driven wheels are the robot's two ``continuous`` joints; the one at positive y in
    the base frame is the left wheel. Their axes must be parallel to y.

    Parameters
    ----------
    urdf : str or path-like
        The URDF file; default the bundled `DEFAULT_URDF`.
    max_bytes : int
        Largest file [bytes] read (see `sim.core.resources.read_bounded`); the XML is parsed
        in time linear in its size.

    Returns
    -------
    RobotGeometry

    Raises
    ------
    OSError
        If the file cannot be read.
    sim.core.resources.FileTooLargeError
        If it holds more than `max_bytes`.
    xml.etree.ElementTree.ParseError
        If it is not XML.
    RobotDescriptionError
        If it does not describe a robot with two driven wheels of one radius.

    Examples
    --------
    >>> g = load_robot_geometry()
    >>> g.wheel_radius, g.track_width, round(g.footprint_radius, 6)
    (0.033, 0.16, 0.1)
    """
    path = Path(urdf)
    root = parse_xml(read_bounded(path, max_bytes))
    if root.tag != "robot":
        raise _error(path, "root", f"expected <robot>, got <{root.tag}>")
    links = {link.get("name", ""): link for link in root.findall("link")}
    child_links = {child.get("link") for child in root.findall("joint/child")}
    roots = [name for name in links if name not in child_links]
    if len(roots) != 1:
        raise _error(path, "robot", f"expected one root link, found {roots}")
    transforms = _link_transforms(root, roots[0], path)

    driven = [joint for joint in root.findall("joint") if joint.get("type") == "continuous"]
    if len(driven) not in (2, 4):
        names = [joint.get("name") for joint in driven]
        raise _error(
            path, "robot", f"expected 2 continuous wheel joints (or 4, two a side), found {names}"
        )
    wheels = sorted((_wheel(joint, links, transforms, path) for joint in driven),
                    key=lambda wheel: wheel.position[1])  # fmt: skip
    half = len(wheels) // 2
    # Each side's wheels, front first.
    rights = sorted(wheels[:half], key=lambda wheel: -wheel.position[0])
    lefts = sorted(wheels[half:], key=lambda wheel: -wheel.position[0])
    left, right = lefts[0], rights[0]
    if not left.position[1] > right.position[1]:
        raise _error(path, "robot", "the two wheels must sit at different y")
    for side in (lefts, rights):
        if abs(side[0].position[1] - side[-1].position[1]) > 1e-6:
            raise _error(path, "robot", "the two wheels of a side must sit at one y")
    if len(wheels) == 4:
        if not lefts[0].position[1] > 0 > rights[0].position[1]:
            raise _error(path, "robot", "two wheels must sit on either side of the base")
        spans = [side[0].position[0] - side[1].position[0] for side in (lefts, rights)]
        if min(spans) <= 1e-6 or abs(spans[0] - spans[1]) > 1e-6:
            raise _error(path, "robot", "the front and rear wheels must be one wheelbase apart")
        if abs(lefts[0].position[0] - rights[0].position[0]) > 1e-6:
            raise _error(path, "robot", "the left and right wheels must sit at one x")
    radii = {round(wheel.radius, 9) for wheel in wheels}
    if len(radii) > 1:
        raise _error(path, "robot", f"wheel radii differ: {' and '.join(map(str, sorted(radii)))}")

    footprint = max(
        _collision_reach(link, transforms[name], path)
        for name, link in links.items()
        if name in transforms
    )
    friction = tuple(f for link in links.values() if (f := _link_friction(link, path)) is not None)
    inertials = _inertials(links, transforms, path)
    mass, centre = _mass_and_centre(inertials)
    # A wheel spins about its axle, the base frame's y axis (checked by `_wheel`).
    wheel_links = {wheel.link for wheel in wheels}
    spins = [item.inertia[1, 1] for item in inertials if item.link in wheel_links]
    axle_height = float(np.mean([wheel.position[2] for wheel in wheels]))
    supports = _supports(links, transforms, wheels)
    com_offset = float(centre[0] - np.mean([wheel.position[0] for wheel in wheels]))
    return RobotGeometry(
        urdf=path,
        wheel_radius=left.radius,
        track_width=float(np.hypot(*(left.position[:2] - right.position[:2]))),
        # Rounded so that a radius written as 0.1 reads back as 0.1.
        footprint_radius=round(footprint, 12),
        left_wheel_joint=left.joint,
        right_wheel_joint=right.joint,
        max_wheel_speed=min(wheel.max_speed for wheel in wheels),
        motor_force=min(wheel.effort for wheel in wheels),
        stall_torque=min(wheel.stall_torque for wheel in wheels),
        no_load_speed=min(wheel.no_load_speed for wheel in wheels),
        mass=mass,
        drive_load_share=_drive_load_share(supports, com_offset),
        wheel_links=tuple(wheel.link for wheel in (*lefts, *rights)),
        friction=friction,
        yaw_inertia=_yaw_inertia(inertials),
        wheel_inertia=float(max(spins, default=0.0)),
        com_height=float(centre[2] - axle_height + left.radius),
        com_offset=com_offset,
        supports=supports,
        left_wheel_joints=tuple(wheel.joint for wheel in lefts),
        right_wheel_joints=tuple(wheel.joint for wheel in rights),
        wheelbase=float(lefts[0].position[0] - lefts[-1].position[0]),
    )


# --- the robot in a PyBullet client ------------------------------------------------------------

# What PyBullet puts before each piece of a message it prints: ``b3Error[file.cpp,121]:``.
_B3_PREFIX = re.compile(r"b3(?:Error|Warning|Printf)\[[^\]]*\]:")


@dataclass(frozen=True, slots=True)
class RobotBody:
    """A robot loaded into one PyBullet client.

    Attributes
    ----------
    client : int
        The PyBullet physics client id.
    body : int
        The robot's body id in that client.
    wheel_joints : tuple of int
        Joint indices of the left and right wheel (the front ones of a skid-steer robot).
    geometry : RobotGeometry
        What was read from the URDF.
    inertial_offset : tuple of float
        Position [m] of the base's centre of mass in the base link frame: PyBullet reports
        the base pose at the centre of mass, the robot's reference point is the link origin.
    inertial_orientation : tuple of float
        Orientation (quaternion x, y, z, w) of the base's inertial frame in the link frame.
    """

    client: int
    body: int
    wheel_joints: tuple[int, int]
    geometry: RobotGeometry
    inertial_offset: tuple[float, float, float]
    inertial_orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    side_joints: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())

    @property
    def driven_joints(self) -> tuple[int, ...]:
        """Every driven joint: the left side's, then the right side's."""
        left, right = self.side_joints or ((self.wheel_joints[0],), (self.wheel_joints[1],))
        return (*left, *right) if left else self.wheel_joints


def load_robot(
    client: int,
    geometry: RobotGeometry,
    position: tuple[float, float] = (0.0, 0.0),
    heading: float = 0.0,
) -> RobotBody:
    """Load the robot of `geometry` into PyBullet `client`, standing on the ground.

    The URDF is loaded with implicit cylinders (tessellated wheels make it drift) and its
    own inertias. The default joint motors are switched off; the wheels then get velocity
    motors with the URDF's effort limit, holding zero speed, and every link gets the
    friction of its ``<contact>`` element.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    geometry : RobotGeometry
        The robot, as `load_robot_geometry` read it.
    position : tuple of float
        Start position (x, y) [m] of the base origin (the wheel axle's midpoint).
    heading : float
        Start heading [rad], counter-clockwise from +x.

    Returns
    -------
    RobotBody

    Raises
    ------
    RobotDescriptionError
        If PyBullet cannot load the URDF (it may have changed or gone since it was read).
    """
    import pybullet

    height = geometry.wheel_radius
    orientation = pybullet.getQuaternionFromEuler((0.0, 0.0, heading))
    # PyBullet prints why it refuses a URDF, in pieces on stdout: they become the message.
    with captured(1, 2) as printed:
        try:
            body = pybullet.loadURDF(
                os.fspath(geometry.urdf),
                (position[0], position[1], height),
                orientation,
                flags=pybullet.URDF_USE_IMPLICIT_CYLINDER | pybullet.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=client,
            )
            refused = None
        except pybullet.error as err:
            refused = err
    if refused is not None:
        why = " ".join(" ".join(_B3_PREFIX.split(printed[0])).split())
        reason = f"PyBullet cannot load it: {refused}" + (f" ({why})" if why else "")
        raise _error(geometry.urdf, "robot", reason) from refused
    joints_by_name: dict[str, int] = {}
    links_by_name: dict[str, int] = {}
    base_name = pybullet.getBodyInfo(body, physicsClientId=client)[0].decode()
    links_by_name[base_name] = -1
    for index in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, index, physicsClientId=client)
        joints_by_name[info[1].decode()] = index
        links_by_name[info[12].decode()] = index
        if info[2] in (pybullet.JOINT_REVOLUTE, pybullet.JOINT_PRISMATIC):
            pybullet.setJointMotorControl2(
                body, index, pybullet.VELOCITY_CONTROL, targetVelocity=0.0, force=0.0,
                physicsClientId=client,
            )  # fmt: skip
    wheels = (joints_by_name[geometry.left_wheel_joint], joints_by_name[geometry.right_wheel_joint])
    left, right = (
        tuple(joints_by_name[name] for name in names) or (wheel,)
        for names, wheel in zip(
            (geometry.left_wheel_joints, geometry.right_wheel_joints), wheels, strict=True
        )
    )
    sides = (left, right)
    driven = (*sides[0], *sides[1])
    pybullet.setJointMotorControlArray(
        body, driven, pybullet.VELOCITY_CONTROL, targetVelocities=(0.0,) * len(driven),
        forces=(geometry.motor_force,) * len(driven), physicsClientId=client,
    )  # fmt: skip
    for friction in geometry.friction:
        pybullet.changeDynamics(
            body, links_by_name[friction.link], lateralFriction=friction.lateral,
            rollingFriction=friction.rolling, spinningFriction=friction.spinning,
            physicsClientId=client,
        )  # fmt: skip
    # PyBullet's default damping is a drag no motor model accounts for.
    pybullet.changeDynamics(body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
    dynamics = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)
    offset, orientation = dynamics[3], dynamics[4]
    return RobotBody(
        client=client,
        body=body,
        wheel_joints=wheels,
        geometry=geometry,
        inertial_offset=(float(offset[0]), float(offset[1]), float(offset[2])),
        inertial_orientation=(
            float(orientation[0]),
            float(orientation[1]),
            float(orientation[2]),
            float(orientation[3]),
        ),
        side_joints=sides,
    )
