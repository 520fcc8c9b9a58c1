"""Sliding box sums along the runs of a frame == slot-by-slot sums == the numpy oracle."""

from __future__ import annotations

import importlib
import itertools

import numpy as np
import pytest

from discrete import Fracture, Initial, Lattice, LeaderGroup, Model, Velocity, simulate
from discrete import Path as PathMotion
from discrete import _sliding as sl
from discrete.frames import segments
from discrete.oracle import oracle_run

sim = importlib.import_module("discrete.simulate")  # the module, not the function


def multi_leader_scene(seed: int) -> Model:
    """1D or 2D, r = 1..3, three or four leaders (frames are no rectangles), one released
    (a pseudo-leader from then on), a model pseudo-leader, a random start."""
    rng = np.random.default_rng(seed)
    d = 1 if seed % 4 == 3 else 2
    r = 1 + seed % 3
    shape = (int(rng.integers(9, 16)),) if d == 1 else tuple(int(n) for n in rng.integers(7, 12, 2))
    picks = set()
    while len(picks) < 4:
        picks.add(tuple(int(rng.integers(0, n)) for n in shape))
    picks = sorted(picks)
    groups = [
        LeaderGroup((picks[0],), Velocity(tuple(rng.uniform(-0.05, 0.05, d)), until=6)),
        LeaderGroup((picks[1],), Velocity(tuple(rng.uniform(-0.05, 0.05, d))), release=4),
        LeaderGroup(
            (picks[2],), PathMotion(((3.0, *rng.uniform(-0.1, 0.1, d)), (8.0, *np.zeros(d))))
        ),
    ]
    frac = Fracture(threshold=1.06) if seed % 2 else None
    return Model(
        Lattice(shape, order=r, boundary_distance=float(rng.choice([1.0, 1.05]))),
        initial=Initial("random", amplitude=0.05, seed=seed),
        leaders=tuple(groups),
        pseudo_leaders=(picks[3],),
        fracture=frac,
    )


def run(model, steps, *, sliding=True, **kw):
    old = sim.SLIDING
    sim.SLIDING = sliding
    try:
        return simulate(model, steps=steps, **kw)
    finally:
        sim.SLIDING = old


@pytest.mark.parametrize("seed", range(6))
def test_sliding_matches_slot_path_and_oracle(seed):
    m = multi_leader_scene(seed)
    steps = 8
    fast = run(m, steps, record=("final", "energy"))
    slot = run(m, steps, sliding=False, record=("final", "energy"))
    ora = oracle_run(m, steps, energy=True)
    scale = max(1.0, float(np.abs(ora["positions"]).max()))
    np.testing.assert_allclose(fast.positions, slot.positions, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(fast.positions, ora["positions"], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(fast.energy, ora["energy"], rtol=0, atol=1e-12)
    assert fast.broken.tolist() == slot.broken.tolist()


def test_scenes_are_not_rectangles_and_use_every_feature():
    """The frames above have several runs, some along the first axis; r = 1..3, 1D and 2D."""
    across, dims, radii = 0, set(), set()
    for seed in range(6):
        m = multi_leader_scene(seed)
        lat = m.lattice
        dims.add(lat.dim)
        radii.add(lat.r)
        for seg in segments(m):
            order2, runs, rstart = sl.frame_runs(seg.order, seg.fstart, lat.strides)
            assert sorted(order2.tolist()) == sorted(seg.order.tolist())
            assert np.all(np.diff(rstart[1:]) >= 1)  # every frame has a run
            across += int(np.sum(runs[:, 2] > 1))
        assert len(segments(m)) == 2  # the release splits the run
    assert across > 0 and dims == {1, 2} and radii == {1, 2, 3}
    assert any(simulate(multi_leader_scene(s), steps=8).broken.size for s in range(1, 6, 2))


def _box_centroids_direct(xs, ks, coef, lat):
    """sum_m c_m (B_m - x_k) / sum_m c_m ((2m+1)^d - 1), summed slot by slot in numpy."""
    d = lat.dim
    out = np.zeros((d, len(ks)))
    norm = sl.coefficient_norm(coef, d)
    for m, cm in enumerate(coef, start=1):
        if cm == 0:
            continue
        for off in itertools.product(range(-m, m + 1), repeat=d):
            if any(off):
                out += cm * xs[:, ks + int(np.dot(off, lat.strides))]
    return out / norm


@pytest.mark.parametrize(
    ("shape", "r", "coef"),
    [
        ((13, 11), 2, [-1.0, 1.0]),  # the ring of radius 2
        ((13, 11), 3, [0.0, -1.0, 1.0]),  # the ring of radius 3
        ((12, 14), 3, [0.5, -0.2, 0.7]),  # weights w = (1, 0.5, 0.7)
        ((12, 14), 2, [1.0, 0.0]),  # radius-1 ball in a range-2 frame
        ((12, 12), 3, [0.0, 0.0, 1.0]),  # the plain ball, generic radius
        ((12, 12), 2, [0.0, 2.0]),  # a single scaled box
        ((40,), 3, [0.3, -0.1, 0.5]),
        ((40,), 2, [0.0, 1.0]),
    ],
)
def test_explicit_coefficients_match_direct_sums(shape, r, coef):
    coef = np.asarray(coef)
    lat = Lattice(shape, order=r)
    rng = np.random.default_rng(len(shape) * 10 + r)
    corners = [tuple(n - 1 for n in shape), tuple(0 for _ in shape)]
    mid = tuple(n // 3 for n in shape)
    lead = LeaderGroup((corners[0], corners[1], mid), Velocity((0.0,) * lat.dim))
    seg = segments(Model(lat, leaders=(lead,)))[0]
    order2, runs, rstart = sl.frame_runs(seg.order, seg.fstart, lat.strides)
    xs = np.ascontiguousarray(lat.pad(lat.reference() + rng.normal(0, 0.1, (*shape, lat.dim))).T)
    tmp = np.zeros((lat.dim, int(np.diff(seg.fstart).max())))
    cbuf = np.zeros((lat.dim, r + 1, sl.RUN_MAX + 2 * r))
    inv = 1.0 / sl.coefficient_norm(coef, lat.dim)
    for f in range(1, seg.fstart.size - 1):
        lo, hi = seg.fstart[f], seg.fstart[f + 1]
        sl.sweep_runs(xs, runs, rstart[f], rstart[f + 1], coef, inv, tmp, cbuf)
        want = _box_centroids_direct(xs, order2[lo:hi], coef, lat)
        np.testing.assert_allclose(tmp[:, : hi - lo], want, rtol=1e-13, atol=1e-12)


def test_weights_to_coefficients():
    np.testing.assert_allclose(sl.weights_to_coefficients([1.0, 0.5, 0.7]), [0.5, -0.2, 0.7])
    np.testing.assert_array_equal(sl.unit_ball_coefficients(3), [0.0, 0.0, 1.0])
    # total weight: 8 slots at distance 1 weigh 1, 16 at distance 2 weigh -0.1
    assert sl.coefficient_norm(sl.weights_to_coefficients([1.0, -0.1]), 2) == pytest.approx(6.4)


def test_long_runs_are_cut_and_deterministic_across_chunks():
    """Frames that are 300-wide rows are cut into runs of at most RUN_MAX; reruns and chunk
    sizes agree bit for bit."""
    L = 300
    m = Model(
        Lattice((6, L), order=2),
        initial=Initial("random", amplitude=0.05, seed=3),
        leaders=(LeaderGroup(tuple((0, j) for j in range(L)), Velocity((0.01, -0.02))),),
    )
    seg = segments(m)[0]
    _, runs, _ = sl.frame_runs(seg.order, seg.fstart, m.lattice.strides)
    assert runs[:, 1].max() == sl.RUN_MAX
    a = run(m, 40)
    b = run(m, 40)
    c = run(m, 40, chunk=7)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.positions, c.positions)
    ref = run(m, 40, sliding=False)
    np.testing.assert_allclose(a.positions, ref.positions, rtol=0, atol=1e-12 * L)


def test_three_dimensional_lattices_keep_the_direct_sum():
    lat = Lattice((3, 3, 3))
    seg = segments(Model(lat, leaders=(LeaderGroup(((0, 0, 0),), Velocity((0.1, 0, 0))),)))[0]
    assert sl.frame_runs(seg.order, seg.fstart, lat.strides) is None


def test_fracture_prefilter_skips_no_late_break():
    """A slow pull breaks its first bonds many steps in: the check skipped while the moves add
    up to less than the slack must find every break at the step the oracle finds it."""
    m = Model(
        Lattice((7, 6), order=2),
        initial=Initial("random", amplitude=0.02, seed=5),
        leaders=(
            LeaderGroup(((6, 5), (6, 4)), Velocity((0.004, 0.003))),
            LeaderGroup(((0, 0),), Velocity((-0.002, 0.0), until=20)),
        ),
        fracture=Fracture(threshold=1.04),
    )
    steps = 40
    res = run(m, steps, chunk=13)
    ora = oracle_run(m, steps)
    assert res.broken_step.size > 0 and res.broken_step.min() > 10
    kern = sorted(
        (tuple(map(tuple, p)), int(s))
        for p, s in zip(res.broken.tolist(), res.broken_step, strict=True)
    )
    orac = sorted(
        ((tuple(k), tuple(q)) if k <= q else (tuple(q), tuple(k)), s)
        for k, q, s, _ in ora["broken"]
    )
    kern = sorted(((a, b) if a <= b else (b, a), s) for (a, b), s in kern)
    assert kern == orac
    np.testing.assert_allclose(res.positions, ora["positions"], rtol=0, atol=1e-12 * 10)


@pytest.fixture
def threads(monkeypatch):
    """Force the two-thread sweep, with a frame threshold the test chooses."""

    def use(min_frame):
        monkeypatch.setattr(sim, "THREADS", True)
        monkeypatch.setattr(sl, "THREAD_MIN_FRAME", min_frame)

    return use


@pytest.mark.parametrize("seed", [1, 2, 5])
def test_two_threads_equal_one_bit_for_bit(threads, seed):
    """Every frame shared (threshold 1): multi-leader scenes with releases and breaks."""
    m = multi_leader_scene(seed)
    one = run(m, 12, record=("final", "energy"))
    threads(1)
    two = run(m, 12, record=("final", "energy"))
    again = run(m, 12, record=("final", "energy"), chunk=5)
    for res in (two, again):
        np.testing.assert_array_equal(res.positions, one.positions)
        np.testing.assert_array_equal(res.energy, one.energy)
        assert res.broken.tolist() == one.broken.tolist()


def test_two_threads_above_the_default_threshold(threads):
    """Frames of 2 * THREAD_MIN_FRAME elements (rows next to a leading row) are shared."""
    threads(sl.THREAD_MIN_FRAME)
    n = 2 * sl.THREAD_MIN_FRAME
    m = Model(
        Lattice((4, n), order=1),
        initial=Initial("random", amplitude=0.05, seed=2),
        leaders=(LeaderGroup(tuple((0, j) for j in range(n)), Velocity((0.01, 0.02))),),
    )
    seg = segments(m)[0]
    _, runs, rstart = sl.frame_runs(seg.order, seg.fstart, m.lattice.strides)
    rsplit = sl.split_runs(runs, rstart, sl.THREAD_MIN_FRAME)
    assert np.all(rsplit[1:] < rstart[2:])  # every frame is shared
    two = run(m, 6)
    sim_threads = sim.THREADS
    sim.THREADS = False
    try:
        one = run(m, 6)
    finally:
        sim.THREADS = sim_threads
    np.testing.assert_array_equal(two.positions, one.positions)
