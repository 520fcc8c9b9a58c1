"""A scene does only what it asks for: no bookkeeping, history or solver it does not need.

Covered elsewhere, not repeated here:

* a discrete-only ``centroid-fe run`` imports neither scikit-fem nor matplotlib:
  ``tests/test_cli_run.py::test_discrete_run_imports_no_fe_or_plotting`` and
  ``tests/test_discrete_kernel.py`` (``import discrete``);
* no history arrays in ``result.npz`` unless recorded:
  ``tests/test_cli_run.py::test_minimal_record_has_no_history``;
* FE results cached by content hash, a rerun skips the solver:
  ``tests/test_compare.py::test_second_compare_reads_the_cache_and_a_changed_scene_misses``;
* FE refinement stops at the requested tolerance:
  ``tests/continuum/test_continuum_refine.py::test_refines_until_tolerance_and_estimate_is_honest``
  and ``tests/test_compare.py::test_fe_tolerance_drives_the_refinement``.

The measured figures (direct vs stepping speed-up, early stop, history cost,
cache speed-up, fracture overhead) come from ``centroid-fe bench`` (section
``needs`` and ``kernel``).
"""

from __future__ import annotations

import inspect
import subprocess
import sys

import numpy as np
import pytest

import discrete
from discrete import Fracture, Lattice, LeaderGroup, Model, Velocity, kernel


@pytest.fixture
def kernel_calls(monkeypatch):
    """Record the named arguments of every ``run_segment`` call made by ``simulate``."""
    real = kernel.run_segment
    sig = inspect.signature(real.py_func)
    calls = []

    def spy(*args):
        calls.append(sig.bind(*args).arguments)
        return real(*args)

    monkeypatch.setattr(kernel, "run_segment", spy)
    return calls


def _corner(fracture=None, shape=(6, 6)) -> Model:
    lead = LeaderGroup(((shape[0] - 1, shape[1] - 1),), Velocity((0.05, 0.05), until=20))
    return Model(Lattice(shape, order=1), leaders=(lead,), fracture=fracture)


def test_no_threshold_means_no_fracture_bookkeeping(kernel_calls):
    res = discrete.simulate(_corner(), steps=30)
    assert res.intact is None and res.broken.shape == (0, 2, 2) and not res.split
    assert kernel_calls and all(not c["check"] and not c["use_table"] for c in kernel_calls)
    assert all(c["intact"].size == 0 for c in kernel_calls)


def test_infinite_threshold_is_no_threshold(kernel_calls):
    res = discrete.simulate(_corner(Fracture(threshold=np.inf)), steps=30)
    assert res.intact is None
    assert all(not c["check"] and not c["use_table"] for c in kernel_calls)


def test_defects_without_threshold_cut_but_never_check(kernel_calls):
    res = discrete.simulate(
        _corner(Fracture(threshold=np.inf, defects=(((0, 0), (1, 0)),))), steps=30
    )
    assert len(res.broken) == 1
    assert all(c["use_table"] and not c["check"] for c in kernel_calls)


def test_a_threshold_turns_the_check_on(kernel_calls):
    """The spy can see a check: the tests above would fail if simulate always checked."""
    discrete.simulate(_corner(Fracture(threshold=1.2)), steps=30)
    assert all(c["check"] for c in kernel_calls)


def test_no_history_buffers_unless_recorded(kernel_calls):
    res = discrete.simulate(_corner(), steps=50)
    assert res.energy is None and res.trajectory is None and res.trajectory_steps is None
    for c in kernel_calls:
        assert c["energy"].size == 0 and c["traj"].size == 0 and c["every"] == 0
    kernel_calls.clear()
    res = discrete.simulate(_corner(), steps=50, record=("final", "energy", "trajectory"), every=10)
    assert res.energy.shape == (51,) and res.trajectory.shape[0] == 6
    assert any(c["energy"].size > 0 and c["every"] == 10 for c in kernel_calls)


def test_direct_scene_never_steps(monkeypatch):
    from comparisons.engine._compare import run_discrete
    from comparisons.engine._run import run_scene
    from comparisons.scenes import load_scene

    def no_stepping(*a, **k):
        raise AssertionError("simulate was called for an equilibrium-only scene")

    monkeypatch.setattr(discrete, "simulate", no_stepping)
    scene = load_scene("fig8-fni")  # method = "direct"
    out = run_scene(scene)
    assert out.method == "direct" and out.t == 100  # the corners are held from t = 100
    state = run_discrete(scene)  # comparisons solve the equilibrium directly too
    assert state.method == "direct" and state.residual < 1e-12


def test_early_stop_at_the_first_quiet_step():
    model = _corner(shape=(8, 8))
    tol = 1e-9
    res = discrete.simulate(model, until_equilibrium=True, tol=tol, max_steps=100_000)
    assert res.equilibrium_reached and 20 < res.t < 100_000
    traj = discrete.simulate(model, steps=res.t, record=("final", "trajectory")).trajectory
    move = np.abs(np.diff(traj[-3:], axis=0)).reshape(2, -1, 2)
    move = np.linalg.norm(move, axis=-1).max(axis=1)
    assert move[1] <= tol < move[0]  # stopped at the first step that moved less than tol
    np.testing.assert_allclose(res.positions, traj[-1], rtol=0, atol=0)


def test_discrete_stress_and_bench_sections_import_no_fe_or_plotting(tmp_path):
    code = (
        "import sys\n"
        "from comparisons.cli import main\n"
        f"rc = main(['stress', '--fast', '--only', 'rho_zero', '--out', r'{tmp_path / 's'}', "
        "'--quiet'])\n"
        "heavy = sorted({m.split('.')[0] for m in sys.modules} & {'skfem', 'matplotlib'})\n"
        "print(rc, heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "0 []", out.stdout + out.stderr
