"""Chunks of the time loop: sized by the measured time per step, results independent of them.

A quiet run hands control back to Python (where Ctrl-C is raised) after every
compiled call, so no call may last much longer than ``CALL_SECONDS``. The
clock is injected: the tests give every step a known cost and check the call
sizes the run chose, never the wall time.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import discrete.kernel as kernel
from discrete import Fracture, Lattice, LeaderGroup, Model, Still, Velocity, simulate

sim = importlib.import_module("discrete.simulate")


def _pulled(n=8):
    lat = Lattice((n, n))
    return Model(lat, leaders=(LeaderGroup(((n - 1, n - 1),), Velocity((0.01, 0.004))),))


def _fake_clock(monkeypatch, cost):
    """Every kernel call advances a fake clock by the cost of its steps; returns the call log.

    ``cost(t)`` is the seconds step ``t -> t + 1`` takes (vectorised over ``t``).
    """
    now = [0.0]
    calls = []
    real = kernel.run_segment

    def timed(*args):
        status, done, bad = real(*args)
        t0, nsteps = args[1], args[2]
        if nsteps > 0:
            seconds = float(np.sum(cost(np.arange(t0, t0 + done))))
            calls.append((t0, int(nsteps), seconds))
            now[0] += seconds
        return status, done, bad

    monkeypatch.setattr(sim, "_clock", lambda: now[0])
    monkeypatch.setattr(kernel, "run_segment", timed)
    return calls


def test_calls_last_about_call_seconds_at_a_steady_rate(monkeypatch):
    cost = 1e-4  # seconds per step: 20,000 steps are 2 s of work
    calls = _fake_clock(monkeypatch, lambda t: np.full(t.shape, cost))
    res = simulate(_pulled(), steps=20_000)
    assert res.t == 20_000 and sum(n for _, n, _ in calls) == 20_000
    assert calls[0][1] == sim.FIRST_CHUNK
    for _, n, seconds in calls:
        assert seconds <= max(sim.CALL_SECONDS, sim.FIRST_CHUNK * cost) * (1 + 1e-9)
        assert n <= sim.CALL_SECONDS / cost + 1e-9
    # and not needlessly small: doubling up to the target, then full calls
    ramp = int(np.ceil(np.log2(sim.CALL_SECONDS / cost / sim.FIRST_CHUNK))) + 1
    assert len(calls) <= ramp + int(np.ceil(20_000 * cost / sim.CALL_SECONDS / 0.99)) + 1


def test_the_chunk_shrinks_when_steps_get_slower(monkeypatch):
    def cost(t):
        return np.where(t < 25_000, 1e-5, 2e-3)

    calls = _fake_clock(monkeypatch, cost)
    simulate(_pulled(), steps=31_000)
    slow = [i for i, (t0, _, _) in enumerate(calls) if t0 >= 25_000]
    assert len(slow) >= 5
    # a call lasts at most CALL_SECONDS times how much slower its steps are than the last call's
    for i in range(1, len(calls)):
        (_, n_prev, s_prev), (_, n, s) = calls[i - 1], calls[i]
        bound = sim.CALL_SECONDS * (s / n) / (s_prev / n_prev)
        assert s <= bound * (1 + 1e-9), (calls[i - 1], calls[i])
    for i in slow[1:]:  # once the slow rate is known, calls are back under CALL_SECONDS
        assert calls[i][2] <= sim.CALL_SECONDS * (1 + 1e-9)


def test_an_unmeasurably_fast_call_only_doubles_the_chunk(monkeypatch):
    calls = _fake_clock(monkeypatch, lambda t: np.zeros(t.shape))
    simulate(_pulled(), steps=3_000)
    sizes = [n for _, n, _ in calls]
    assert sizes[:4] == [sim.FIRST_CHUNK * 2**i for i in range(4)]
    assert all(b <= 2 * a for a, b in zip(sizes, sizes[1:], strict=False))


def test_an_explicit_chunk_is_kept(monkeypatch):
    calls = _fake_clock(monkeypatch, lambda t: np.ones(t.shape))  # slow steps do not override it
    simulate(_pulled(), steps=100, chunk=30)
    assert [n for _, n, _ in calls] == [30, 30, 30, 10]


def _everything():
    """Fracture, a release, energy and trajectory records: all the state carried across calls."""
    lat = Lattice((9, 7), order=2)
    left = tuple(map(tuple, lat.frame("left").tolist()))
    return Model(
        lat,
        leaders=(
            LeaderGroup(left, Still()),
            LeaderGroup(((8, 6),), Velocity((0.03, 0.02), until=60), release=90),
        ),
        fracture=Fracture(threshold=1.06),
    )


@pytest.mark.parametrize("pattern", ["steady", "erratic"])
def test_adaptive_chunks_give_the_results_of_one_call(monkeypatch, pattern):
    m = _everything()
    opts = dict(steps=400, record=("final", "energy", "trajectory"), every=7)
    whole = simulate(m, chunk=10_000, **opts)
    assert whole.broken.shape[0] > 0  # the scene exercises the fracture bookkeeping

    def cost(t):
        if pattern == "steady":
            return np.full(t.shape, 1e-3)
        return np.where((t // 37) % 2, 4e-3, 1e-4)

    calls = _fake_clock(monkeypatch, cost)
    parts = simulate(m, **opts)
    assert len(calls) > 5  # really cut into many calls of varying size
    np.testing.assert_array_equal(parts.positions, whole.positions)
    np.testing.assert_array_equal(parts.energy, whole.energy)
    np.testing.assert_array_equal(parts.trajectory, whole.trajectory)
    np.testing.assert_array_equal(parts.trajectory_steps, whole.trajectory_steps)
    np.testing.assert_array_equal(parts.broken, whole.broken)
    np.testing.assert_array_equal(parts.broken_step, whole.broken_step)
