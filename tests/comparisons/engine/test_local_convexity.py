"""Local convexity measures on constructed polygons."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.engine._local import local_convexity, local_polygon, turning_angles
from comparisons.engine._metrics import MetricError, boundary_loop, convexity_defect


def square(n=8, a=1.0):
    ref = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1).reshape(-1, 2) * a
    loop = boundary_loop((n, n))
    return ref, loop


def test_a_square_turns_only_at_its_corners():
    ref, loop = square()
    poly = ref[loop]
    turn = turning_angles(poly)
    corners = np.isin(loop, [0, 7, 63, 56])
    np.testing.assert_allclose(turn[corners], 90.0)
    np.testing.assert_allclose(turn[~corners], 0.0, atol=1e-12)
    m = local_convexity(poly, poly, 0)
    assert set(m) == {
        "turn_x1",
        "turn_x2",
        "turn_x3",
        "turn_y1",
        "turn_y2",
        "turn_y3",
        "turn_min",
        "hull_defect",
    }
    assert m["hull_defect"] == 0.0 and abs(m["turn_min"]) < 1e-12


def test_a_dent_next_to_the_vertex_is_negative_and_measured():
    ref, loop = square()
    poly = ref[loop].astype(float).copy()
    # loop starts at (0, 0) along the bottom (x): push node 1 of the x edge inwards by 0.2
    poly[1, 1] += 0.2
    m = local_convexity(poly, ref[loop], 0, a=0.5)
    # the dented node turns re-entrant, its neighbour back convex
    assert m["turn_x1"] < 0 < m["turn_x2"]
    assert m["turn_min"] == min(m[k] for k in m if k.startswith("turn_") and k != "turn_min")
    # dent depth 0.2 below the chord from the vertex (0, 0) to node 2 (2, 0): 0.2 / a
    assert m["hull_defect"] == pytest.approx(0.2 / 0.5)
    assert m["turn_x1"] == pytest.approx(-2 * np.degrees(np.arctan2(0.2, 1.0)), rel=1e-12)


def test_edge_names_follow_the_reference_axes_at_every_corner():
    ref, loop = square()
    poly = ref[loop]
    for corner in (0, 7, 63, 56):
        v = int(np.flatnonzero(loop == corner)[0])
        m = local_convexity(poly, poly, v)
        assert {"turn_x1", "turn_y1"} <= set(m)
        assert len(local_polygon(poly, v)) == 7


def test_too_short_a_loop_is_refused():
    ref, loop = square(n=2)
    with pytest.raises(MetricError, match="at least 9"):
        local_convexity(ref[loop], ref[loop], 0)


def test_a_straight_sides_round_off_is_reported_as_zero_and_a_real_dent_is_not():
    """Below ROUNDOFF a local-hull defect is the round-off of a straight side: 0, for the
    tables, the rules and the figures alike (one place decides)."""
    from comparisons.engine import ROUNDOFF

    ref, loop = square()
    poly = ref[loop].astype(float) + [10.3, 7.7]  # away from 0, so that ulp noise moves it
    rng = np.random.default_rng(1)
    noisy = poly * (1.0 + rng.integers(-4, 5, poly.shape) * np.finfo(float).eps)
    raw = convexity_defect(local_polygon(noisy, 0, 3), unit=1.0)
    assert 0.0 < raw < ROUNDOFF  # the hull of the noisy straight sides is not exactly convex
    assert local_convexity(noisy, poly, 0)["hull_defect"] == 0.0
    dented = poly.copy()
    dented[1] += [0.0, 10 * ROUNDOFF]  # node 1 pushed inwards, just above round-off
    assert local_convexity(dented, poly, 0)["hull_defect"] >= ROUNDOFF
