"""The mutation runner's sample: a fixed share of the mutants, and the score's interval."""

import importlib.util
import math
import sys
from dataclasses import dataclass

import pytest

from tests import ROOT

TOOL = ROOT / "tools" / "mutation"


@pytest.fixture(scope="module")
def runner():
    sys.path.insert(0, str(TOOL))
    try:
        spec = importlib.util.spec_from_file_location("mutation_run", TOOL / "run.py")
        module = importlib.util.module_from_spec(spec)
        # Its dataclasses look their module up by name.
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop("mutation_run", None)
        sys.path.remove(str(TOOL))


@dataclass(frozen=True)
class Spec:
    """What `_sampled` reads of cosmic-ray's MutationSpec."""

    operator_name: str
    occurrence: int
    start_pos: tuple[int, int]
    end_pos: tuple[int, int]


SPECS = [
    Spec(f"core/ReplaceComparisonOperator_{k % 7}", k % 3, (k, k % 40), (k, k % 40 + 3))
    for k in range(4000)
]


@pytest.mark.parametrize("fraction", [0.1, 0.3, 0.75])
def test_a_sample_takes_its_share_and_always_the_same_mutants(runner, fraction):
    chosen = [spec for spec in SPECS if runner._sampled(spec, fraction)]
    # A binomial count of 4000 draws stays within 4 standard deviations of its mean.
    spread = 4 * math.sqrt(len(SPECS) * fraction * (1 - fraction))
    assert abs(len(chosen) - fraction * len(SPECS)) < spread
    assert chosen == [spec for spec in SPECS if runner._sampled(spec, fraction)]
    # A larger share keeps every mutant of a smaller one.
    assert set(chosen) <= {spec for spec in SPECS if runner._sampled(spec, fraction + 0.1)}


def test_a_whole_sample_is_every_mutant(runner):
    assert all(runner._sampled(spec, 1.0) for spec in SPECS)


def test_the_wilson_interval_is_its_closed_form(runner):
    z = 1.96
    # All caught: the interval runs from n / (n + z^2) to 1.
    assert runner._wilson_interval(10, 10) == pytest.approx((10 / (10 + z * z), 1.0))
    assert runner._wilson_interval(0, 10) == pytest.approx((0.0, z * z / (10 + z * z)))
    # 95 of 100: the interval tables give 88.82 % to 97.85 %.
    assert runner._wilson_interval(95, 100) == pytest.approx((0.8882, 0.9785), abs=1e-4)
    assert runner._wilson_interval(0, 0) == (0.0, 1.0)
