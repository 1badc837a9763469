"""``testbed schema --robots``: every bundled robot with the limits its URDF gives."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree

import pytest

from sim.cli import main
from sim.core.robot import ROBOT_MODELS


def _rows(text: str) -> dict[str, list[float]]:
    rows = {}
    for line in text.splitlines()[2:]:
        name, *numbers = (cell.strip() for cell in line.strip("|").split("|"))
        rows[name.strip("`")] = [float(n) for n in numbers]
    return rows


def test_every_bundled_robot_is_listed_with_its_urdf_limits(capsys):
    assert main(["schema", "--robots"]) == 0
    rows = _rows(capsys.readouterr().out)
    assert sorted(rows) == sorted(ROBOT_MODELS)
    for name, (wheel, _, _, _, top, cruise, torque, *_) in rows.items():
        joints = ElementTree.parse(ROBOT_MODELS[name]).getroot().findall("joint")
        limits = [j.find("limit") for j in joints if j.get("type") == "continuous"]
        # Read from the file here: the drives' speed and torque limits, the smaller of two.
        # The table prints 3 significant digits: within half a unit of the third, 0.5 %.
        digits = 5e-3
        speed = min(float(x.get("velocity")) for x in limits) * wheel
        assert top == pytest.approx(speed, rel=digits)
        assert torque == pytest.approx(min(float(x.get("effort")) for x in limits), rel=digits)
        assert cruise == pytest.approx(0.9 * speed, rel=digits)
    # The BARN challenge drives the Jackal at its 2 m/s.
    assert rows["jackal"][5] >= 2.0


def test_the_accelerations_are_the_speed_profile_s_and_within_the_grip(capsys):
    from sim.core.drive import DriveModel
    from sim.core.robot import GRAVITY, load_robot_geometry

    assert main(["schema", "--robots"]) == 0
    rows = _rows(capsys.readouterr().out)
    for name, numbers in rows.items():
        from_rest, lateral = numbers[-2:]
        geometry = load_robot_geometry(ROBOT_MODELS[name])
        model = DriveModel.of(geometry)
        line = min(model.torque_acceleration(0.0, 0.0), model.traction_acceleration(0.0, 0.0))
        assert from_rest == pytest.approx(line, rel=5e-3)
        assert lateral == pytest.approx(model.lateral_acceleration, rel=5e-3)
        # No wheel pushes harder than its grip with the whole weight on it, within the
        # profile's 90 %.
        grip = 0.9 * geometry.wheel_friction * GRAVITY
        assert 0 < from_rest <= grip * 1.005 and 0 < lateral <= grip * 1.005
