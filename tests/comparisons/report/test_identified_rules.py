"""The identification rules hold and fail on made-up numbers."""

from __future__ import annotations

import math

import pytest

from comparisons.report._rules import (
    GRADIENT_GAIN,
    closest_rule,
    gradient_helps_rule,
    stencil_sign_rule,
)


def test_closest_rule_holds_when_the_expected_model_is_closest() -> None:
    v = closest_rule({"cauchy": 0.03, "homogenized": 0.06}, "cauchy")
    assert v.holds
    assert v["closest"] == "cauchy" and v["runner_up"] == "homogenized"
    assert v["margin"] == pytest.approx(2.0)
    assert v["expected"] == 0.03


def test_closest_rule_fails_when_beaten_or_missing() -> None:
    v = closest_rule({"cauchy": 0.03, "homogenized": 0.002}, "cauchy")
    assert not v.holds and v["closest"] == "homogenized"
    assert not closest_rule({"homogenized": 0.002}, "second_gradient").holds
    assert not closest_rule({}, "cauchy").holds


def test_closest_rule_ignores_non_finite_values() -> None:
    v = closest_rule({"cauchy": float("nan"), "homogenized": 0.01}, "homogenized")
    assert v.holds and v["runner_up"] is None and math.isinf(v["margin"])


def test_gradient_helps_when_some_length_beats_the_cauchy_limit() -> None:
    v = gradient_helps_rule([(0.6, 0.02), (0.01, 0.04), (1.2, 0.03)])
    assert v.holds
    assert v["smallest"] == 0.01 and v["best_length"] == 0.6
    assert v["gain"] == pytest.approx(0.5)


def test_gradient_does_not_help_when_the_smallest_length_is_best() -> None:
    v = gradient_helps_rule([(0.01, 0.043), (0.25, 0.06), (1.0, 0.17)])
    assert not v.holds and v["best_length"] == 0.01 and v["gain"] == 0.0


def test_gradient_gain_below_the_threshold_does_not_count() -> None:
    r0 = 0.05
    small = r0 * (1 - 0.5 * GRADIENT_GAIN)
    assert not gradient_helps_rule([(0.01, r0), (0.3, small)]).holds
    enough = r0 * (1 - 2 * GRADIENT_GAIN)
    assert gradient_helps_rule([(0.01, r0), (0.3, enough)]).holds


def test_gradient_rule_needs_a_profile() -> None:
    assert not gradient_helps_rule([(0.01, 0.04)]).holds
    assert not gradient_helps_rule([]).holds


def test_stencil_sign_rule_agrees_and_disagrees() -> None:
    # positive coefficient: a real l exists, the gradient should help
    v = stencil_sign_rule(0.625, True)
    assert v.holds and v["predicted"] and v["length"] == pytest.approx(0.790569, rel=1e-5)
    assert not stencil_sign_rule(0.625, False).holds
    # negative coefficient (positive weights): no real l, it should not help
    w = stencil_sign_rule(-0.3375, False)
    assert w.holds and not w["predicted"] and w["sign"] == -1
    assert not stencil_sign_rule(-0.3375, True).holds
