"""What `exact` keeps of a fan, checked tangent by tangent against the field's own scalar
queries: each is a true tangent, leaves and reaches free boundary, and passes the disks
near both its ends. The search would find the same paths if the check against those disks
let a tangent through (the deferred check of each tangent is the arbiter), so only this
catches one that stops working."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings

from planner import exact
from planner.budget import Budget
from planner.geometry import segment_distances
from planner.obstacles import ObstacleField
from tests.planner.test_exact_sight import jittered_lattice
from tests.strategies import problems

#: Points this close to the edge of a blocked arc [rad], or tangents this close to a disk's
#: reach (in units of the field's tolerance), may round either way.
EDGE = 1e-9
REACH_MARGIN = 2.0


def searched(problem):
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    search.run()
    return field, search


def blocked_deep_inside(field: ObstacleField, circle: int, angle: float) -> bool:
    return all(field.point_blocked(circle, angle + d) for d in (-EDGE, 0.0, EDGE))


def misfits(field: ObstacleField, search) -> list[str]:
    """Every kept tangent of every fan that is not what the fan promises."""
    centers, radii, tol = field.disks.centers, field.disks.radii, field.tol
    found = []
    for (origin, side), index in search.fan_index.items():
        fan = search.fans[index]
        c1 = field.start if origin < 0 else centers[origin]
        r1 = 0.0 if origin < 0 else radii[origin]
        for k in range(len(fan.circles)):
            circle, start, end = int(fan.circles[k]), fan.starts[k], fan.ends[k]
            name = f"{origin}/{side} -> {circle}/{fan.sides[k]}"
            c2 = field.goal if circle < 0 else centers[circle]
            r2 = 0.0 if circle < 0 else radii[circle]
            # A tangent: it touches both circles where it is perpendicular to their radii.
            along = end - start
            for centre, radius, point in ((c1, r1, start), (c2, r2, end)):
                scale = max(radius, 1.0)
                if abs(math.dist(point, centre) - radius) > 1e-9 * scale:
                    found.append(f"{name}: an end is off its circle")
                if radius > 0 and abs(np.dot(point - centre, along)) > 1e-9 * scale * max(
                    np.linalg.norm(along), 1.0
                ):
                    found.append(f"{name}: not tangent")
            if circle >= 0 and blocked_deep_inside(field, circle, fan.arrival_angles[k]):
                found.append(f"{name}: reaches a point inside another disk")
            if origin >= 0 and blocked_deep_inside(field, origin, fan.departure_angles[k]):
                found.append(f"{name}: leaves from a point inside another disk")
            # The disks surely among the LOCAL_DISKS nearest each end's centre.
            for centre in (c1, c2):
                distance = np.hypot(*(centers - centre).T)
                if len(distance) > exact.LOCAL_DISKS:
                    near = (
                        distance
                        < np.partition(distance, exact.LOCAL_DISKS - 1)[exact.LOCAL_DISKS - 1]
                    )
                else:
                    near = np.ones(len(distance), dtype=bool)
                gap = segment_distances(start, end, centers[near]) - radii[near]
                if (gap < -REACH_MARGIN * tol).any():
                    found.append(f"{name}: enters a disk near its ends")
    return found


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_disks=40))
def test_every_tangent_a_fan_keeps_is_one_from_free_boundary_to_free_boundary(problem):
    field, search = searched(problem)
    assert misfits(field, search) == []


def test_the_fans_of_a_dense_field_are_sound():
    problem = jittered_lattice(8, (0.3, 0.5), seed=5)
    field, search = searched(problem)
    assert len(search.fans) > 5
    assert misfits(field, search) == []
