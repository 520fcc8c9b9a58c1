"""The convexity defect with the point attaining it: the number figures draw."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.engine import convexity_defect, convexity_witness


def test_a_dent_is_found_with_its_foot_on_the_hull() -> None:
    dented = np.array([[0, 0], [2, 0], [2, 2], [1, 1.4], [0, 2]], dtype=float)
    w = convexity_witness(dented)
    assert w.defect == pytest.approx(0.6)
    assert np.allclose(w.point, [1.0, 1.4]) and np.allclose(w.foot, [1.0, 2.0])
    assert len(w.hull) == 4
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    assert convexity_witness(square).defect == 0.0


def test_the_radius_limits_the_points_that_count() -> None:
    dented = np.array([[0, 0], [2, 0], [2, 2], [1, 1.4], [0, 2]], dtype=float)
    far = convexity_witness(dented, centre=np.array([0.0, 0.0]), radius=0.5)
    assert far.defect == 0.0
    # a disk that cuts the dent's edges: the deepest point counted lies on its rim
    c, r = np.array([0.0, 2.0]), 0.8
    part = convexity_witness(dented, centre=c, radius=r)
    assert 0 < part.defect < 0.6
    assert np.linalg.norm(part.point - c) == pytest.approx(r)


def test_witness_and_defect_agree_exactly_on_random_polygons() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 12))
        poly = np.stack([np.cos(ang), np.sin(ang)], 1) * rng.uniform(0.5, 1.5, (12, 1))
        c = poly[rng.integers(12)]
        for kw in ({}, {"centre": c, "radius": 0.7}):
            w = convexity_witness(poly, unit=0.5, **kw)
            assert w.defect == convexity_defect(poly, unit=0.5, **kw)
            if w.defect > 0:
                assert np.linalg.norm(w.point - w.foot) == pytest.approx(0.5 * w.defect, abs=1e-12)
