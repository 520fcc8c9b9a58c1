"""Stencil moments, continuum coefficients and the stability check against the Fourier symbol."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from discrete import Lattice, ModelError, box_coefficients, stencil_of
from discrete.stencil import outer_weight_bound, slots, symbol, symbol_minimum


def direct_symbol(theta, offsets, w):
    """``sum_q w_q (1 - cos(theta . q))`` as ``2 sin^2``, summed slot by slot."""
    phase = np.asarray(theta, dtype=float) @ offsets.T.astype(float)
    return (w * 2.0 * np.sin(0.5 * phase) ** 2).sum(axis=-1)


CASES = [
    (1, 1, "ball", None),
    (1, 3, "ball", (1.0, 0.4, -0.05)),
    (2, 1, "ball", None),
    (2, 2, "ball", None),
    (2, 2, "ring", None),
    (2, 3, "ring", None),
    (2, 2, "ball", (1.0, -0.1)),
    (2, 3, "ball", (0.7, 0.0, 0.3)),
    (3, 2, "ball", (1.0, 0.5)),
]


def test_moments_by_hand():
    fni = stencil_of(2, 1)
    assert (fni.total, fni.s2, fni.s4, fni.s22) == (8, 6, 6, 4)
    assert fni.c1 == pytest.approx(-1 / 6) and fni.c2 == pytest.approx(1 / 12)
    assert fni.diffusivity == pytest.approx(6 / 16)
    sni = stencil_of(2, 2)
    assert (sni.total, sni.s2, sni.s4, sni.s22) == (24, 50, 170, 100)
    ring = stencil_of(2, 2, "ring")
    assert (ring.total, ring.s2, ring.s4, ring.s22) == (16, 44, 164, 96)
    chain = stencil_of(1, 2)
    assert (chain.total, chain.s2, chain.s4, chain.s22) == (4, 10, 34, 0)


@pytest.mark.parametrize("case", CASES)
def test_symbol_equals_the_slot_sum(case):
    d, r, nb, w = case
    offs, sw = slots(d, r, nb, w)
    theta = np.random.default_rng(0).uniform(-np.pi, np.pi, (200, d))
    np.testing.assert_allclose(symbol(theta, r, nb, w), direct_symbol(theta, offs, sw), atol=1e-12)


@pytest.mark.parametrize("case", CASES)
def test_continuum_coefficients_match_the_small_theta_symbol(case):
    """sigma = S2/2 |th|^2 - (S4 sum th^4 + 6 S22 sum th_a^2 th_b^2)/24 + O(th^6), i.e.
    sigma = S2/2 (|th|^2 + c1 |th|^4 + c2 sum th_a^4) up to O(th^6)."""
    d, r, nb, w = case
    st = stencil_of(d, r, nb, w)
    offs, sw = slots(d, r, nb, w)
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(50, d))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    # the quartic part, measured: (sigma - S2/2 eps^2) / eps^4 at two small eps, extrapolated
    quart = []
    for eps in (2e-3, 1e-3):
        th = eps * dirs
        quart.append((direct_symbol(th, offs, sw) - 0.5 * st.s2 * eps**2) / eps**4)
    measured = (4 * quart[1] - quart[0]) / 3  # remove the eps^2 error term
    mixed = sum(dirs[:, a] ** 2 * dirs[:, b] ** 2 for a, b in itertools.combinations(range(d), 2))
    pure = (dirs**4).sum(axis=1)
    predicted = -(st.s4 * pure + 6 * st.s22 * mixed) / 24
    np.testing.assert_allclose(measured, predicted, rtol=1e-5, atol=1e-5 * abs(st.s4))
    # the same through c1, c2: S2/2 (c1 |th|^4 + c2 sum th^4) with |dir| = 1
    np.testing.assert_allclose(0.5 * st.s2 * (st.c1 + st.c2 * pure), predicted, rtol=1e-12)


def test_coefficients_from_a_fit_of_the_symbol():
    """Least squares on sigma(theta)/(S2/2) - |theta|^2 recovers c1 and c2 (2D, SNI ring)."""
    st = stencil_of(2, 2, "ring")
    offs, sw = slots(2, 2, "ring")
    th = np.random.default_rng(2).uniform(-1, 1, (400, 2)) * 2e-3
    n2 = (th**2).sum(axis=1)
    lhs = direct_symbol(th, offs, sw) / (0.5 * st.s2) - n2
    basis = np.stack([n2**2, (th**4).sum(axis=1)], axis=1)
    (c1, c2), *_ = np.linalg.lstsq(basis, lhs, rcond=None)
    assert c1 == pytest.approx(st.c1, rel=1e-4) and c2 == pytest.approx(st.c2, rel=1e-4)


def test_positive_weights_always_soften():
    """Any positive weights: c1 < 0 in 2D and 3D (S22 > 0); in 1D c1 = 0 and c2 < 0."""
    rng = np.random.default_rng(3)
    for _ in range(40):
        r = int(rng.integers(1, 5))
        w = tuple(rng.uniform(0.01, 3.0, r))
        for d in (2, 3):
            assert stencil_of(d, r, "ball", w).c1 < 0
        chain = stencil_of(1, r, "ball", w)
        assert chain.c1 == 0 and chain.c2 < 0
    for r in (1, 2, 3, 4):
        assert stencil_of(2, r, "ring").c1 < 0


def test_only_a_negative_outer_ring_stiffens():
    """S22 = 4 + 96 w_2 for r = 2: w_2 in (-3/22, -1/24) is stable with c1 > 0."""
    st = stencil_of(2, 2, "ball", (1.0, -0.1))
    assert st.stable and st.c1 > 0
    assert stencil_of(2, 2, "ball", (1.0, -1 / 24)).c1 == pytest.approx(0.0, abs=1e-15)
    assert any("stiffening" in line for line in st.describe())


def test_stability_bound_for_second_neighbours_is_minus_three_22nds():
    b = outer_weight_bound(2, (1.0,))
    assert b == pytest.approx(-3 / 22, abs=1e-10)
    assert outer_weight_bound(1, (1.0,)) == pytest.approx(-1 / 4, abs=1e-10)
    assert outer_weight_bound(3, (1.0,)) == pytest.approx(-18 / 232, abs=1e-10)
    assert stencil_of(2, 2).outer_bound == pytest.approx(-3 / 22, abs=1e-10)
    assert outer_weight_bound(2, ()) is None  # r = 1: no inner ring to lean on


@pytest.mark.parametrize("d, bound", [(2, -3 / 22), (1, -1 / 4)])
def test_stability_boundary_accepts_inside_refuses_outside(d, bound):
    shape = (6, 6) if d == 2 else (9,)
    inside = Lattice(shape, order=2, weights=(1.0, bound + 1e-6))
    assert inside.stencil.stable and inside.stencil.symbol_min > 0
    with pytest.raises(ModelError) as e:
        Lattice(shape, order=2, weights=(1.0, bound - 1e-6))
    assert e.value.key == "lattice.weights"
    assert f"w_2 > {bound:.6g}" in str(e.value)


def test_symbol_zero_away_from_the_origin_is_refused():
    """A 1D chain with second neighbours only splits in two: sigma(pi) = 0."""
    st = stencil_of(1, 2, "ball", (0.0, 1.0))
    assert not st.stable and st.symbol_argmin == pytest.approx((math.pi,))
    with pytest.raises(ModelError, match="symbol") as e:
        Lattice((8,), order=2, weights=(0.0, 1.0))
    assert e.value.key == "lattice.weights"
    with pytest.raises(ModelError, match="sublattices") as e:
        Lattice((8,), order=2, neighbourhood="ring")
    assert e.value.key == "lattice.neighbourhood"


def test_a_negative_first_ring_fails_on_the_symbol_not_on_s2():
    """w_1 = -0.8 with w_2 = 1 (2D): sum and S2 are positive, the symbol is not."""
    assert stencil_of(2, 2, "ball", (-0.5, 1.0)).stable
    st = stencil_of(2, 2, "ball", (-0.8, 1.0))
    assert st.total > 0 and st.s2 > 0
    assert not st.stable and st.symbol_min < 0 and "symbol" in st.problem
    offs, sw = slots(2, 2, "ball", (-0.8, 1.0))
    assert direct_symbol(np.array(st.symbol_argmin), offs, sw) < 0
    with pytest.raises(ModelError, match="symbol") as e:
        Lattice((6, 6), order=2, weights=(-0.8, 1.0))
    assert e.value.key == "lattice.weights"


@pytest.mark.parametrize(
    "kwargs, key",
    [
        (dict(order=1, weights=(-1.0,)), "lattice.weights"),  # sum w < 0
        (dict(order=2, weights=(1.0,)), "lattice.weights"),  # wrong length
        (dict(order=2, weights=(1.0, math.nan)), "lattice.weights"),
        (dict(order=2, weights=(0.0, 0.0)), "lattice.weights"),  # no slots at all
        (dict(order=2, neighbourhood="ring", weights=(1.0, 1.0)), "lattice.weights"),
        (dict(order=2, neighbourhood="sphere"), "lattice.neighbourhood"),
    ],
)
def test_bad_neighbourhoods_name_their_key(kwargs, key):
    with pytest.raises(ModelError) as e:
        Lattice((5, 5), **kwargs)
    assert e.value.key == key


def test_symbol_minimum_is_found_where_the_grid_would_miss_it():
    """Grid + local refinement: the FNI minimum of sigma/|theta|^2 is at the zone corner."""
    value, at = symbol_minimum(2, 1)
    assert at == pytest.approx((math.pi, math.pi))
    assert value == pytest.approx(8 / (2 * math.pi**2), rel=1e-12)
    # weights whose minimum lies off the grid, inside the zone: a brute-force scan on
    # another grid never finds anything lower, and comes close
    w = (-0.8, 1.0)
    value, at = symbol_minimum(2, 2, "ball", w)
    assert 0.01 < max(at) < math.pi - 0.01
    offs, sw = slots(2, 2, "ball", w)
    t = np.linspace(1e-3, np.pi - 1e-4, 457)
    grid = np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1).reshape(-1, 2)
    brute = (direct_symbol(grid, offs, sw) / (grid**2).sum(axis=1)).min()
    assert value <= brute + 1e-12 and brute - value < 1e-3


@pytest.mark.parametrize(
    "weights, r", [((1.0, 0.5, 0.25), 3), ((2.0,), 1), ((1.0, -0.1), 2), ("ball", 3), ("ring", 3)]
)
def test_box_coefficients_rebuild_the_slot_weights(weights, r):
    """sum_m c_m [q in box of radius m] is the weight of slot q (for 2D offsets)."""
    c = box_coefficients(weights, r)
    nb = "ring" if weights == "ring" else "ball"
    w = None if isinstance(weights, str) else weights
    offs, sw = slots(2, r, nb, w)
    full = {tuple(o): x for o, x in zip(offs.tolist(), sw, strict=True)}
    for o in itertools.product(range(-r, r + 1), repeat=2):
        if not any(o):
            continue
        m = max(abs(v) for v in o)
        assert sum(c[n - 1] for n in range(m, r + 1)) == pytest.approx(full.get(o, 0.0))
    if weights == "ring":
        assert c.tolist() == [0.0, -1.0, 1.0]


def test_lattice_exposes_its_stencil_and_slots():
    lat = Lattice((6, 6), order=2, weights=(1.0, 0.5))
    offsets, w = lat.slots()
    assert offsets.shape == (24, 2) and np.all(w[np.abs(offsets).max(axis=1) == 2] == 0.5)
    assert lat.stencil == stencil_of(2, 2, "ball", (1.0, 0.5))
    assert lat.weight_sum == 16.0 and not lat.uniform_ball
    assert Lattice((6, 6), order=2).uniform_ball
    text = "\n".join(lat.stencil.describe())
    assert "S2 = 28" in text and "stable" in text and "c1 = " in text
