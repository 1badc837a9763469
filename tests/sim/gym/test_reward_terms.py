"""The reward's terms: the defaults docs/gym.md states, each term's sign and weight, and the
weights refused or taken as given."""

from __future__ import annotations

import math

import pytest

from sim.gym.interface import GymInputError, RewardWeights


def _documented(progress: float, elapsed: float, new_contacts: int, arrived: bool) -> float:
    """docs/gym.md: progress 1 per metre, time 0.1 per second, collision 10 per new contact
    episode, arrival 10."""
    return 1.0 * progress - 0.1 * elapsed - 10.0 * new_contacts + 10.0 * arrived


@pytest.mark.parametrize(
    ("progress", "elapsed", "new_contacts", "arrived"),
    [(0.3, 0.1, 0, False), (-0.2, 0.25, 1, False), (0.05, 0.1, 3, True), (0.0, 0.0, 0, True)],
)
def test_the_default_weights_are_the_documented_ones(progress, elapsed, new_contacts, arrived):
    terms = RewardWeights().terms(
        progress=progress, elapsed=elapsed, new_contacts=new_contacts, arrived=arrived
    )
    assert sum(terms.values()) == pytest.approx(
        _documented(progress, elapsed, new_contacts, arrived)
    )
    assert RewardWeights.of(None) == RewardWeights()
    assert RewardWeights() == RewardWeights(progress=1.0, arrival=10.0, collision=10.0, time=0.1)


def test_each_term_carries_its_own_weight_and_sign():
    weights = RewardWeights(progress=3.0, arrival=7.0, collision=2.0, time=0.5)
    terms = weights.terms(progress=-0.5, elapsed=0.4, new_contacts=3, arrived=False)
    assert terms == pytest.approx(
        {"progress": -1.5, "time": -0.2, "collision": -6.0, "arrival": 0.0}
    )
    terms = weights.terms(progress=0.0, elapsed=0.0, new_contacts=0, arrived=True)
    assert terms == {"progress": 0.0, "time": -0.0, "collision": 0.0, "arrival": 7.0}
    # A negative weight turns a penalty into a bonus: the sign is the formula's, not the weight's.
    bonus = RewardWeights(collision=-1.0, time=-2.0)
    terms = bonus.terms(progress=0.0, elapsed=0.5, new_contacts=1, arrived=False)
    assert (terms["collision"], terms["time"]) == pytest.approx((1.0, 1.0))


def test_one_new_contact_costs_the_collision_weight_and_none_costs_nothing():
    weights = RewardWeights(collision=4.0)
    one = weights.terms(progress=0.0, elapsed=0.1, new_contacts=1, arrived=False)
    none = weights.terms(progress=0.0, elapsed=0.1, new_contacts=0, arrived=False)
    assert one["collision"] == -4.0
    assert none["collision"] == 0.0 and math.copysign(1.0, none["collision"]) == 1.0


def test_weights_given_whole_or_in_part():
    given = RewardWeights(progress=2.0)
    assert RewardWeights.of(given) is given
    assert RewardWeights.of({}) == RewardWeights()
    assert RewardWeights.of({"arrival": 0, "collision": 1.5}) == RewardWeights(
        arrival=0.0, collision=1.5
    )


@pytest.mark.parametrize("name", ["progress", "arrival", "collision", "time"])
@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, True, None, "1"])
def test_every_weight_is_checked(name, value):
    with pytest.raises(GymInputError, match=f"reward.{name}: must be"):
        RewardWeights(**{name: value})


@pytest.mark.parametrize("name", ["progress", "arrival", "collision", "time"])
def test_every_weight_may_be_any_finite_number(name):
    for value in (0, -3, 1e300, -0.5):
        assert getattr(RewardWeights(**{name: value}), name) == value


def test_an_unknown_weight_is_named_with_the_known_ones():
    with pytest.raises(
        GymInputError, match="'speed'; the weights are progress, arrival, collision, time"
    ):
        RewardWeights.of({"progress": 1.0, "speed": 2.0})


def test_the_first_unknown_weight_is_named_and_the_terms_are_named_too():
    with pytest.raises(GymInputError, match="unknown weight 'speed'"):
        RewardWeights.of({"speed": 1.0, "comfort": 2.0})
    with pytest.raises(TypeError):
        RewardWeights().terms(1.0, 0.1, 0, False)
