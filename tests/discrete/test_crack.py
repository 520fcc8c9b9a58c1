"""Crack geometry and measures on constructed cases (discrete.crack)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from discrete.crack import (
    CrackError,
    bond_pairs,
    component_history,
    crack_history,
    crack_length,
    notch,
    origin_side,
    plateau,
    split_step,
)
from discrete.crack_study import fit_growth
from discrete.lattice import Lattice


# ---------------------------------------------------------------------- notch
def test_paper_notch_is_six_bonds_at_the_bottom_middle():
    lat = Lattice((20, 20))
    bonds = notch(lat)
    # the cut runs up x = 9.5 from y = -0.5 to y = 2: horizontals at y = 0, 1 and the
    # diagonals crossing at y = 0.5, 1.5; the horizontal at y = 2 is the intact tip
    assert bonds == (
        ((9, 0), (10, 0)),
        ((9, 0), (10, 1)),
        ((9, 1), (10, 0)),
        ((9, 1), (10, 1)),
        ((9, 1), (10, 2)),
        ((9, 2), (10, 1)),
    )


@pytest.mark.parametrize("depth", [1, 2, 3, 5])
def test_fni_line_notch_severs_three_bonds_per_row(depth):
    assert len(notch(Lattice((12, 16)), depth=depth)) == 3 * depth


def test_notch_sides_are_rotations_of_each_other():
    lat = Lattice((10, 10))
    n = {s: len(notch(lat, side=s, depth=3)) for s in ("bottom", "top", "left", "right")}
    assert set(n.values()) == {9}
    top = notch(lat, side="top", depth=1)
    assert ((4, 9), (5, 9)) in top and all(max(k[1], q[1]) >= 8 for k, q in top)
    left = notch(lat, side="left", depth=1)
    assert ((0, 4), (0, 5)) in left and all(min(k[0], q[0]) == 0 for k, q in left)


def test_sni_notch_counts_every_bond_of_the_range_that_crosses():
    # SNI, cut x = 4.5 from y = -0.5 to y = 1: a bond (i, j)-(i', j') with i <= 4 < i'
    # crosses at y = j + (4.5 - i) / (i' - i) (j' - j); count those with -0.5 < y < 1
    lat = Lattice((10, 10), order=2)
    expected = 0
    for k, q in bond_pairs(lat):
        (i, j), (i2, j2) = k, q
        if min(i, i2) <= 4 < max(i, i2):
            y = j + (4.5 - i) / (i2 - i) * (j2 - j)
            expected += -0.5 < y < 1
    got = notch(lat, depth=1)
    assert len(got) == expected == 11


def test_slot_notch_and_bad_notches():
    lat = Lattice((10, 10))
    assert notch(lat, at=4.5, depth=2, width=0.5) == notch(lat, at=4.5, depth=2)
    with pytest.raises(CrackError, match="cut loose"):
        notch(lat, at=4.5, width=1.5)
    with pytest.raises(CrackError, match="column of elements"):
        notch(lat, at=4.0)
    with pytest.raises(CrackError, match="depth"):
        notch(lat, depth=0)
    with pytest.raises(CrackError, match="2D"):
        notch(Lattice((10,)))
    # odd width: the default middle moves half a step so the cut passes between columns
    assert notch(Lattice((11, 11)))[0] == ((4, 0), (5, 0))


# --------------------------------------------------------------- components
def _csgraph_counts(lat, broken, steps, t_final):
    """Independent check: rebuild the intact graph at every step and count components."""
    pairs = bond_pairs(lat)
    ra = np.ravel_multi_index(tuple(pairs[:, 0].T), lat.shape)
    rb = np.ravel_multi_index(tuple(pairs[:, 1].T), lat.shape)
    keys = {(int(a), int(b)): i for i, (a, b) in enumerate(zip(ra, rb, strict=True))}
    when = np.full(len(ra), np.iinfo(np.int64).max)
    for (k, q), s in zip(broken, steps, strict=True):
        a = int(np.ravel_multi_index(tuple(k), lat.shape))
        b = int(np.ravel_multi_index(tuple(q), lat.shape))
        when[keys[(min(a, b), max(a, b))]] = s
    out = []
    for t in range(t_final + 1):
        ok = when > t
        g = coo_matrix((np.ones(ok.sum()), (ra[ok], rb[ok])), shape=(lat.n_true,) * 2)
        out.append(connected_components(g, directed=False)[0])
    return np.array(out)


def test_isolated_corner_splits_when_its_last_bond_breaks():
    lat = Lattice((3, 3))
    broken = np.array([[[0, 0], [1, 0]], [[0, 0], [0, 1]], [[0, 0], [1, 1]]])
    steps = np.array([3, 5, 9])
    counts = component_history(lat, broken, steps, 12)
    assert counts.tolist() == [1] * 9 + [2] * 4
    assert split_step(lat, broken, steps) == 9


def test_a_through_cut_splits_and_a_partial_cut_does_not():
    lat = Lattice((4, 3))
    cut = [b for b in bond_pairs(lat) if min(b[0][0], b[1][0]) == 1 and max(b[0][0], b[1][0]) == 2]
    cut = np.array(cut)
    assert len(cut) == 3 + 4
    steps = np.arange(1, len(cut) + 1)
    assert split_step(lat, cut, steps) == len(cut)
    assert split_step(lat, cut[:-1], steps[:-1]) is None
    # defects alone can split: step 0
    assert split_step(lat, cut, np.zeros(len(cut), int)) == 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_component_history_matches_csgraph_rebuilt_every_step(seed):
    rng = np.random.default_rng(seed)
    lat = Lattice((6, 5), order=1 + seed % 2)
    pairs = bond_pairs(lat)
    pick = rng.choice(len(pairs), size=len(pairs) * 2 // 3, replace=False)
    broken = pairs[pick]
    steps = rng.integers(0, 15, size=len(pick))
    np.testing.assert_array_equal(
        component_history(lat, broken, steps, 16), _csgraph_counts(lat, broken, steps, 16)
    )


# ---------------------------------------------------------------- measures
def _constructed_result():
    """Defect notch of depth 1 at x = 4.5, then the crack climbs one row per 10 steps."""
    lat = Lattice((10, 8))
    defects = notch(lat, at=4.5, depth=1)
    grown = [b for b in notch(lat, at=4.5, depth=4) if b not in defects]
    broken = np.array(list(defects) + grown)
    # rows of the grown bonds: depth 2 at steps 10, depth 3 at 20, depth 4 at 30
    depth_of = {b: 1 + int(np.floor((b[0][1] + b[1][1]) / 2)) for b in grown}
    steps = np.array([0] * len(defects) + [10 * (depth_of[b] - 1) for b in grown])
    energy = np.zeros(len(broken))
    return lat, SimpleNamespace(broken=broken, broken_step=steps, broken_energy=energy, t=40)


def test_crack_history_of_a_constructed_result():
    lat, res = _constructed_result()
    h = crack_history(lat, res)
    assert h.side == "bottom"
    assert h.steps.tolist() == list(range(41))
    assert h.broken_count[0] == 3 and h.broken_count[-1] == 12
    assert h.load_broken_count[[0, 9, 10, 19, 20, 30, 40]].tolist() == [0, 0, 3, 3, 6, 9, 9]
    # length: deepest midpoint + 1/2; the depth-k notch reaches k - 1/2 + 1/2 = k
    assert h.length[[0, 9, 10, 20, 30, 40]].tolist() == [1.0, 1.0, 2.0, 3.0, 4.0, 4.0]
    # tip: the deepest bonds are the two diagonals crossing at y = k - 1/2 -> mean (4.5, k - 1/2)
    np.testing.assert_allclose(h.tip[30], [4.5, 3.5])
    np.testing.assert_allclose(h.tip[0], [4.5, 0.5])
    assert h.split_step is None and set(h.components.tolist()) == {1}
    assert h.growth_stopped() == 30
    length, tip = crack_length(lat, res.broken, "bottom")
    assert length == 4.0 and np.allclose(tip, [4.5, 3.5])


def test_crack_history_through_crack_splits_at_the_last_break():
    lat, res = _constructed_result()
    rest = sorted(set(notch(lat, at=4.5, depth=20)) - set(notch(lat, at=4.5, depth=4)))
    broken = np.concatenate([res.broken, np.array(rest)])
    steps = np.concatenate([res.broken_step, np.full(len(rest), 35)])
    h = crack_history(lat, SimpleNamespace(broken=broken, broken_step=steps, t=40))
    assert h.split_step == 35
    assert h.components[34] == 1 and h.components[35] == 2
    # through the whole height: the top-row bond midpoint is half a step below the top boundary
    assert h.length[-1] == 7.5


def test_a_bond_broken_twice_is_rejected():
    lat = Lattice((3, 3))
    broken = np.array([[[0, 0], [1, 0]], [[1, 0], [0, 0]]])
    with pytest.raises(CrackError, match="twice"):
        component_history(lat, broken, np.array([1, 2]), 3)


def test_origin_side_finds_the_edge_where_breaking_starts():
    lat = Lattice((10, 10))
    top = np.array(notch(lat, side="top", depth=1))
    assert origin_side(lat, top, np.zeros(len(top), int)) == "top"
    right = np.array(notch(lat, side="right", depth=2))
    assert origin_side(lat, right, np.arange(len(right))) == "right"


def test_nothing_broken():
    lat = Lattice((5, 5))
    res = SimpleNamespace(broken=np.zeros((0, 2, 2), int), broken_step=np.zeros(0, int), t=7)
    h = crack_history(lat, res)
    assert h.length.tolist() == [0.0] * 8 and np.all(np.isnan(h.tip))
    assert h.split_step is None and h.growth_stopped() is None


# ------------------------------------------------------------------ plateau
def test_plateau_ends_at_the_longest_quiet_interval_after_the_stop():
    steps = np.array([0, 0, 50, 120, 185, 190, 640, 641, 642, 650])
    p = plateau(steps, t_stop=180)
    # after 180: 185, 190, then quiet until 640 (450 steps), then the burst
    assert p.t_open == 640 and p.duration == 460 and p.quiet == 450
    # breaks after the split only tidy up the pieces: ignored
    late = np.concatenate([steps, [2000]])
    assert plateau(late, t_stop=180, split_step=650).t_open == 640
    assert plateau(late, t_stop=180).t_open == 2000
    stable = plateau(np.array([0, 50, 120]), t_stop=180)
    assert stable.t_open is None and stable.duration == np.inf


def test_fit_growth_recognises_each_law():
    delta = np.logspace(-6, -2, 9)
    log_law = 300 + 40 * np.log(1 / delta)
    f = fit_growth(delta, log_law)
    assert f.best == "logarithmic" and f.rms_logarithmic < 1e-12
    assert f.logarithmic == pytest.approx((300, 40))
    pw = 7 * delta**-0.5
    g = fit_growth(delta, pw)
    assert g.best == "power" and g.power == pytest.approx((7, 0.5))
    with pytest.raises(CrackError):
        fit_growth([1e-3, 1e-4], [1, 2])


def test_one_dimensional_chain_measures():
    lat = Lattice((6,))
    res = SimpleNamespace(broken=np.array([[[2], [3]]]), broken_step=np.array([4]), t=6)
    h = crack_history(lat, res)
    assert h.side == "left" and h.split_step == 4 and h.length[-1] == 3.0
    empty = SimpleNamespace(broken=np.zeros((0, 2, 1), int), broken_step=np.zeros(0, int), t=2)
    assert crack_history(lat, empty).side == "left"
