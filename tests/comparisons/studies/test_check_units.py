"""The check's unit conversion (U into a and a^2) on a lattice of spacing 2.

A metric's tolerance is ``floor x max(|value|, unit)`` with ``unit`` what a
displacement ``U`` moves it by. Two geometrically similar scenes (everything,
loads included, twice as large) have the same dimensionless metrics, so they
must get the same units and tolerances; with the same load on a lattice twice
as large, the metrics in units of ``a`` and ``a^2`` move half as much.
"""

from __future__ import annotations

import json

import pytest

from comparisons.scenes import load_scene
from comparisons.studies._check import (
    REGRESSION_SET,
    Case,
    case_metrics,
    default_baseline_path,
    with_tolerances,
)

A2 = {"spacing": 2.0, "boundary_distance": 2.0}
SCALED = ("convexity_defect", "convexity_defect_near.11,11", "area")  # in a, a, a^2


def _fe(metrics):
    return {k: m for k, m in metrics.items() if m["kind"] == "fe"}


@pytest.fixture(scope="module")
def three(shared_fe_cache):
    from comparisons.engine._cache import FECache

    doc = load_scene("fig5-static-fni").raw
    leaders = json.loads(json.dumps(doc["leaders"]))
    leaders[1]["motion"]["velocity"] = [0.02, 0.02]  # twice the load on twice the lattice
    cases = {
        "a1": Case("a1", "fig5-static-fni"),
        "a2": Case("a2", "fig5-static-fni", overrides={"lattice": A2}),
        "similar": Case(
            "similar", "fig5-static-fni", overrides={"lattice": A2, "leaders": leaders}
        ),
    }
    cache = FECache(shared_fe_cache)  # a1 and a2 are cases of the check's fast subset
    return {k: _fe(case_metrics(c, cache=cache)) for k, c in cases.items()}


def test_a_similar_scene_twice_as_large_has_the_same_values_units_and_tolerances(three):
    a1, similar = three["a1"], three["similar"]
    assert set(a1) == set(similar) and any(k.endswith(".area") for k in a1)
    for name in a1:
        assert similar[name]["value"] == pytest.approx(a1[name]["value"], rel=1e-9, abs=1e-12)
        assert similar[name]["unit"] == pytest.approx(a1[name]["unit"], rel=1e-12), name
    spreads = {k: {"spread": 0.0} for k in a1}
    t1, t2 = with_tolerances(a1, spreads), with_tolerances(similar, spreads)
    for name in a1:
        assert t2[name]["tol"] == pytest.approx(t1[name]["tol"], rel=1e-9), name


def test_the_same_load_on_spacing_2_halves_the_units_in_a_and_a2(three):
    a1, a2 = three["a1"], three["a2"]
    for name in a1:
        leaf = name.split(".", 1)[1]
        ratio = a2[name]["unit"] / a1[name]["unit"]
        assert ratio == pytest.approx(0.5 if leaf in SCALED else 1.0, rel=1e-12), name


def test_the_regression_set_and_its_baseline_hold_a_spacing_other_than_1():
    (case,) = [c for c in REGRESSION_SET if c.overrides.get("lattice", {}).get("spacing", 1) != 1]
    assert "fast" in case.subsets
    doc = json.loads(default_baseline_path().read_text())
    (entry,) = [c for c in doc["cases"] if c["case"]["name"] == case.name]
    assert entry["case"]["overrides"] == case.overrides
    a = entry["metrics"]["cauchy.convexity_defect"]
    assert all(m["spread"] is not None for m in entry["metrics"].values())  # measured
    plain = [c for c in doc["cases"] if c["case"]["name"] == case.scene][0]
    assert a["unit"] == pytest.approx(plain["metrics"]["cauchy.convexity_defect"]["unit"] / 2)
