"""Local convexity at a pulled vertex for FNI and each SNI reading."""

from __future__ import annotations

import pytest

from comparisons.engine import compare_scene
from comparisons.scenes import load_scene
from comparisons.studies import convexity_variants


@pytest.fixture(scope="module")
def rows():
    return convexity_variants(speeds=(0.01,), matched=0.01)


def test_every_reading_is_measured_with_its_diffusivity(rows):
    assert [r["label"] for r in rows] == ["FNI", "SNI ball", "SNI ring", "SNI w2 < 0"]
    d = {r["label"]: r["diffusivity"] for r in rows}
    assert d["FNI"] == pytest.approx(6 / 16)  # S2 / (2 sum w) of the 8-slot ball
    assert d["SNI ball"] == pytest.approx(50 / 48)
    assert d["SNI ring"] == pytest.approx(44 / 32)
    for r in rows:  # matched speeds follow the diffusivity
        assert r["matched"]["speed"] == pytest.approx(0.01 * r["diffusivity"] / d["FNI"])
        assert {"turn_x1", "turn_y3", "turn_min", "hull_defect"} <= set(r["static"])


def test_static_measure_is_the_one_compare_reports(rows, shared_fe_cache):
    """One implementation: the study and metrics.json give the same local-hull defect."""
    from comparisons.engine._cache import FECache

    cache = FECache(shared_fe_cache)
    cmp = compare_scene(load_scene("fig5-static-fni"), models=["cauchy"], cache=cache)
    local = cmp.metrics["discrete"]["local"]["11,11"]
    fni = rows[0]["static"]
    assert fni["hull_defect"] == pytest.approx(local["hull_defect"], rel=1e-9)
    assert fni["turn_x1"] == pytest.approx(local["turn_x1"], rel=1e-9)
