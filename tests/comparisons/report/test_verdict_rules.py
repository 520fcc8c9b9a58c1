"""Every verdict rule of the report can hold and can fail, on numbers made up for it."""

from __future__ import annotations

import math

from comparisons.report import _rules as R


def test_release_rule() -> None:
    assert R.release_rule(1e-10, 1e-5, 40, 1.0).holds
    assert not R.release_rule(1e-6, 1e-5, 40, 1.0).holds  # not relaxed
    assert not R.release_rule(1e-10, 2e-3, 40, 1.0).holds  # shape not back
    assert R.release_rule(1e-10, 2e-3, 40, 10.0).holds  # ... unless a is larger
    v = R.release_rule(1e-10, 1e-5, 5, 1.0)
    assert not v.holds and v["returns"] and not v["gradual"]  # instantly
    assert not R.release_rule(1e-10, 1e-5, None, 1.0).holds  # never reaches 1 %


def test_rate_rule() -> None:
    assert R.rate_rule(0.6, 10.0).holds  # 0.06 U
    assert not R.rate_rule(0.4, 10.0).holds  # 0.04 U


def test_overlay_rule() -> None:
    rms = {
        ("FNI", "cauchy"): 0.05,
        ("FNI", "homogenized"): 0.2,
        ("SNI", "second_gradient"): 0.08,
        ("SNI", "homogenized"): 0.03,
    }
    v = R.overlay_rule(rms)
    assert v.holds and v["closest"] == {"FNI": "cauchy", "SNI": "homogenized"}
    assert not R.overlay_rule({**rms, ("SNI", "second_gradient"): 0.15}).holds
    missing = R.overlay_rule({("FNI", "cauchy"): 0.05})
    assert not missing.holds and missing["sni"] is None


def test_decay_rule() -> None:
    assert R.decay_rule([1e-12, 1e-10], [0.1, 0.2], 1e-3).holds
    assert not R.decay_rule([1e-12, 1e-6], [0.1, 0.2], 1e-3).holds
    assert not R.decay_rule([1e-12, 1e-10], [0.1, 0.6], 1e-3).holds
    v = R.decay_rule([1e-12], [0.1], 1e-10)
    assert not v.holds and not v["non_monotone"]


def test_appendix_rule() -> None:
    assert R.appendix_rule(0.0, 1e-13, 1e-9, 1e-8).holds
    assert not R.appendix_rule(1e-6, 0.0, 1e-9, 1e-8).holds
    assert not R.appendix_rule(0.0, 1e-11, 1e-9, 1e-8).holds
    v = R.appendix_rule(0.0, 0.0, 1e-9, 1e-3)
    assert not v.holds and v["independent_1d"] and not v["independent_2d"]


def test_uniaxial_rule() -> None:
    assert R.uniaxial_rule(True, 2.4e-9, 2.5e-9, 0.032).holds
    assert not R.uniaxial_rule(False, 2.4e-9, 2.5e-9, 0.032).holds
    assert not R.uniaxial_rule(True, 1e-6, 2.5e-9, 0.032).holds  # stopped short
    assert not R.uniaxial_rule(True, 2.4e-9, 2.5e-9, 0.0).holds
    assert not R.uniaxial_rule(True, 2.4e-9, 2.5e-9, 1.28).holds  # 39 x the paper's


def test_crack_outcome_rule() -> None:
    assert R.crack_outcome_rule(None, 250).holds
    assert not R.crack_outcome_rule(900, 250).holds
    assert not R.crack_outcome_rule(None, None).holds


def test_notch_rule() -> None:
    assert R.notch_rule(None, 200, 860, 1.02, 7).holds
    v = R.notch_rule(None, 200, 860, 1.02, 1)
    assert not v.holds and not v["grows"]  # one bond is no growth
    v = R.notch_rule(None, 600, 860, 1.0, 7)
    assert not v.holds and not v["stable"]  # a break in the second half
    assert not R.notch_rule(700, 200, 860, 1.0, 7).holds  # split
    v = R.notch_rule(None, 200, 860, 1.2, 7)
    assert not v.holds and v["stable"] and not v["balance_ok"]


def test_plateau_rule() -> None:
    good = {
        "t_open": 900,
        "duration": 540,
        "t_stop": 360,
        "variation": 0.001,
        "drop": 0.1,
        "threshold": 2.5741,
        "splitting": 2.57409999,
        "stable": 2.5741001,
    }
    assert R.plateau_rule(**good).holds
    for key, bad in [
        ("duration", 300),
        ("variation", 0.05),
        ("drop", 0.5),
        ("threshold", 2.58),
        ("threshold", 2.5740),
    ]:
        assert not R.plateau_rule(**{**good, key: bad}).holds, key
    v = R.plateau_rule(**{**good, "t_open": None, "variation": math.nan, "drop": math.nan})
    assert not v.holds and not (v["long"] or v["flat"] or v["abrupt"])
