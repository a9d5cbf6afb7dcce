"""Parameter criteria: signed margins and the printed-precision rule."""

from decimal import Decimal

import numpy as np
import pytest

from actuator_design.domain.envelope import get_envelope
from actuator_design.work.compare.parameter_criteria import (
    parameter_criterion, printed_thresholds, round_printed,
)


@pytest.fixture(scope="module")
def env():
    return get_envelope("klute2002")


@pytest.mark.parametrize("value, decimals, expected", [
    (28.23, 1, "28.2"), (28.25, 1, "28.3"), (8.95, 1, "9.0"), (-3.45, 1, "-3.5"), (-13.55, 1, "-13.6"),
    (0.405, 2, "0.41"), (0.415, 2, "0.42"), (0.115, 2, "0.12"), (-0.005, 2, "-0.01"),
])
def test_round_printed_is_half_away_from_zero_on_the_decimal_value(value, decimals, expected):
    assert round_printed(value, decimals) == Decimal(expected)


@pytest.mark.parametrize("printed", [("9.0", "28.2"), ("-13.5", "-4.5"), ("-14.0", "-3.5"), ("0.12", "0.41"),
                                     ("-0.05", "0.05"), ("3000", "4000")])
def test_thresholds_agree_with_decimal_rounding(printed):
    t_lo, inc_lo, t_hi, inc_hi = printed_thresholds(printed)
    lo, hi = Decimal(printed[0]), Decimal(printed[1])
    d_lo, d_hi = -lo.as_tuple().exponent, -hi.as_tuple().exponent
    rng = np.random.default_rng(3)
    edges = [float(lo) - 0.5 * 10.0 ** -d_lo, float(hi) + 0.5 * 10.0 ** -d_hi, float(lo), float(hi)]
    values = list(rng.uniform(float(lo) - 1, float(hi) + 1, 2000)) + edges
    values += [np.nextafter(e, s) for e in edges for s in (-np.inf, np.inf)]
    for v in values:
        by_rounding = round_printed(v, d_lo) >= lo and round_printed(v, d_hi) <= hi
        by_threshold = (v >= t_lo if inc_lo else v > t_lo) and (v <= t_hi if inc_hi else v < t_hi)
        assert by_rounding == by_threshold, v


def test_human_k2_meets_the_printed_bound_but_not_the_exact_one(env):
    printed = parameter_criterion("k2", 28.23, env, "printed")
    exact = parameter_criterion("k2", 28.23, env, "exact")
    assert printed.passed and printed.margin == 0.0 and printed.details["compared_value"] == 28.2
    assert not exact.passed
    assert exact.margin == pytest.approx(-(28.23 - 28.2) / (28.2 - 9.0), rel=1e-12)
    assert not parameter_criterion("k2", 28.25, env, "printed").passed


@pytest.mark.parametrize("value, expected", [(-9.0, 0.5), (-4.5, 0.0), (-13.5, 0.0), (-6.75, 0.25),
                                             (-18.0, -0.5), (0.0, -0.5)])
def test_margin_is_distance_to_nearest_bound_over_width(env, value, expected):
    c = parameter_criterion("k1", value, env, "exact")
    assert c.margin == pytest.approx(expected, abs=1e-12)
    assert c.passed == (expected >= 0)
    assert c.name == "force_length.parameter.k1" and c.where == "eq 3a" and c.bound == (-13.5, -4.5)


def test_failure_message_names_value_bound_and_equation(env):
    c = parameter_criterion("a_rel", 0.81, env, "printed")
    assert not c.passed
    assert "0.81" in c.message and "0.41" in c.message and "3d" in c.message
