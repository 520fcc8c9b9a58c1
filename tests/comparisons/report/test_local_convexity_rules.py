"""The Fig 4/5 verdict rules on the local convexity measures hold and fail as stated."""

from __future__ import annotations

import math

import pytest

from comparisons.report import _rules as R


def m(turn: float, hull: float) -> dict[str, float]:
    """Local measures as the engine gives them (only the two the rules read)."""
    return {"turn_min": turn, "hull_defect": hull, "turn_x1": turn}


def test_reflex_threshold_is_strict() -> None:
    assert R.reflex(m(-1.5, 0.1))
    assert not R.reflex(m(-R.REFLEX_DEG, 0.1))  # exactly the threshold is not re-entrant
    assert not R.reflex(m(3.0, 0.0))


def test_convexity_rule_first_reflex_second_not_or_much_less() -> None:
    ok = R.convexity_rule(m(-5.0, 0.09), m(0.5, 0.08))  # SNI has no re-entrant turn
    assert ok.holds and ok["first_reflex"] and not ok["second_reflex"]
    less = R.convexity_rule(m(-5.0, 0.2), m(-3.0, 0.1))  # re-entrant but half the defect
    assert less.holds and less["ratio"] == pytest.approx(2.0)
    # what the lattices measure at the static vertex pull: SNI turns more sharply
    bad = R.convexity_rule(m(-5.17, 0.091), m(-9.76, 0.142))
    assert not bad.holds and bad["ratio"] < 1 and bad["second_reflex"]
    assert not R.convexity_rule(m(-0.5, 0.3), m(2.0, 0.0)).holds  # FNI never turns back
    assert not R.convexity_rule(m(-5.0, 5e-4), m(2.0, 0.0)).holds  # below the defect floor
    assert R.convexity_rule(m(-5.0, 0.3), m(2.0, 0.0))["ratio"] == math.inf


def test_one_side_rule_needs_every_time_to_agree() -> None:
    holds = R.convexity_rule(m(-5.0, 0.3), m(2.0, 0.1))
    fails = R.convexity_rule(m(-5.0, 0.3), m(-6.0, 0.2))
    same = R.one_side_rule([fails, fails])
    assert same.holds and same["outcomes"] == [False, False]
    mixed = R.one_side_rule([holds, fails])
    assert not mixed.holds and (mixed["lo"], mixed["hi"]) == pytest.approx((1.5, 3.0))
    with pytest.raises(ValueError):
        R.one_side_rule([])


def test_vertex_pull_rule_needs_both_pull_and_push() -> None:
    good, bad = (m(-5.0, 0.3), m(1.0, 0.1)), (m(-5.0, 0.3), m(-6.0, 0.3))
    assert R.vertex_pull_rule(good, good).holds
    v = R.vertex_pull_rule(good, bad)
    assert not v.holds and v["pull"].holds and not v["push"].holds


def test_static_pull_rule_fails_without_the_continua() -> None:
    good, bad = (m(-5.0, 0.3), m(1.0, 0.1)), (m(-5.0, 0.3), m(-6.0, 0.3))
    assert R.static_pull_rule(*good, *good).holds
    assert not R.static_pull_rule(*good, *bad).holds
    assert not R.static_pull_rule(*bad, *good).holds
    missing = R.static_pull_rule(*good, None, good[1])
    assert not missing.holds and missing["continua"] is None


def test_variants_rule_holds_when_any_reading_does() -> None:
    fni = m(-5.0, 0.1)
    readings = {"ball": m(-9.0, 0.14), "ring": m(-12.0, 0.16)}
    none = R.variants_rule(fni, readings)
    assert not none.holds and none["passing"] == []
    one = R.variants_rule(fni, {**readings, "w2 < 0": m(0.2, 0.01)})
    assert one.holds and one["passing"] == ["w2 < 0"]
    with pytest.raises(ValueError):
        R.variants_rule(fni, {})


def test_matched_speed_rule_tells_a_speed_effect_from_a_contrast() -> None:
    equal = (m(-3.3, 0.051), m(-2.7, 0.033))  # FNI less convex at the same speed per step
    gone = R.matched_speed_rule(equal, (m(-3.3, 0.051), m(-6.0, 0.09)))
    assert not gone.holds and gone["equal_contrast"] and not gone["matched_contrast"]
    kept = R.matched_speed_rule(equal, (m(-3.3, 0.051), m(-2.0, 0.02)))
    assert kept.holds and kept["matched_ratio"] == pytest.approx(0.051 / 0.02)
    none = R.matched_speed_rule((m(-2.0, 0.03), m(-3.0, 0.05)), equal)
    assert not none.holds and not none["equal_contrast"]  # nothing to survive


def test_a_straight_second_order_side_counts_as_convex() -> None:
    # the engine reports a straight side's round-off as 0 (test_local_convexity)
    v = R.convexity_rule(m(-2.4, 0.025), m(-0.2, 0.0))
    assert v.holds and v["second"] == 0.0 and v["ratio"] == math.inf
