"""Ring and weighted neighbourhoods: kernel == numpy oracle == a literal re-implementation.

The literal model below is written from the definition of one time step with
plain Python loops over frames, elements and slots (dicts keyed by index
tuples, no numpy in the update), independently of both the kernel and the
oracle. Random small scenes exercise fracture, releases (of true and
fictitious leaders), pseudo-leaders, random starts and ``a_b != a``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    ModelError,
    Path,
    Still,
    Velocity,
    centroids,
    dee,
    equilibrium,
    simulate,
)
from discrete.oracle import oracle_run
from discrete.stencil import outer_weight_bound

# ---------------------------------------------------------------- the literal model


def _literal_slots(d, r, neighbourhood, weights):
    """``[(offset, weight)]``: ring ``m = max|o|`` weighs ``w_m``; a ring keeps only ``m = r``."""
    out = []
    for o in itertools.product(range(-r, r + 1), repeat=d):
        m = max(abs(c) for c in o)
        if m == 0:
            continue
        if neighbourhood == "ring":
            w = 1.0 if m == r else 0.0
        else:
            w = 1.0 if weights is None else float(weights[m - 1])
        if w != 0.0:
            out.append((o, w))
    return out


class Literal:
    """One time step by the book: V_0, frames 1..n_max, fictitious follow, fracture."""

    def __init__(self, model: Model):
        lat = model.lattice
        self.m = model
        self.d, self.r, self.shape = lat.dim, lat.r, lat.shape
        self.a_b, self.rho = lat.a_b, model.rho
        self.slots = _literal_slots(self.d, self.r, lat.neighbourhood, lat.weights)
        self.true = list(itertools.product(*[range(n) for n in self.shape]))
        pad = itertools.product(*[range(-self.r, n + self.r) for n in self.shape])
        self.fict = [f for f in pad if not self.is_true(f)]
        x0 = model.x0()
        self.x = {k: [float(v) for v in x0[k]] for k in self.true}
        for f in self.fict:
            self.x[f] = self.follow(f)
        self.x0_group = [[list(self.x[tuple(k)]) for k in g.indices] for g in model.leaders]
        self.broken = set()
        fr = model.fracture
        if fr is not None:
            for k, q in fr.defects:
                self.broken.add(frozenset((tuple(k), tuple(q))))
        self.threshold = None
        if fr is not None and math.isfinite(fr.threshold):
            self.threshold = fr.threshold
        self.events = []

    def is_true(self, k):
        return all(0 <= c < n for c, n in zip(k, self.shape, strict=True))

    def owner(self, f):
        return tuple(min(max(c, 0), n - 1) for c, n in zip(f, self.shape, strict=True))

    def follow(self, f):
        o = self.owner(f)
        return [self.x[o][c] + self.a_b * (f[c] - o[c]) for c in range(self.d)]

    def centroid(self, k):
        acc = [0.0] * self.d
        total = 0.0
        for o, w in self.slots:
            q = tuple(k[c] + o[c] for c in range(self.d))
            if self.is_true(q) and frozenset((k, q)) in self.broken:
                y = [self.x[k][c] + self.rho * o[c] for c in range(self.d)]
            else:
                y = self.x[q]
            for c in range(self.d):
                acc[c] += w * y[c]
            total += w
        return [a / total for a in acc]

    def step(self, t):
        t1 = t + 1
        groups = self.m.leaders
        held = [g for g, grp in enumerate(groups) if grp.release is None or t1 <= grp.release]
        lead = [tuple(k) for g in held for k in groups[g].indices]
        pseudo = [tuple(k) for k in self.m.pseudo_leaders]
        for g, grp in enumerate(groups):
            if g not in held:
                pseudo += [tuple(k) for k in grp.indices if self.is_true(k)]
        starts = set(lead) | set(pseudo)
        # V_0: pseudo-leaders from C^t, leaders at x_L(t+1)
        new = {k: self.centroid(k) for k in pseudo}
        for g in held:
            u = groups[g].motion.displacement(np.array([float(t1)]))[0]
            for k, x0 in zip(groups[g].indices, self.x0_group[g], strict=True):
                self.x[tuple(k)] = [x0[c] + float(u[c]) for c in range(self.d)]
        self.x.update(new)
        frame = {}
        for k in self.true:
            if k not in starts and starts:
                frame[k] = min(max(abs(k[c] - s[c]) for c in range(self.d)) for s in starts)
        for n in range(1, max(frame.values(), default=0) + 1):
            moved = {k: self.centroid(k) for k, fk in frame.items() if fk == n}
            self.x.update(moved)  # simultaneously, from V_(n-1)
        for f in self.fict:
            if f not in set(lead):
                self.x[f] = self.follow(f)
        if self.threshold is not None:
            found = []
            for k in self.true:
                for o, _ in self.slots:
                    q = tuple(k[c] + o[c] for c in range(self.d))
                    if o <= (0,) * self.d or not self.is_true(q):
                        continue
                    if frozenset((k, q)) in self.broken:
                        continue
                    length = math.sqrt(sum(c * c for c in o))
                    dist = math.sqrt(sum((self.x[q][c] - self.x[k][c]) ** 2 for c in range(self.d)))
                    if dist > self.threshold * self.a_b * length:
                        found.append((k, q, t1))
            for k, q, s in found:
                self.broken.add(frozenset((k, q)))
                self.events.append((k, q, s))

    def dee(self):
        total = 0.0
        for k in self.true:
            for o in itertools.product((-1, 0, 1), repeat=self.d):
                q = tuple(k[c] + o[c] for c in range(self.d))
                if o <= (0,) * self.d or not self.is_true(q):
                    continue
                if frozenset((k, q)) in self.broken:
                    continue
                length = math.sqrt(sum(c * c for c in o))
                dist = math.sqrt(sum((self.x[q][c] - self.x[k][c]) ** 2 for c in range(self.d)))
                total += (dist - self.a_b * length) ** 2 / length**2
        return total

    def positions(self):
        return np.array([self.x[k] for k in self.true]).reshape(*self.shape, self.d)


def literal_run(model, steps):
    lit = Literal(model)
    energy = [lit.dee()]
    for t in range(steps):
        lit.step(t)
        energy.append(lit.dee())
    return lit.positions(), np.array(energy), lit.events


# ------------------------------------------------------------------- random scenes

VARIANTS = ("ring", "positive", "zero-ring", "negative-outer")


def _lattice(rng, d, r, variant, shape, a_b):
    if variant == "ring":
        return Lattice(shape, order=r, boundary_distance=a_b, neighbourhood="ring")
    if variant == "positive":
        w = rng.uniform(0.2, 2.0, r)
    elif variant == "zero-ring":
        w = rng.uniform(0.5, 1.5, r)
        w[int(rng.integers(0, r))] = 0.0
        w[-1] = max(w[-1], 0.5)  # the outermost ring keeps its slots
        if d == 1 and w[0] == 0.0:
            w[0] = 1.0  # a 1D chain without first neighbours splits
    else:  # the outer ring negative, halfway to the stability bound
        w = rng.uniform(0.5, 1.5, r)
        w[-1] = 0.5 * outer_weight_bound(d, tuple(w[:-1]))
    return Lattice(shape, order=r, boundary_distance=a_b, weights=tuple(float(x) for x in w))


def scene(seed: int) -> Model:
    rng = np.random.default_rng(1000 + seed)
    variant = VARIANTS[seed % len(VARIANTS)]
    d = 2 if variant == "ring" or seed % 3 else 1
    r = 1 + (seed // len(VARIANTS)) % 3
    if variant == "negative-outer" and r == 1:
        r = 2
    if d == 1 and variant == "ring":
        r = 1
    shape = (int(rng.integers(5, 10)),) if d == 1 else tuple(int(n) for n in rng.integers(4, 7, 2))
    a_b = float(rng.choice([1.0, 1.1, 0.9]))
    lat = _lattice(rng, d, r, variant, shape, a_b)
    k = tuple(int(rng.integers(0, n)) for n in shape)
    v = tuple(rng.uniform(-0.06, 0.06, d))
    release = int(rng.integers(4, 9)) if seed % 2 else None
    groups = [LeaderGroup((k,), Velocity(v, until=int(rng.integers(3, 8))), release=release)]
    f = tuple([-1] + [int(rng.integers(0, n)) for n in shape[1:]])
    pts = ((2.0, *rng.uniform(-0.1, 0.1, d)), (6.0, *rng.uniform(-0.1, 0.1, d)))
    groups.append(LeaderGroup((f,), Path(pts), release=5 if seed % 4 == 1 else None))
    corner = tuple(n - 1 for n in shape)
    pseudo = (corner,) if seed % 2 == 0 and corner != k else ()
    threshold = float(rng.uniform(1.02, 1.08))
    frac = Fracture(threshold=threshold, rho=float(rng.choice([1.0, 0.8])))
    init = Initial("random", amplitude=0.05, seed=seed)
    return Model(lat, initial=init, leaders=tuple(groups), pseudo_leaders=pseudo, fracture=frac)


def _pair(k, q):
    k, q = tuple(int(c) for c in k), tuple(int(c) for c in q)
    return (k, q) if k <= q else (q, k)


STEPS = 12
SEEDS = range(16)


@pytest.mark.parametrize("seed", SEEDS)
def test_kernel_oracle_and_literal_agree(seed):
    m = scene(seed)
    res = simulate(m, steps=STEPS, record=("final", "energy"))
    ora = oracle_run(m, STEPS, energy=True)
    pos, energy, events = literal_run(m, STEPS)
    scale = float(np.abs(pos).max())
    for got in (res.positions, ora["positions"]):
        np.testing.assert_allclose(got, pos, rtol=1e-12, atol=1e-12 * scale)
    for got in (res.energy, ora["energy"]):
        np.testing.assert_allclose(got, energy, rtol=1e-12, atol=1e-12 * energy.max())
    want = sorted((_pair(k, q), s) for k, q, s in events)
    kern = sorted((_pair(*p), int(s)) for p, s in zip(res.broken, res.broken_step, strict=True))
    orac = sorted((_pair(k, q), s) for k, q, s, _ in ora["broken"])
    assert kern == want == orac


def test_random_scenes_cover_the_variants():
    """The scenes above do break bonds, release, and use every variant in 1D and 2D."""
    seen = set()
    breaks = 0
    for seed in SEEDS:
        m = scene(seed)
        lat = m.lattice
        kind = lat.neighbourhood if lat.weights is None else "weights"
        seen.add((lat.dim, kind, bool(np.any(lat.slot_weights < 0))))
        pos, energy, events = literal_run(m, STEPS)
        breaks += len(events) > 0
    assert {(2, "ring", False), (1, "weights", False), (2, "weights", False)} <= seen
    assert (1, "weights", True) in seen and (2, "weights", True) in seen
    assert breaks >= len(SEEDS) // 2


def test_ring_slots_and_bonds_are_the_outer_ring_only():
    lat = Lattice((6, 6), order=2, neighbourhood="ring")
    offsets, w = lat.slots()
    assert offsets.shape == (16, 2) and np.all(np.abs(offsets).max(axis=1) == 2)
    assert np.all(w == 1.0)
    assert np.array_equal(offsets[::-1], -offsets)  # the reverse bond is the opposite slot
    k, s = lat.bond_slots
    assert np.all(lat.slot_chebyshev[s] == 2)
    with pytest.raises(ModelError, match="not a bond") as e:
        Model(
            lat,
            leaders=(LeaderGroup(((0, 0),), Still()),),
            fracture=Fracture(threshold=2.0, defects=(((1, 1), (2, 1)),)),
        )
    assert e.value.key == "fracture.defects[0]"


def test_a_ring_of_zero_weight_has_no_slots_and_no_bonds():
    lat = Lattice((5, 5), order=3, weights=(1.0, 0.0, 0.5))
    cheb = lat.slot_chebyshev
    assert set(cheb.tolist()) == {1, 3}
    assert np.all(lat.slot_weights[cheb == 1] == 1.0) and np.all(lat.slot_weights[cheb == 3] == 0.5)
    k, s = lat.bond_slots
    assert 2 not in set(lat.slot_chebyshev[s].tolist())


def test_unit_weights_give_the_default_numbers_bit_for_bit():
    """Ball weights that are all equal are the plain mean: the same floats as no weights."""
    for seed in (1, 2, 5, 6):
        m = scene(seed)
        lat = m.lattice
        plain = Model(
            Lattice(lat.shape, order=lat.r, boundary_distance=lat.a_b),
            initial=m.initial,
            leaders=m.leaders,
            pseudo_leaders=m.pseudo_leaders,
            fracture=m.fracture,
        )
        base = simulate(plain, steps=STEPS, record=("final", "energy"))
        for w in (1.0, 2.5):
            lw = Lattice(lat.shape, order=lat.r, boundary_distance=lat.a_b, weights=(w,) * lat.r)
            alt = simulate(
                Model(lw, m.initial, m.leaders, m.pseudo_leaders, m.fracture),
                steps=STEPS,
                record=("final", "energy"),
            )
            assert np.array_equal(alt.state, base.state)
            assert np.array_equal(alt.energy, base.energy)


def test_weighted_path_equals_plain_mean_for_unit_weights():
    """The slot-by-slot weighted sum (a nearly uniform ball) tends to the plain mean."""
    m = scene(5)
    lat = m.lattice
    assert lat.r == 2
    eps = 1e-9
    lw = Lattice(lat.shape, order=lat.r, boundary_distance=lat.a_b, weights=(1.0, 1.0 + eps))
    near = simulate(Model(lw, m.initial, m.leaders, m.pseudo_leaders), steps=STEPS)
    plain = Lattice(lat.shape, order=lat.r, boundary_distance=lat.a_b)
    base = simulate(Model(plain, m.initial, m.leaders, m.pseudo_leaders), steps=STEPS)
    diff = np.abs(near.positions - base.positions).max()
    assert 0 < diff < 100 * eps


# ------------------------------------------------------------------------ equilibrium


def _held(lat):
    left = tuple(map(tuple, lat.frame("left").tolist()))
    corner = tuple(n - 1 for n in lat.shape)
    return (
        LeaderGroup(left, Still(lat.dim)),
        LeaderGroup((corner,), Velocity((0.3,) * lat.dim, until=10)),
    )


EQ_LATTICES = {
    "ring2": lambda: Lattice((7, 6), order=2, neighbourhood="ring", boundary_distance=1.1),
    "ring3": lambda: Lattice((8, 7), order=3, neighbourhood="ring"),
    "weighted2": lambda: Lattice((7, 6), order=2, weights=(1.0, 0.3)),
    "negative2": lambda: Lattice((7, 6), order=2, weights=(1.0, -0.1)),
    "zero-ring3": lambda: Lattice((7, 7), order=3, weights=(0.0, 1.0, 0.4)),
    "weighted1d": lambda: Lattice((12,), order=3, weights=(1.0, 0.5, -0.05)),
}


@pytest.mark.parametrize("name", EQ_LATTICES)
def test_weighted_equilibrium_is_the_long_run_limit(name):
    lat = EQ_LATTICES[name]()
    defects = ()
    if lat.dim == 2:
        o = lat.offsets[-1]  # a bond of the outermost ring
        defects = (((2, 2), tuple(int(c) for c in np.add((2, 2), o))),)
    model = Model(
        lat,
        initial=Initial("random", amplitude=0.1, seed=3),
        leaders=_held(lat),
        fracture=Fracture(threshold=np.inf, defects=defects) if defects else None,
    )
    direct = equilibrium(model)
    run = simulate(model, until_equilibrium=True, tol=1e-14, max_steps=400_000)
    assert run.equilibrium_reached
    u = 0.3 * 10 * math.sqrt(lat.dim)
    assert np.abs(direct - run.positions).max() <= 1e-9 * u
    # and by the book: every free true element at the weighted centroid of its slots
    lit = Literal(model)
    start = dict(lit.x)
    held = {tuple(k) for g in model.leaders for k in g.indices}
    for k in lit.true:
        lit.x[k] = [float(v) for v in direct[k]]
    for f in lit.fict:  # held fictitious leaders stay where they started
        lit.x[f] = start[f] if f in held else lit.follow(f)
    res = max(
        max(abs(a - b) for a, b in zip(lit.centroid(k), lit.x[k], strict=True))
        for k in lit.true
        if k not in held
    )
    assert res <= 1e-12 * u


# -------------------------------------------------------------------------------- DEE


def test_dee_of_a_ring_counts_first_neighbours_always():
    """Eq. (2) sums first-neighbour pairs (no bonds in a ring of order 2, never broken);
    the range = r variant sums the intact ring bonds instead."""
    lat = Lattice((5, 5), order=2, neighbourhood="ring")
    x = lat.reference() * 1.05
    x[2, 2] += (0.1, -0.05)
    cut = np.ones((lat.n_true, lat.n_slots), dtype=bool)
    s = int(np.flatnonzero((lat.offsets == (2, 0)).all(axis=1))[0])
    k = lat.true_rank[lat.flat((0, 2))]
    q = lat.true_rank[lat.flat((2, 2))]
    cut[k, s] = cut[q, lat.opposite(s)] = False
    # the broken ring bond is no first-neighbour pair: eq. (2) does not see it
    assert dee(lat, x, cut) == pytest.approx(dee(Lattice((5, 5)), x), rel=1e-14)
    term = (np.linalg.norm(x[2, 2] - x[0, 2]) - 2.0) ** 2 / 4.0
    assert dee(lat, x, range=2) - dee(lat, x, cut, range=2) == pytest.approx(term, rel=1e-12)
    ring_only = 0.0
    for kk in lat.true_indices:
        for o in lat.offsets:
            qq = kk + o
            if tuple(o) > (0, 0) and np.all((qq >= 0) & (qq < 5)):
                ln = float(np.linalg.norm(o))
                ring_only += (np.linalg.norm(x[tuple(qq)] - x[tuple(kk)]) - ln) ** 2 / ln**2
    assert dee(lat, x, range=2) == pytest.approx(ring_only, rel=1e-12)


@pytest.mark.parametrize("seed", [1, 4, 7, 11])
def test_centroids_of_a_state_match_the_literal_centroid(seed):
    """The equilibrium-residual helper weighs the slots and substitutes broken bonds."""
    m = scene(seed)
    res = simulate(m, steps=STEPS)
    lit = Literal(m)
    lat = m.lattice
    for idx, flat in zip(
        map(tuple, lat.unflat(np.arange(lat.n_padded)).tolist()), range(lat.n_padded), strict=True
    ):
        lit.x[idx] = [float(v) for v in res.state[flat]]
    for k, q in res.broken:
        lit.broken.add(frozenset((tuple(int(c) for c in k), tuple(int(c) for c in q))))
    got = centroids(m, res.state, res.intact)
    want = np.array([lit.centroid(k) for k in lit.true])
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())
