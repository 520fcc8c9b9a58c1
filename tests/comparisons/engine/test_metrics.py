"""Metric functions on constructed cases whose answers are known by hand."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.engine._metrics import (
    MetricError,
    boundary_loop,
    convexity_defect,
    directed_hausdorff,
    fit_stretched_exponential,
    hausdorff,
    max_error,
    polygon_area,
    rms_error,
)

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


# ------------------------------------------------------------------ rms / max
def test_rms_and_max_by_hand():
    ua = np.zeros((4, 2))
    ub = np.array([[3.0, 4.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])  # one point off by 5
    assert rms_error(ua, ub, 2.0) == pytest.approx(np.sqrt(25 / 4) / 2)
    assert max_error(ua, ub, 2.0) == pytest.approx(2.5)
    assert rms_error(ub, ub, 1.0) == 0.0


def test_rms_rejects_bad_input():
    with pytest.raises(MetricError, match="shape"):
        rms_error(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(MetricError, match="scale"):
        max_error(np.zeros((3, 2)), np.zeros((3, 2)), 0.0)


# -------------------------------------------------------------- boundary loop
def test_boundary_loop_3x3_by_hand():
    # ranks i*ny + j: (0,0)=0 (1,0)=3 (2,0)=6 (2,1)=7 (2,2)=8 (1,2)=5 (0,2)=2 (0,1)=1
    assert boundary_loop((3, 3)).tolist() == [0, 3, 6, 7, 8, 5, 2, 1]


@pytest.mark.parametrize("shape", [(2, 2), (5, 3), (12, 12), (2, 7)])
def test_boundary_loop_is_counter_clockwise_and_complete(shape):
    nx, ny = shape
    loop = boundary_loop(shape)
    X = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij"), -1).reshape(-1, 2)
    on_edge = np.flatnonzero(
        (X[:, 0] == 0) | (X[:, 0] == nx - 1) | (X[:, 1] == 0) | (X[:, 1] == ny - 1)
    )
    assert sorted(loop.tolist()) == on_edge.tolist()  # each boundary node exactly once
    poly = X[loop].astype(float)
    assert polygon_area(poly, signed=True) == pytest.approx((nx - 1) * (ny - 1))  # CCW > 0
    steps = np.abs(np.diff(np.vstack([poly, poly[:1]]), axis=0)).sum(axis=1)
    assert np.all(steps == 1)  # consecutive nodes are lattice neighbours


def test_boundary_loop_rejects_1d():
    with pytest.raises(MetricError):
        boundary_loop((5,))
    with pytest.raises(MetricError):
        boundary_loop((1, 4))


# ------------------------------------------------------------------ hausdorff
def test_hausdorff_of_shifted_polylines_is_the_shift():
    s = 0.1
    # closed square shifted along the diagonal: the corner (0, 0) is |shift| from B
    assert hausdorff(SQUARE, SQUARE + [s, s]) == pytest.approx(s * np.sqrt(2), rel=1e-12)
    # open zigzag shifted perpendicular to... a straight line shifted sideways
    line = np.stack([np.linspace(0, 5, 7), np.zeros(7)], 1)
    assert hausdorff(line, line + [0, 0.3], closed=False) == pytest.approx(0.3, rel=1e-12)


def test_hausdorff_is_exact_between_vertices():
    # A is a segment under an open "n" of B with legs at x = 0 and x = 2.4: the
    # farthest point of A is where the legs are equidistant, x = 1.2, not a vertex.
    a = np.array([[0.0, 0.0], [3.0, 0.0]])
    b = np.array([[0.0, 0.0], [0.0, 3.0], [2.4, 3.0], [2.4, 0.0]])
    assert directed_hausdorff(a, b, closed=False) == pytest.approx(1.2, rel=1e-12)
    assert directed_hausdorff(a, b, closed=False, densify=1) == pytest.approx(0.6)  # vertices
    assert directed_hausdorff(a, b, closed=False, densify=3) == pytest.approx(1.0)  # x = 1, 2
    # legs lifted off A: the envelope is made of point distances sqrt(x^2 + 1) etc.
    b2 = np.array([[0.0, 1.0], [0.0, 5.0], [4.0, 5.0], [4.0, 1.0]])
    a2 = np.array([[0.0, 0.0], [4.0, 0.0]])
    assert directed_hausdorff(a2, b2, closed=False) == pytest.approx(np.sqrt(5), rel=1e-12)


def test_hausdorff_exact_bounds_dense_sampling_on_random_polylines():
    rng = np.random.default_rng(3)
    for _ in range(5):
        a = rng.uniform(0, 1, (9, 2))
        b = rng.uniform(0, 1, (7, 2))
        exact = hausdorff(a, b)
        dense = hausdorff(a, b, densify=400)
        assert dense <= exact + 1e-12
        assert exact - dense < 5e-3  # sampling converges to it from below
        assert hausdorff(a, b) == pytest.approx(hausdorff(b, a))
        assert hausdorff(a, a) == pytest.approx(0.0, abs=1e-12)


# ------------------------------------------------------------------ convexity
def test_convex_polygons_have_zero_defect():
    hexagon = np.stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)], 1)
    assert convexity_defect(hexagon) == pytest.approx(0.0, abs=1e-12)
    rect = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]], float)  # collinear points
    assert convexity_defect(rect) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("h", [0.05, 0.3, 1.5])
def test_a_known_dent_gives_its_depth(h):
    dent = np.array([[0, 0], [2, h], [4, 0], [4, 4], [0, 4]], float)
    assert convexity_defect(dent) == pytest.approx(h, rel=1e-12)
    assert convexity_defect(dent, unit=0.5) == pytest.approx(2 * h, rel=1e-12)
    # a rectangular notch of depth h, 1 wide, in the top edge
    notch = np.array(
        [[0, 0], [4, 0], [4, 4], [2.5, 4], [2.5, 4 - h], [1.5, 4 - h], [1.5, 4], [0, 4]]
    )
    assert convexity_defect(notch) == pytest.approx(h, rel=1e-12)


def test_defect_near_a_vertex_counts_only_the_disk():
    h = 0.4
    dent = np.array([[0, 0], [2, h], [4, 0], [4, 4], [0, 4]], float)
    assert convexity_defect(dent, centre=[0, 4], radius=1.0) == pytest.approx(0.0, abs=1e-12)
    assert convexity_defect(dent, centre=[2, h], radius=0.1) == pytest.approx(h)
    # disk of radius 1 about (0, 0) reaches along the edge to (2, h) up to t = 1/|(2, h)|,
    # where the depth below the hull edge y = 0 is t h
    t = 1.0 / np.hypot(2.0, h)
    assert convexity_defect(dent, centre=[0, 0], radius=1.0) == pytest.approx(t * h, rel=1e-12)


def test_defect_maximum_inside_an_edge():
    # The edge D -> E cuts diagonally through the unit square (the hull A B C F);
    # along it, at (0.95 - 0.9 s, 1 - 0.9 s), the depth is min(0.95 - 0.9 s, 0.9 s),
    # largest (0.475) in the middle of the edge while its ends are 0 and 0.05 deep.
    poly = np.array([[0, 0], [1, 0], [1, 1], [0.95, 1], [0.05, 0.1], [0, 1]], float)
    assert convexity_defect(poly) == pytest.approx(0.475, rel=1e-12)
    # a disk about E that the edge leaves at distance 0.3 from E: depth 0.05 + 0.3 / sqrt(2)
    got = convexity_defect(poly, centre=[0.05, 0.1], radius=0.3)
    assert got == pytest.approx(0.05 + 0.3 / np.sqrt(2), rel=1e-12)


def test_polygon_area_by_hand():
    rect = np.array([[0, 0], [2, 0], [2, 3], [0, 3]], float)
    assert polygon_area(rect) == 6.0
    assert polygon_area(rect[::-1], signed=True) == -6.0


# ------------------------------------------------------------------------ fit
def test_fit_recovers_a_and_b_of_synthetic_decay():
    t = np.arange(0, 3001, dtype=float)
    e = 7.0 * np.exp(-0.59 * t**0.52)
    fit = fit_stretched_exponential(t, e)
    assert fit.a == pytest.approx(-0.59, rel=1e-8)
    assert fit.b == pytest.approx(0.52, rel=1e-8)
    assert fit.residual < 1e-10
    assert fit(t[:5]) == pytest.approx(e[:5] / 7.0)


def test_fit_with_noise_and_non_positive_energies():
    rng = np.random.default_rng(0)
    t = np.arange(0, 500, dtype=float)
    e = np.exp(-0.3 * t**0.7) * np.exp(rng.normal(0, 0.01, t.size))
    e[0] = 1.0
    e[-20:] = 0.0  # reached exactly zero: no log
    fit = fit_stretched_exponential(t, e, floor=1e-12)  # every positive point (E >= 1e-11 E0)
    assert fit.n_dropped == 20
    assert fit.n_points == t.size - 1 - 20
    assert fit.a == pytest.approx(-0.3, rel=0.03)
    assert fit.b == pytest.approx(0.7, rel=0.02)
    assert 0.005 < fit.residual < 0.02  # the 1 % noise shows in the residual


def test_fit_rejects_zero_start_energy():
    with pytest.raises(MetricError, match="E\\(0\\)"):
        fit_stretched_exponential(np.arange(5.0), np.zeros(5))
