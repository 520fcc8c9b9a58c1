"""The public Python API: ``import comparisons`` names, laziness, short reprs, rich display."""

from __future__ import annotations

import importlib
import io
import subprocess
import sys

import numpy as np
import pytest

import comparisons
import continuum
import discrete
from comparisons.engine import continuum_setup

WINGS = ("scenes", "engine", "identify", "sweep", "figures", "export", "errors", "provenance")


def _python(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    return out.stdout.strip()


def test_import_comparisons_loads_neither_scikit_fem_nor_matplotlib_nor_the_wings():
    code = (
        "import sys, comparisons\n"
        "heavy = [m for m in sys.modules if m.split('.')[0] in ('skfem', 'matplotlib')]\n"
        f"wings = [m for m in {WINGS!r} if 'comparisons.' + m in sys.modules]\n"
        "print(heavy, wings, len(comparisons.__all__))"
    )
    assert _python(code) == f"[] [] {len(comparisons.__all__)}"


def test_a_discrete_run_through_the_api_loads_no_fe_or_plotting():
    code = (
        "import sys, comparisons as cf\n"
        "out = cf.run_scene(cf.load_scene('fig4-pull-fni'))\n"
        "print(out.t, [m for m in sys.modules if m.split('.')[0] in ('skfem', 'matplotlib')])"
    )
    t, heavy = _python(code).split(" ", 1)
    assert int(t) > 0 and heavy == "[]"


@pytest.mark.parametrize("name", comparisons.__all__)
def test_every_public_name_is_its_wings_object(name):
    value = getattr(comparisons, name)
    home = importlib.import_module(f"comparisons.{comparisons._HOME[name]}")
    if name == comparisons._HOME[name]:  # identify, sweep: the wing itself, callable
        assert value is home and callable(value)
    else:
        assert value is getattr(home, name)
    assert name in dir(comparisons)


def test_star_import_gives_exactly_all():
    ns: dict = {}
    exec("from comparisons import *", ns)
    assert sorted(k for k in ns if not k.startswith("__")) == sorted(comparisons.__all__)


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nonesuch'"):
        comparisons.nonesuch  # noqa: B018


@pytest.mark.parametrize("name", ["identify", "sweep"])
def test_a_wing_named_like_its_function_is_that_function_too(name):
    code = (
        f"import comparisons.{name}._{'fit' if name == 'identify' else 'run'} as m\n"
        "import inspect, comparisons\n"  # the wing was bound first, as the CLI does it
        f"from comparisons.{name} import {name} as f\n"
        f"w = comparisons.{name}\n"
        "print(w.__name__, callable(w), inspect.signature(w) == inspect.signature(f), "
        "m.__name__)"
    )
    sub = "_fit" if name == "identify" else "_run"
    assert _python(code) == f"comparisons.{name} True True comparisons.{name}.{sub}"


def test_calling_the_identify_wing_calls_identify(monkeypatch):
    import comparisons.identify._output as out

    seen = []
    monkeypatch.setattr(
        comparisons.identify, "identify", lambda *a, **k: seen.append((a, k)) or "fitted"
    )
    assert comparisons.identify("scene", "cauchy", ["poisson"], tolerance=1e-2) == "fitted"
    assert seen == [(("scene", "cauchy", ["poisson"]), {"tolerance": 1e-2})]
    assert out.identify is not comparisons.identify.identify  # the patch was on the wing only


# ------------------------------------------------------------------ reprs
def test_run_outcome_and_result_reprs_are_one_short_line():
    scene = comparisons.load_scene("fig14-crack-stable")
    scene = comparisons.with_steps(scene, 60)
    out = comparisons.run_scene(scene)
    r = repr(out)
    assert "\n" not in r and len(r) < 160 and "array" not in r
    assert "scene='fig14-crack-stable'" in r and "shape=12x12" in r and "t=60" in r
    assert f"broken={len(out.broken)}" in r and f"dee={out.final_dee:.6g}" in r
    assert len(out.broken) > 0  # the repr shows a real count, not a default

    res = discrete.simulate(scene.model, steps=60, record=("final", "energy", "trajectory"))
    r = repr(res)
    assert "\n" not in r and len(r) < 160 and "array" not in r
    assert r.startswith("Result(shape=12x12, t=60, ")
    assert f"dee={res.energy[-1]:.6g}" in r and f"broken={len(res.broken)}" in r
    assert f"frames={len(res.trajectory_steps)}" in r


def test_direct_outcome_repr_gives_the_held_time():
    out = comparisons.run_scene(comparisons.load_scene("fig8-fni"))
    assert repr(out).startswith("RunOutcome(scene='fig8-fni', method='direct', shape=12x12, t=100,")


def test_comparison_and_solution_reprs_are_one_short_line(tmp_path, monkeypatch):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "cache"))
    scene = comparisons.load_scene("fig8-fni")
    cmp = comparisons.compare_scene(scene, cache=False)
    r = repr(cmp)
    assert "\n" not in r and len(r) < 200 and "array" not in r
    for name, m in cmp.metrics["models"].items():
        assert f"{name}={m['rms']:.4g}" in r
    assert r.startswith("Comparison(scene='fig8-fni', nodes=144, ")

    setup = continuum_setup(scene.model, scene.continuum)
    sol = continuum.get_model("cauchy").solve(setup.problem, setup.material, level=0)
    r = repr(sol)
    assert "\n" not in r and len(r) < 160 and "array" not in r
    assert r.startswith(f"Solution(model='cauchy', level=0, ndofs={sol.ndofs}, ")
    assert f"energy={sol.energy:.6g}" in r


# ------------------------------------------------------------------ rich display
def test_repr_png_draws_the_deformed_lattice():
    out = comparisons.run_scene(comparisons.with_steps(comparisons.load_scene("fig4-pull-fni"), 5))
    png = out._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 2000
    from PIL import Image

    img = Image.open(io.BytesIO(png))
    assert img.size[0] > 200 and img.size[1] > 200
    # the drawing follows the data: another state gives another image
    pull = comparisons.load_scene("fig4-pull-fni")
    other = comparisons.run_scene(comparisons.with_steps(pull, 60))
    assert other._repr_png_() != png


def test_figure_marks_the_true_leaders():
    out = comparisons.run_scene(comparisons.with_steps(comparisons.load_scene("fig4-pull-fni"), 5))
    lead = out.leader_positions()
    lat = out.scene.model.lattice
    idx = [k for g in out.scene.model.leaders for k in g.indices if lat.is_true(k)]
    assert len(lead) == len(idx) > 0
    np.testing.assert_array_equal(lead[0], out.positions[tuple(idx[0])])


def test_figure_draws_the_intact_and_the_broken_bonds():
    out = comparisons.run_scene(
        comparisons.with_steps(comparisons.load_scene("fig14-crack-stable"), 300)
    )
    ax = out.figure().axes[0]
    intact, broken = (c for c in ax.collections if c.__class__.__name__ == "LineCollection")
    nx, ny = out.scene.model.lattice.shape
    orthogonal = sum(1 for k, q in out.broken.tolist() if np.abs(np.subtract(k, q)).sum() == 1)
    assert len(broken.get_segments()) == len(out.broken) > 0
    assert len(intact.get_segments()) == (nx - 1) * ny + nx * (ny - 1) - orthogonal
    k, q = out.broken[0]
    np.testing.assert_allclose(
        broken.get_segments()[0], [out.positions[tuple(k)], out.positions[tuple(q)]]
    )
    dots = [c for c in ax.collections if c.__class__.__name__ == "PathCollection"]
    np.testing.assert_allclose(dots[-1].get_offsets(), out.leader_positions())


def test_png_of_a_chain():
    chain = comparisons.load_scene("appendix-1d-chain")
    out = comparisons.run_scene(comparisons.with_steps(chain, 3))
    assert out._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n" and "shape=21" in repr(out)
