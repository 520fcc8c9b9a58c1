"""Compiled kernel == numpy oracle == the C reference sweep (one time step, fracture)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from discrete import (
    Fracture,
    Initial,
    Lattice,
    LeaderGroup,
    Model,
    NumericalError,
    Velocity,
    simulate,
)
from discrete import Path as PathMotion
from discrete.oracle import oracle_run

SWEEP_C = Path(__file__).resolve().parents[2] / "comparisons" / "studies" / "csweep" / "sweep.c"


def random_scene(seed: int) -> Model:
    """1D / 2D, r = 1..3, a_b != a, true + fictitious leaders, releases, pseudo-leaders,
    random starts and (mostly) fracture with thresholds that do break bonds."""
    rng = np.random.default_rng(seed)
    d = 1 if seed % 3 == 0 else 2
    r = 1 + seed % 3
    shape = (int(rng.integers(4, 9)),) if d == 1 else tuple(int(n) for n in rng.integers(3, 7, 2))
    a_b = float(rng.choice([1.0, 1.1, 0.9]))
    lat = Lattice(shape, order=r, spacing=1.0, boundary_distance=a_b)
    k = tuple(int(rng.integers(0, n)) for n in shape)
    v = tuple(rng.uniform(-0.05, 0.05, d))
    groups = [
        LeaderGroup(
            (k,),
            Velocity(v, until=int(rng.integers(3, 8))),
            release=int(rng.integers(4, 9)) if seed % 2 else None,
        ),  # fmt: skip
    ]
    f = tuple([-1] + [int(rng.integers(0, n)) for n in shape[1:]])
    pts = ((2.0, *rng.uniform(-0.1, 0.1, d)), (6.0, *rng.uniform(-0.1, 0.1, d)))
    groups.append(LeaderGroup((f,), PathMotion(pts), release=5 if seed % 4 == 1 else None))
    pseudo = ()
    corner = tuple(n - 1 for n in shape)
    if seed % 2 == 0 and corner != k:
        pseudo = (corner,)
    frac = None
    if seed % 5 != 4:
        frac = Fracture(threshold=float(rng.uniform(1.02, 1.08)), rho=float(rng.choice([1.0, 0.8])))
    init = Initial("random", amplitude=0.05, seed=seed)
    return Model(lat, initial=init, leaders=tuple(groups), pseudo_leaders=pseudo, fracture=frac)


def _bond_key(k, q):
    k, q = tuple(int(c) for c in k), tuple(int(c) for c in q)
    return (k, q) if k <= q else (q, k)


@pytest.mark.parametrize("seed", range(12))
def test_kernel_matches_oracle(seed):
    m = random_scene(seed)
    steps = 12
    res = simulate(m, steps=steps, record=("final", "energy"))
    ora = oracle_run(m, steps, energy=True)
    np.testing.assert_allclose(res.positions, ora["positions"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.energy, ora["energy"], rtol=0, atol=1e-12)
    # the padded state (fictitious frame included) too
    lat = m.lattice
    pad = ora["padded"].reshape(-1, lat.dim)
    np.testing.assert_allclose(res.state, pad, rtol=0, atol=1e-12)
    kern = sorted(
        (_bond_key(*p), int(s), float(e))
        for p, s, e in zip(res.broken.tolist(), res.broken_step, res.broken_energy, strict=True)
    )
    orac = sorted((_bond_key(k, q), s, e) for k, q, s, e in ora["broken"])
    assert [b[:2] for b in kern] == [b[:2] for b in orac]
    np.testing.assert_allclose([b[2] for b in kern], [b[2] for b in orac], atol=1e-12)


def test_random_scenes_exercise_every_feature():
    """The scenes above do break bonds, release leaders and use r = 3 (else the test is weak)."""
    broke = sum(simulate(random_scene(s), steps=12).broken.shape[0] > 0 for s in range(12))
    assert broke >= 6
    assert {random_scene(s).lattice.r for s in range(12)} == {1, 2, 3}
    assert any(g.release for s in range(12) for g in random_scene(s).leaders)


def c_scene(L, r, steps):
    lead = LeaderGroup(((L - 1, L - 1),), Velocity((0.01, 0.01), until=steps))
    return Model(Lattice((L, L), order=r), leaders=(lead,))


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None or not SWEEP_C.exists():
        pytest.skip("no C compiler or no sweep.c")
    exe = tmp_path_factory.mktemp("sweep") / "sweep"
    subprocess.run([cc, "-O2", "-o", str(exe), str(SWEEP_C)], check=True)
    return exe


def _c_checksum(exe, L, r, steps):
    out = subprocess.run([str(exe), str(L), str(r), str(steps)], capture_output=True, text=True)
    return float(re.search(r"checksum=(\S+)", out.stdout).group(1))


@pytest.mark.parametrize("r", [1, 2])
def test_c_sweep_checksum(sweep, r):
    L = 20
    assert simulate(c_scene(L, r, 500), steps=500).positions.sum() == pytest.approx(
        _c_checksum(sweep, L, r, 500), rel=1e-12
    )
    chk = _c_checksum(sweep, L, r, 60)
    assert oracle_run(c_scene(L, r, 60), 60)["positions"].sum() == pytest.approx(chk, rel=1e-12)
    assert simulate(c_scene(L, r, 60), steps=60).positions.sum() == pytest.approx(chk, rel=1e-12)


def test_fracture_flag_off_equals_plain_kernel():
    """An infinite threshold skips the bookkeeping; a huge finite one must give the same run."""
    m = c_scene(10, 2, 50)
    plain = simulate(m, steps=50)
    from dataclasses import replace

    frac = simulate(replace(m, fracture=Fracture(threshold=1e9)), steps=50)
    none = simulate(replace(m, fracture=Fracture(threshold=np.inf)), steps=50)
    np.testing.assert_array_equal(plain.positions, frac.positions)
    np.testing.assert_array_equal(plain.positions, none.positions)
    assert plain.intact is None and none.intact is None and frac.intact is not None


def test_nonfinite_position_names_step_and_element():
    # two leaders at 1.5e308 each: their common neighbours' sums overflow at step 1
    lat = Lattice((4, 4))
    lead = LeaderGroup(((3, 3), (3, 2)), PathMotion(((1.0, 1.5e308, 0.0),)))
    with pytest.raises(NumericalError, match=r"step 1, element \[2, [0-9]\]"):
        simulate(Model(lat, leaders=(lead,)), steps=3)


def test_trajectory_energy_and_progress_records():
    m = c_scene(6, 1, 10)
    calls = []
    res = simulate(
        m, steps=10, record=("trajectory", "energy"), every=3, chunk=4,
        progress=lambda done, total: calls.append((done, total)),
    )  # fmt: skip
    assert res.trajectory_steps.tolist() == [0, 3, 6, 9, 10]
    assert calls == [(4, 10), (8, 10), (10, 10)]
    for s, x in zip(res.trajectory_steps, res.trajectory, strict=True):
        np.testing.assert_array_equal(x, simulate(m, steps=int(s)).positions)
    from discrete import dee

    assert res.energy.shape == (11,)
    assert res.energy[0] == 0.0
    assert res.energy[-1] == pytest.approx(dee(m.lattice, res.positions), abs=1e-13)
    assert simulate(m, steps=10).energy is None


def test_until_equilibrium_stops_and_warns():
    m = c_scene(5, 1, 10)
    res = simulate(m, until_equilibrium=True, tol=1e-12)
    assert res.equilibrium_reached and 10 < res.t < 5000
    prev = simulate(m, steps=res.t - 1).positions
    assert np.abs(res.positions - prev).max() <= 1e-12
    with pytest.warns(UserWarning, match="no equilibrium"):
        short = simulate(m, until_equilibrium=True, tol=1e-12, max_steps=20)
    assert short.t == 20 and short.equilibrium_reached is False


def test_import_discrete_is_light():
    code = "import sys, discrete; print([m for m in ('skfem', 'matplotlib') if m in sys.modules])"
    import sys

    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_three_dimensional_lattice_matches_oracle():
    """The kernel is dimension-generic: a 3D lattice with fracture agrees with the oracle."""
    lat = Lattice((3, 4, 3), order=1, boundary_distance=1.1)
    m = Model(
        lat,
        initial=Initial("random", amplitude=0.05, seed=1),
        leaders=(LeaderGroup(((2, 3, 2),), Velocity((0.05, 0.02, -0.03))),),
        fracture=Fracture(threshold=1.08),
    )
    res = simulate(m, steps=6, record=("energy",))
    ora = oracle_run(m, 6, energy=True)
    np.testing.assert_allclose(res.positions, ora["positions"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.energy, ora["energy"], rtol=0, atol=1e-12)
    assert len(res.broken) == len(ora["broken"]) > 0
