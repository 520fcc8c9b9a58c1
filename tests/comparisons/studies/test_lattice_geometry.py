"""The lattice-size benchmark's identified geometry, at toy sizes (L = 6, 8, 10; FE level 0)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from comparisons.engine import FECache, continuum_setup
from comparisons.studies._bench_plots import bench_figures
from comparisons.studies.benchmarks import lattice_geometry as lg
from comparisons.studies.benchmarks import lattice_size as ls
from continuum.mesh import patch_box
from discrete import equilibrium


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> FECache:
    return FECache(tmp_path_factory.mktemp("fe-cache"))


@pytest.fixture(scope="module")
def toy(cache) -> dict:
    return lg.identified_geometry(
        (6, 8, 10),
        (6, 8),
        (1,),
        block=lambda L: 1,
        u_rel=ls.U_REL,
        fits=[("patch",)],
        level=0,
        cache=cache,
        rate=ls._rate,
    )


def test_identified_rows_have_every_field_and_a_finite_rate(toy):
    assert toy["orders"]["1"]["patch"]["identify_sizes"] == [6, 8]
    rows = toy["orders"]["1"]["patch"]
    assert rows["L"] == [6, 8, 10]
    assert rows["source"] == ["identified", "identified", "carried"]
    for key in ("rms", "rms_fixed", "max", "level", "estimate", "seconds"):
        assert len(rows[key]) == 3 and all(math.isfinite(v) for v in rows[key]), key
    assert rows["level"] == [0, 0, 0]
    assert math.isfinite(rows["rate_rms"]) and math.isfinite(rows["rate_rms_fixed"])
    assert rows["rate_rms"] > 0  # the error falls with L at the identified geometry
    # the fitted geometry beats the fixed one by far at every size, carried included
    assert all(a < 0.2 * b for a, b in zip(rows["rms"], rows["rms_fixed"], strict=True))
    patch = rows["parameters"]["patch"]
    for v, iv in zip(patch[:2], rows["interval"]["patch"][:2], strict=True):
        assert iv[0] <= v <= iv[1]
    assert rows["interval"]["patch"][2] is None and rows["at_bound"]["patch"][2] is None


def test_carried_value_is_the_extrapolation_of_the_identified_ones(toy):
    rows = toy["orders"]["1"]["patch"]
    p6, p8, p10 = rows["parameters"]["patch"]
    slope = (p8 - p6) / (1 / 8 - 1 / 6)
    limit = p6 - slope / 6
    assert p10 == pytest.approx(limit + slope / 10, rel=1e-9)
    ex = rows["extrapolation"]["patch"]
    assert ex["limit"] == pytest.approx(limit, rel=1e-9)
    assert ex["slope"] == pytest.approx(slope, rel=1e-9)


def test_carried_fit_is_exact_for_a_value_linear_in_one_over_L():
    v, v_inf, c = lg.carried([12, 24, 48], [2 + 3 / 12, 2 + 3 / 24, 2 + 3 / 48], 96)
    assert (v, v_inf, c) == pytest.approx((2 + 3 / 96, 2.0, 3.0), rel=1e-12)
    assert lg.carried([12], [0.07], 96) == (0.07, 0.07, 0.0)


def test_corner_scene_is_the_fixed_geometry_at_the_default_patch():
    L, b = 24, 2
    scene = lg.corner_scene(L, 1, b, ls.U_REL)
    setup = continuum_setup(scene.model, scene.continuum)
    boxes = np.array([patch_box(p, setup.problem.domain) for p in setup.problem.loads])
    low = boxes[boxes[:, 0] < L / 2]
    # the union of the corner leaders' patches is the block of their cells
    assert (low[:, 0].min(), low[:, 1].max()) == (-0.5, b - 0.5)
    assert (low[:, 2].min(), low[:, 3].max()) == (-0.5, b - 0.5)
    assert setup.scale == pytest.approx(ls.U_REL * L * math.sqrt(2))
    # the scene's lattice is the fixed benchmark's lattice, pulled the same way
    x_scene = equilibrium(scene.model)
    x_bench = equilibrium(ls.lattice_model(L, 1))
    assert np.abs(x_scene - x_bench).max() < 1e-9


def test_corner_scene_refuses_a_block_that_does_not_fit():
    with pytest.raises(ValueError, match="does not fit"):
        lg.corner_scene(6, 1, 4, ls.U_REL)


def test_lattice_figure_draws_the_identified_geometry_beside_the_rates(toy):
    fixed = {"rms": [0.1, 0.08, 0.07], "max": [0.2, 0.15, 0.1], "rate_rms": 0.8}
    ident = {"leaders": toy}
    doc = {"lattice": {"sizes": [6, 8, 10], "orders": {"1": fixed}, "identified": ident}}
    [(name, fig)] = bench_figures(doc)
    assert name == "lattice"
    assert len(fig.axes) == 2
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert any("identified" in s and "rate" in s for s in labels)
    assert fig.axes[1].get_legend_handles_labels()[1] == ["r = 1: patch (leaders: patch fit)"]


def test_highlights_quote_the_identified_rate(toy):
    from comparisons.studies import highlights

    fixed = {"rms": [0.1, 0.08, 0.07], "max": [0.2, 0.15, 0.1], "rate_rms": 0.8}
    lat = {"sizes": [6, 8, 10], "orders": {"1": fixed}, "identified": {"leaders": toy}}
    h = highlights({"lattice": lat})
    assert h["lattice_rate_rms_r1"] == 0.8
    rate = toy["orders"]["1"]["patch"]["rate_rms"]
    assert h["lattice_rate_rms_r1_leaders_patch_identified"] == rate


def test_block_geometry_is_one_square_per_corner_beyond_the_last_leader(tmp_path):
    cache = FECache(tmp_path)
    kw = {"u_rel": ls.U_REL, "tolerance": 1e-3, "cache": cache}
    block = lg.corner_objective(12, 1, 2, ["patch"], geometry="block", **kw)
    setup = block.setup((0.25,))
    [low] = [p for p in setup.problem.loads if p.centre == (0.0, 0.0)]
    assert patch_box(low, setup.problem.domain) == (-0.5, 1.25, -0.5, 1.25)
    leaders = lg.corner_objective(12, 1, 2, ["patch"], geometry="leaders", **kw)
    assert np.array_equal(block.target, leaders.target)  # the same lattice is fitted
    assert leaders.bounds(leaders.params[0])[0] == lg.PATCH_MIN  # no segment patches
    # at patch 0.5 both geometries cover the same cells: the same continuum up to the mesh
    a, b = block.rms((0.5,), 0), leaders.rms((0.5,), 0)
    assert a == pytest.approx(b, rel=0.05)
    # one leader per corner: the two geometries are the same problem
    one = [lg.corner_objective(8, 1, 1, ["patch"], geometry=g, **kw) for g in lg.GEOMETRIES]
    assert one[0].rms((0.1,), 0) == pytest.approx(one[1].rms((0.1,), 0), rel=1e-12)
    with pytest.raises(ValueError, match="geometry"):
        lg.corner_objective(8, 1, 1, ["patch"], geometry="cells", **kw)


def test_a_failed_carried_size_is_recorded_and_left_out_of_the_rate(toy, cache, monkeypatch):
    from comparisons.engine import ComparisonError

    def stalls(*args, **kwargs):
        raise ComparisonError("homogenized (mesh level 0): amg-cg solve did not converge")

    monkeypatch.setattr(lg, "_evaluate", stalls)
    kw = {"block": lambda L: 1, "u_rel": ls.U_REL, "fits": [("patch",)], "level": 0}
    res = lg.identified_geometry((6, 8, 10), (6, 8), (1,), cache=cache, rate=ls._rate, **kw)
    rows = res["orders"]["1"]["patch"]
    assert "did not converge" in rows["errors"]["10"]
    assert rows["rms"][2] is None and rows["level"][2] is None
    assert rows["rms"][:2] == toy["orders"]["1"]["patch"]["rms"][:2]  # cached fits, unchanged
    assert rows["rate_rms"] == pytest.approx(ls._rate([6, 8], rows["rms"][:2]))
    lat = {"sizes": [6, 8, 10], "orders": {}, "identified": {"leaders": res}}
    [(_, fig)] = bench_figures({"lattice": lat})  # the gap is drawn, not a crash
    assert len(fig.axes) == 2


def test_a_row_whose_rms_still_moves_is_measured_on_the_next_level(toy, cache):
    kw = {"block": lambda L: 1, "u_rel": ls.U_REL, "fits": [("patch",)], "level": 0}
    base = toy["orders"]["1"]["patch"]
    moved = [abs(f - r) / f for r, f in zip(base["rms"], base["rms_finer"], strict=True)]
    assert base["moved"] == pytest.approx(moved) and min(moved) > 0
    # one fitted size, so no fit level is chosen: only the rows' measuring level moves
    one = lg.identified_geometry((6, 8, 10), (6,), (1,), cache=cache, rate=ls._rate, **kw)
    one = one["orders"]["1"]["patch"]
    assert one["level"] == [0, 0, 0]
    # a threshold below every move: each row goes one level up, then stops at max_level
    res = lg.identified_geometry((6, 8, 10), (6,), (1,), cache=cache, rate=ls._rate,
                                 rms_move=0.0, max_level=2, **kw)  # fmt: skip
    rows = res["orders"]["1"]["patch"]
    assert rows["level"] == [1, 1, 1]
    assert rows["parameters"] == one["parameters"]  # the geometry is not refitted
    assert rows["rms"] == pytest.approx(one["rms_finer"], rel=1e-12)
    obj = lg.corner_objective(10, 1, 1, ["patch"], geometry="leaders", u_rel=ls.U_REL,
                              tolerance=1e-3, cache=cache)  # fmt: skip
    assert rows["rms_finer"][2] == pytest.approx(obj.rms((rows["parameters"]["patch"][2],), 2))
    # a threshold above every move keeps the fit's level
    res = lg.identified_geometry((6, 8, 10), (6,), (1,), cache=cache, rate=ls._rate,
                                 rms_move=max(one["moved"]) * 1.01, max_level=2, **kw)  # fmt: skip
    assert res["orders"]["1"]["patch"]["level"] == [0, 0, 0]


def test_a_size_whose_carried_geometry_still_moves_is_fitted_on_the_next_level(toy, cache):
    from comparisons.identify import fit

    kw = {"block": lambda L: 1, "u_rel": ls.U_REL, "fits": [("patch",)], "level": 0}
    res = lg.identified_geometry((6, 8), (6, 8), (1,), cache=cache, rate=ls._rate,
                                 rms_move=0.0, max_level=2, **kw)  # fmt: skip
    patch = res["orders"]["1"]["patch"]["parameters"]["patch"]
    base = toy["orders"]["1"]["patch"]["parameters"]["patch"]
    assert patch[0] == base[0]  # the first size: nothing carried yet, the given level
    obj = lg.corner_objective(8, 1, 1, ["patch"], geometry="leaders", u_rel=ls.U_REL,
                              tolerance=1e-3, cache=cache)  # fmt: skip
    assert patch[1] == pytest.approx(fit(obj, level=1).parameters["patch"], abs=1e-12)
    assert abs(patch[1] - base[1]) > 1e-6  # which is not the level-0 fit
