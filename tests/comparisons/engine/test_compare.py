"""Comparison engine: mapping, FE cache, metrics of a real comparison, output files, CLI."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import discrete
from comparisons.cli import main
from comparisons.engine import _compare as C
from comparisons.engine import _discrete, _fe, _output
from comparisons.engine._cache import FECache, solve_key
from comparisons.engine._mapping import (
    ComparisonError,
    continuum_domain,
    continuum_setup,
    leader_displacement,
)
from comparisons.scenes import load_scene
from continuum.problem import EdgeLoad, PatchLoad, PointLoad

CORNERS = """
name = "small-corners"
description = "6x6 opposed corners (test)"
[lattice]
shape = [6, 6]
order = {order}
spacing = {a}
[[leaders]]
at = [[0, 0]]
motion = {{ velocity = [-0.01, -0.01], until = 50 }}
[[leaders]]
at = [[5, 5]]
motion = {{ velocity = [{v}, 0.01], until = 50 }}
[run]
until = "equilibrium"
[continuum]
models = {models}
refine = 0
length = 1.5
{extra}
"""

VERTEX = """
name = "small-vertex"
description = "6x6 vertex pulled, left and bottom frames held (test)"
[lattice]
shape = [6, 6]
order = 1
[[leaders]]
frame = ["left", "bottom"]
motion = "still"
[[leaders]]
at = [[5, 5]]
motion = { velocity = [0.01, 0.01], until = 50 }
[run]
until = "equilibrium"
[continuum]
models = ["cauchy"]
refine = 0
"""


def scene_file(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def corners(
    tmp_path,
    *,
    order=1,
    a=1.0,
    v=0.01,
    extra="",
    models='["cauchy", "homogenized"]',
    name="scene.toml",
):
    text = CORNERS.format(order=order, a=a, v=v, extra=extra, models=models)
    return load_scene(scene_file(tmp_path, text, name))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "fe-cache"))
    return FECache()


# -------------------------------------------------------------------- mapping
def test_domains_follow_spec_4():
    cells = continuum_domain((12, 10), 2.0, "cells")
    assert (cells.x0, cells.x1, cells.y0, cells.y1) == (-1.0, 23.0, -1.0, 19.0)
    nodes = continuum_domain((12, 10), 2.0, "nodes")
    assert (nodes.x0, nodes.x1, nodes.y0, nodes.y1) == (0.0, 22.0, 0.0, 18.0)
    with pytest.raises(ComparisonError, match="2D"):
        continuum_domain((5,), 1.0)


LB, RT = ("left", "bottom"), ("right", "top")


def test_true_leaders_become_patches_with_final_displacement(tmp_path):
    sc = corners(tmp_path, a=2.0)
    setup = continuum_setup(sc.model, sc.continuum)
    assert setup.time == 50.0
    loads = sorted(setup.problem.loads, key=lambda ld: ld.centre)
    assert loads == [
        PatchLoad(centre=(0.0, 0.0), half_width=1.0, displacement=(-0.5, -0.5), reach=LB),
        PatchLoad(centre=(10.0, 10.0), half_width=1.0, displacement=(0.5, 0.5), reach=RT),
    ]
    assert setup.scale == pytest.approx(0.5 * np.sqrt(2))
    assert setup.loaded == ((0, 0), (5, 5))
    assert setup.material.length == pytest.approx(3.0)  # 1.5 a with a = 2
    # the same at an earlier comparison time, and as point loads
    pt = corners(tmp_path, extra='load = "point"', models='["second_gradient"]', name="p.toml")
    setup = continuum_setup(pt.model, pt.continuum, time=10)
    assert PointLoad(point=(5.0, 5.0), displacement=(0.1, 0.1)) in setup.problem.loads


def test_held_fictitious_frames_become_clamped_edges(tmp_path):
    sc = load_scene(scene_file(tmp_path, VERTEX))
    loads = continuum_setup(sc.model, sc.continuum).problem.loads
    edges = sorted((ld for ld in loads if isinstance(ld, EdgeLoad)), key=lambda e: e.side)
    assert edges == [EdgeLoad("bottom", (0.0, 0.0), True), EdgeLoad("left", (0.0, 0.0), True)]
    assert [ld.centre for ld in loads if isinstance(ld, PatchLoad)] == [(5.0, 5.0)]


def test_unmappable_leaders_are_refused(tmp_path):
    partial = VERTEX.replace('frame = ["left", "bottom"]', "at = [[-1, 2], [-1, 3]]")
    sc = load_scene(scene_file(tmp_path, partial, "partial.toml"))
    with pytest.raises(ComparisonError, match="only part of the left frame"):
        continuum_setup(sc.model, sc.continuum)
    forever = VERTEX.replace(", until = 50", "").replace('until = "equilibrium"', "steps = 10")
    sc = load_scene(scene_file(tmp_path, forever, "forever.toml"))
    with pytest.raises(ComparisonError, match="moves forever"):
        continuum_setup(sc.model, sc.continuum)


def test_released_leaders_are_not_loads(tmp_path):
    text = VERTEX.replace(
        "motion = { velocity = [0.01, 0.01], until = 50 }",
        "motion = { velocity = [0.01, 0.01], until = 50 }\nrelease = 60",
    )
    sc = load_scene(scene_file(tmp_path, text))
    assert (5, 5) in leader_displacement(sc.model, 60)
    assert (5, 5) not in leader_displacement(sc.model, 61)
    assert any(
        isinstance(ld, PatchLoad)
        for ld in continuum_setup(sc.model, sc.continuum, time=60).problem.loads
    )
    with pytest.raises(ComparisonError, match="U = 0"):  # only the still frames are left
        continuum_setup(sc.model, sc.continuum, time=61)


def test_loaded_vertices_are_boundary_leaders_or_corners_of_a_loaded_edge():
    assert C._loaded_vertices((6, 6), [(0, 0), (5, 5), (2, 2)]) == [(0, 0), (5, 5)]
    right_edge = [(5, j) for j in range(6)]
    assert C._loaded_vertices((6, 6), right_edge) == [(5, 0), (5, 5)]


# ---------------------------------------------------------------------- cache
def test_second_compare_reads_the_cache_and_a_changed_scene_misses(tmp_path, cache, monkeypatch):
    sc = corners(tmp_path)
    first = C.compare_scene(sc, models=["cauchy"], cache=cache)
    assert not first.metrics["models"]["cauchy"]["fe"]["cached"]
    assert any((cache.root / "fe").glob("*.npz"))
    calls = []

    def no_solve(*args, **kwargs):
        calls.append(args)
        raise AssertionError("the FE solver ran although the result is cached")

    monkeypatch.setattr(_fe, "solve_model", no_solve)
    again = C.compare_scene(sc, models=["cauchy"], cache=FECache())
    assert again.metrics["models"]["cauchy"]["fe"]["cached"]
    np.testing.assert_array_equal(again.u_models["cauchy"], first.u_models["cauchy"])
    assert again.flat_metrics() == first.flat_metrics()
    np.testing.assert_array_equal(again.fe["cauchy"].mesh_u, first.fe["cauchy"].mesh_u)

    changed = corners(tmp_path, v=0.012, name="changed.toml")  # another leader displacement
    with pytest.raises(AssertionError, match="cached"):
        C.compare_scene(changed, models=["cauchy"], cache=FECache())
    assert calls
    with pytest.raises(AssertionError, match="cached"):  # --no-cache never reads
        C.compare_scene(sc, models=["cauchy"], cache=FECache(enabled=False))


def test_damaged_fe_entries_are_recomputed_and_the_numbers_do_not_change(tmp_path, cache, caplog):
    import logging

    sc = corners(tmp_path)
    first = C.compare_scene(sc, models=["cauchy"], cache=cache)
    entries = sorted((cache.root / "fe").glob("*.npz"))
    assert len(entries) == 2  # levels 0 and 1
    entries[0].write_bytes(entries[0].read_bytes()[:100])  # truncated
    entries[1].write_bytes(b"PK\x03\x04garbage")
    with caplog.at_level(logging.WARNING, logger="comparisons.engine._store"):
        again = C.compare_scene(sc, models=["cauchy"], cache=FECache())
    damaged = [r for r in caplog.records if "damaged fe cache entry" in r.getMessage()]
    assert len(damaged) == 2
    assert not again.metrics["models"]["cauchy"]["fe"]["cached"]
    assert again.flat_metrics() == first.flat_metrics()
    third = C.compare_scene(sc, models=["cauchy"], cache=FECache())  # replaced: hits again
    assert third.metrics["models"]["cauchy"]["fe"]["cached"]


def test_cli_compare_runs_uncached_when_the_cache_root_is_a_file(tmp_path, monkeypatch, caplog):
    import logging

    root = tmp_path / "not-a-dir"
    root.write_text("")
    monkeypatch.setenv("CENTROID_FE_CACHE", str(root))
    out = tmp_path / "cmp"
    args = ["compare", str(scene_file(tmp_path, VERTEX)), "--out", str(out), "--no-figures"]
    with caplog.at_level(logging.WARNING, logger="comparisons.engine._store"):
        assert main(args) == 0
    assert sorted(p.name for p in out.iterdir()) == ["compare.npz", "fe_cauchy.npz", "metrics.json"]
    (msg,) = [r.getMessage() for r in caplog.records if r.name == "comparisons.engine._store"]
    assert "continuing without caching" in msg and root.read_text() == ""


def test_cache_key_covers_problem_model_level_probes_and_code(tmp_path, monkeypatch):
    sc = corners(tmp_path)
    setup = continuum_setup(sc.model, sc.continuum)
    pts = sc.model.lattice.reference().reshape(-1, 2)
    base = dict(problem=setup.problem, material=setup.material, model="cauchy", level=1, probes=pts)
    k0 = solve_key(**base)
    assert solve_key(**base) == k0
    assert solve_key(**{**base, "level": 2}) != k0
    assert solve_key(**{**base, "model": "homogenized"}) != k0
    assert solve_key(**{**base, "probes": pts + 1e-9}) != k0
    other = continuum_setup(
        corners(tmp_path, extra="young = 2.0", name="y.toml").model,
        corners(tmp_path, extra="young = 2.0", name="y.toml").continuum,
    )
    assert solve_key(**{**base, "material": other.material}) != k0
    monkeypatch.setattr(
        "comparisons.engine._store.code_version", lambda package: "0.1.0+changed-solver"
    )
    assert solve_key(**base) != k0


# ------------------------------------------------------------------ compare
@pytest.fixture(scope="module")
def small_comparison(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("small")
    return C.compare_scene(corners(tmp), cache=FECache(tmp / "fe-cache"))


def test_comparison_arrays_and_metrics_are_consistent(small_comparison):
    cmp = small_comparison
    n = 36
    assert cmp.points.shape == cmp.u_discrete.shape == (n, 2)
    assert set(cmp.u_models) == {"cauchy", "homogenized"}
    U = cmp.metrics["U"]
    for name, u in cmp.u_models.items():
        m = cmp.metrics["models"][name]
        d = np.linalg.norm(cmp.u_discrete - u, axis=1)
        assert m["rms"] == pytest.approx(np.sqrt(np.mean(d**2)) / U, rel=1e-12)
        assert m["max"] == pytest.approx(d.max() / U, rel=1e-12)
        # rigid patches: the loaded nodes carry exactly the leader displacement
        np.testing.assert_allclose(u[[0, n - 1]], [[-0.5, -0.5], [0.5, 0.5]], atol=1e-10)
        assert 0 < m["hausdorff"] <= m["max"] + 1e-12  # nodes are matched material points
        assert set(m["error"]) == {k for k in m if k not in ("error", "fe")}
        assert m["fe"]["level"] == 1 and m["fe"]["refine"] == 0
        assert m["fe"]["error_estimate"] == pytest.approx(m["error"]["max"], abs=1e-3)
    np.testing.assert_allclose(cmp.u_discrete[[0, n - 1]], [[-0.5, -0.5], [0.5, 0.5]], atol=1e-12)
    assert cmp.metrics["discrete"]["method"] == "direct"
    assert cmp.metrics["discrete"]["residual"] < 1e-12


def test_point_symmetric_scene_has_equal_defects_at_both_pulled_corners(small_comparison):
    m = small_comparison.metrics
    assert m["loaded_vertices"] == [[0, 0], [5, 5]]
    for part in [m["discrete"], *m["models"].values()]:
        near = part["convexity_defect_near"]
        assert near["0,0"] == pytest.approx(near["5,5"], rel=1e-6, abs=1e-9)
        assert near["0,0"] <= part["convexity_defect"] + 1e-12
        assert part["convexity_defect"] > 0.01  # pulled corners: the sides sag inside the hull


def test_fe_tolerance_drives_the_refinement(tmp_path, cache):
    sc = corners(tmp_path, extra="degree = 1")  # P1: cheap levels
    # measured on this scene: max |u_L - u_{L+1}| / U = 3.3e-3 (L = 0), 1.3e-3 (L = 1)
    loose = C.compare_scene(sc, models=["homogenized"], tolerance=5e-3, cache=cache)
    tight = C.compare_scene(sc, models=["homogenized"], tolerance=2e-3, cache=cache)
    lo, hi = (c.metrics["models"]["homogenized"]["fe"] for c in (loose, tight))
    assert lo["error_estimate"] <= 5e-3 and hi["error_estimate"] <= 2e-3
    assert hi["level"] > lo["level"]
    assert hi["converged"] and lo["converged"]


def test_cauchy_loses_convexity_near_the_pulled_vertex_second_gradient_much_less(shared_fe_cache):
    """The continuum half of the paper's Fig 4/5 claim, on the static vertex scene.

    Measured (levels 0/1, radius 3 a): Cauchy 0.1489 a, second gradient 0.0398 a (FE error
    estimates 8e-5 and 5e-6).
    """
    from comparisons.scenes import parse_scene

    base = load_scene("fig5-static-fni")
    doc = json.loads(json.dumps(base.raw))
    doc["continuum"].update(models=["cauchy", "second_gradient"], refine=0)
    doc["continuum"].pop("tolerance", None)
    sc = parse_scene(doc, source=base.source)
    cmp = C.compare_scene(sc, cache=FECache(shared_fe_cache))
    models = cmp.metrics["models"]
    near = {n: m["convexity_defect_near"]["11,11"] for n, m in models.items()}
    err = {n: m["error"]["convexity_defect_near"]["11,11"] for n, m in models.items()}
    assert near["cauchy"] > 0.1  # a tenth of a lattice step inside the hull
    assert near["cauchy"] - err["cauchy"] > 2.5 * (near["second_gradient"] + err["second_gradient"])


def test_finer_boundary_sampling_keeps_the_node_metrics(tmp_path, small_comparison):
    sc = corners(tmp_path)
    fine = C.compare_scene(sc, models=["homogenized"], boundary_refine=4, cache=False)
    coarse = small_comparison.metrics["models"]["homogenized"]
    m = fine.metrics["models"]["homogenized"]
    assert fine.metrics["boundary_refine"] == 4
    assert fine.fe["homogenized"].values.shape == (36 + 4 * 20, 2)  # nodes + 4 per boundary edge
    assert m["rms"] == pytest.approx(coarse["rms"], rel=1e-9)  # same nodes, same mesh
    assert m["hausdorff"] == pytest.approx(coarse["hausdorff"], abs=0.02)
    assert m["hausdorff"] != coarse["hausdorff"]  # the FE boundary is sampled between nodes


def test_direct_equilibrium_equals_the_stepped_limit(tmp_path):
    sc = corners(tmp_path)
    direct = _discrete.run_discrete(sc)
    stepped = _discrete.run_discrete(sc, prefer_direct=False)
    assert direct.method == "direct" and stepped.method == "step"
    np.testing.assert_allclose(direct.positions, stepped.positions, atol=1e-8)
    assert stepped.residual < 1e-8


def test_equilibrium_residual_uses_the_crack_elements():
    # the notched uniaxial scene stops at equilibrium with broken bonds: each free element
    # is at the centroid of its neighbours only with x_k + rho (q - k) for broken slots
    sc = load_scene("fig16-notch")
    state = _discrete.run_discrete(sc)
    assert state.method == "step" and len(state.result.broken) > 0
    assert state.residual < 1e-8
    ignoring_cracks = discrete.equilibrium_residual(
        sc.model, state.result.state, None, time=state.time
    )
    assert ignoring_cracks > 1e-2


def test_residual_of_a_weighted_lattice_uses_its_weights(tmp_path):
    """The direct equilibrium of a weighted lattice is a fixed point of the weighted rule."""
    import dataclasses

    from discrete import Lattice

    sc = corners(tmp_path)
    lat = Lattice(sc.model.lattice.shape, order=2, weights=(1.0, 0.3))
    sc = dataclasses.replace(sc, model=dataclasses.replace(sc.model, lattice=lat))
    direct = _discrete.run_discrete(sc)
    assert direct.method == "direct" and direct.residual < 1e-12
    stepped = _discrete.run_discrete(sc, prefer_direct=False)
    np.testing.assert_allclose(stepped.positions, direct.positions, atol=1e-7)
    # the plain mean over the slots is not the rule of this lattice: it sees a residual
    state = discrete.padded_with_leaders(sc.model, direct.positions, direct.time)
    k = lat.true_flat
    plain = state[k[:, None] + lat.flat_offsets].mean(axis=1) - state[k]
    assert np.linalg.norm(plain, axis=1).max() > 1e3 * max(direct.residual, 1e-15)


def test_not_at_equilibrium_warns(tmp_path, cache):
    text = CORNERS.format(order=1, a=1.0, v=0.01, extra="", models='["homogenized"]').replace(
        'until = "equilibrium"', "steps = 20"
    )
    text += "[fracture]\nthreshold = 100.0\n"  # fracture bookkeeping: no direct solve
    sc = load_scene(scene_file(tmp_path, text))
    with pytest.warns(_discrete.EquilibriumWarning, match="not at equilibrium"):
        cmp = C.compare_scene(sc, models=["homogenized"], cache=cache)
    assert cmp.metrics["time"] == 20.0
    assert cmp.metrics["discrete"]["method"] == "step"
    # the same scene run to equilibrium does not warn
    sc = load_scene(scene_file(tmp_path, text.replace("steps = 20", 'until = "equilibrium"')))
    with warnings.catch_warnings():
        warnings.simplefilter("error", _discrete.EquilibriumWarning)
        C.compare_scene(sc, models=["homogenized"], cache=cache)


def test_scene_without_continuum_is_refused(tmp_path):
    text = VERTEX.split("[continuum]")[0]
    sc = load_scene(scene_file(tmp_path, text))
    with pytest.raises(ComparisonError, match=r"no \[continuum\] table"):
        C.compare_scene(sc)


# ------------------------------------------------------------------- output
def test_write_comparison_files(small_comparison, tmp_path):
    out = tmp_path / "out"
    _output.write_comparison(small_comparison, out)
    with np.load(out / "compare.npz") as z:
        for key in ("points", "u_discrete", "u_cauchy", "u_homogenized"):
            assert z[key].shape == (36, 2) and z[key].dtype == np.float64
        np.testing.assert_array_equal(z["u_cauchy"], small_comparison.u_models["cauchy"])
    m = json.loads((out / "metrics.json").read_text())
    assert set(m["models"]) == {"cauchy", "homogenized"}
    assert m["models"]["cauchy"]["rms"] == small_comparison.metrics["models"]["cauchy"]["rms"]
    fe = small_comparison.fe["cauchy"]
    with np.load(out / "fe_cauchy.npz") as z:  # the FE mesh and field, for `export`
        np.testing.assert_array_equal(z["points"], fe.mesh_points)
        np.testing.assert_array_equal(z["triangles"], fe.mesh_triangles)
        np.testing.assert_array_equal(z["displacement"], fe.mesh_u)


def test_write_comparison_is_all_or_nothing(small_comparison, tmp_path, monkeypatch):
    import comparisons.io as io

    def broken_writer(arrays, **kw):
        def write(fh):
            fh.write(b"PK")
            raise OSError("disk full")

        return write

    monkeypatch.setattr(io, "npz_writer", broken_writer)
    out = tmp_path / "new" / "out"
    with pytest.raises(OSError, match="disk full"):
        _output.write_comparison(small_comparison, out)
    assert not (tmp_path / "new").exists()


def test_cli_compare_writes_outputs(tmp_path, cache, capsys):
    path = scene_file(tmp_path, VERTEX)
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--out", str(out), "--no-figures"]) == 0
    expected = ["compare.npz", "fe_cauchy.npz", "metrics.json"]
    assert sorted(p.name for p in out.iterdir()) == expected
    text = capsys.readouterr().out
    assert "cauchy" in text and "rms/U" in text
    capsys.readouterr()
    assert main(["compare", str(path), "--out", str(out), "--models", "nonsense"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}: continuum.models: " in err[0] and "'nonsense'" in err[0]
    figs = tmp_path / "figs"
    assert main(["compare", str(path), "--out", str(figs), "--quiet"]) == 0
    assert (figs / "overlay.pdf").read_bytes().startswith(b"%PDF")
    assert (figs / "compare.npz").is_file() and (figs / "metrics.json").is_file()


def test_cli_compare_bad_scene_is_one_line_exit_2(tmp_path, capsys):
    path = scene_file(tmp_path, VERTEX.split("[continuum]")[0])
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "continuum" in err[0]
    assert not out.exists()


def test_a_zero_patch_is_what_lies_beyond_a_corner_node(tmp_path):
    """patch = 0: the quarter cell outside the corner node moves with the leader."""
    import dataclasses

    from continuum import solve_cauchy

    sc = corners(tmp_path, a=2.0)
    spec = dataclasses.replace(sc.continuum, patch=0.0)
    setup = continuum_setup(sc.model, spec)
    corner = min(setup.problem.loads, key=lambda ld: ld.centre)
    assert corner.half_width == 0.0 and corner.reach == LB
    sol = solve_cauchy(setup.problem, setup.material, level=0)
    inside = np.array([[-0.9, -0.9], [-0.5, -0.1], [-0.1, -0.5]])  # beyond the node (0, 0)
    np.testing.assert_allclose(sol.evaluate(inside), [[-0.5, -0.5]] * 3, atol=1e-12)
