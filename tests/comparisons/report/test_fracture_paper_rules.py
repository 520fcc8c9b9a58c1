"""The fracture rules that put our numbers beside the paper's: each fails and holds."""

from __future__ import annotations

import math

import pytest

from comparisons.report import _rules as R
from comparisons.report._fracture import equilibrium_gap_bound


def test_within_factor_is_two_sided_and_rejects_missing_numbers() -> None:
    assert R.within_factor(0.032, 0.0327) and R.within_factor(0.017, 0.0327)
    assert not R.within_factor(0.016, 0.0327) and not R.within_factor(0.066, 0.0327)
    assert not R.within_factor(math.nan, 0.0327) and not R.within_factor(0.0, 0.0327)
    assert R.within_factor(300, 160, factor=2) and not R.within_factor(330, 160, factor=2)


def test_uniaxial_rule_compares_with_the_papers_stress() -> None:
    v = R.uniaxial_rule(True, 2.4e-9, 2.5e-9, 0.0318)
    assert v.holds and v["paper"] and v["ratio"] == pytest.approx(0.0318 / (12.5 / 382))
    v = R.uniaxial_rule(True, 2.4e-9, 2.5e-9, 1.28)  # the former 130 % pull
    assert not v.holds and v["equilibrium"] and not v["paper"]
    v = R.uniaxial_rule(True, 6e-9, 2.5e-9, 0.0318)  # more than twice the bound
    assert not v.holds and not v["equilibrium"] and v["paper"]


def test_equilibrium_gap_bound_is_the_geometric_tail() -> None:
    # 58 steps per decade: rho = 10^(-1/58) = 0.9611, rho / (1 - rho) = 24.7
    assert equilibrium_gap_bound(1e-10, 58) == pytest.approx(2.47e-9, rel=2e-3)
    assert equilibrium_gap_bound(1e-10, 1) == pytest.approx(1e-10 / 9)
    assert math.isnan(equilibrium_gap_bound(1e-10, 0))


def test_crack_timing_rule_against_160_and_250() -> None:
    v = R.crack_timing_rule(170, 240)
    assert v.holds and v["stable_ratio"] == pytest.approx(170 / 160)
    v = R.crack_timing_rule(372, 200)  # the crack keeps breaking bonds until 372
    assert not v.holds and not v["stable_ok"] and v["split_ok"]
    v = R.crack_timing_rule(160, 600)
    assert not v.holds and v["stable_ok"] and not v["split_ok"]
    v = R.crack_timing_rule(160, None)  # no split at all
    assert not v.holds and not v["split_ok"]


def test_break_bursts_split_at_quiet_gaps() -> None:
    from comparisons.report._fracture import break_bursts

    assert break_bursts([0, 0, 5, 9, 119, 364, 372]) == [(5, 9), (119, 119), (364, 372)]
    assert break_bursts([0, 0]) == [] and break_bursts([7]) == [(7, 7)]
    assert break_bursts([5, 40, 80], gap=50) == [(5, 80)]
