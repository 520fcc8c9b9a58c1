"""The identification section: stencil limits, full-size results on disk, the tiny build."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from comparisons.engine import FECache
from comparisons.figures import ERRORMAP_GID, figure_style
from comparisons.identify import Objective, parameters_for
from comparisons.provenance import scene_hash
from comparisons.report import ReportConfig, ReportContext, registered_sections
from comparisons.report import _identified_fits as F
from comparisons.report._identified import stencil_numbers
from comparisons.scenes import load_scene

TITLE = "Identified continua"


@pytest.mark.parametrize(
    ("name", "l2", "axis", "diagonal"),
    [
        # FNI: S2 = 6, S4 = 6, S22 = 4 -> c1 = -1/6, c2 = 1/12
        ("fig8-fni", -1 / 6 + 0.75 / 12, -1 / 6 + 1 / 12, -1 / 6 + 0.5 / 12),
        # SNI (5 x 5 box): S2 = 50, S4 = 170, S22 = 100 -> c1 = -1/2, c2 = 13/60
        ("fig8-sni", -0.5 + 0.75 * 13 / 60, -0.5 + 13 / 60, -0.5 + 0.5 * 13 / 60),
        # w = [1, -0.1]: S2 = 1.6, S4 = -10.4, S22 = -5.6 -> c1 = 7/8, c2 = -1/3
        ("fig8-sni-neg", 0.875 - 0.25, 0.875 - 1 / 3, 0.875 - 1 / 6),
    ],
)
def test_stencil_numbers_are_the_continuum_limit_relative_to_the_laplacian(
    name, l2, axis, diagonal
) -> None:
    n = stencil_numbers(load_scene(name).model.lattice)
    assert n["l2"] == pytest.approx(l2)
    assert n["l2_axis"] == pytest.approx(axis)
    assert n["l2_diagonal"] == pytest.approx(diagonal)


def _doc(scene, model="homogenized", fit=("patch",), patch=0.2, **kw) -> dict:
    doc = {
        "scene": scene.name,
        "model": model,
        "fit": list(fit),
        "parameters": {"patch": patch},
        "interval": {"patch": [patch - 0.01, patch + 0.01]},
        "at_bound": {"patch": False},
        "notes": [],
        "rms": 0.0123,
        "rms_default": 0.0456,
        "level": 0,
        "provenance": {"scene": scene_hash(scene.raw)},
    }
    doc.update(kw)
    return doc


def _write(path, doc, mtime=None) -> None:
    path.mkdir(parents=True)
    (path / "identify.json").write_text(json.dumps(doc))
    if mtime is not None:
        os.utime(path / "identify.json", (mtime, mtime))


def test_full_result_is_the_newest_matching_document(tmp_path) -> None:
    scene = load_scene("fig8-fni")
    _write(tmp_path / "identify" / "old", _doc(scene, patch=0.1), mtime=1.0e9)
    _write(tmp_path / "mine", _doc(scene, patch=0.3), mtime=1.7e9)
    _write(tmp_path / "stale", _doc(scene, patch=0.9, provenance={"scene": "0" * 64}), 1.8e9)
    _write(tmp_path / "other", _doc(scene, model="cauchy", patch=0.8), mtime=1.9e9)
    doc, day = F.full_result(scene, "homogenized", ("patch",), root=tmp_path)
    assert doc["parameters"]["patch"] == 0.3
    assert day == "2023-11-14"
    assert F.full_result(scene, "homogenized", ("offset",), root=tmp_path) is None
    assert F.full_result(scene, "homogenized", ("patch",), root=tmp_path / "none") is None


def test_a_full_result_on_disk_replaces_the_reduced_fit(tmp_path, monkeypatch) -> None:
    scene = load_scene("fig8-fni")
    monkeypatch.setattr(F, "RESULTS_ROOT", tmp_path)
    cache = FECache(tmp_path / "cache")
    _write(tmp_path / "identify" / "run", _doc(scene, patch=0.2))
    fit = F.fit_model(scene, "homogenized", ("patch",), cache)
    assert fit.source == "full" and fit.date is not None
    assert fit.values == {"patch": 0.2} and fit.rms == 0.0123 and fit.rms_default == 0.0456
    assert fit.interval["patch"] == pytest.approx((0.19, 0.21))
    obj = Objective(scene, "homogenized", parameters_for("homogenized", ["patch"], "t"), cache)
    u, U = obj.field((0.2,), 0)
    np.testing.assert_allclose(fit.u, u)
    assert fit.U == U
    np.testing.assert_allclose(fit.node_error, np.linalg.norm(obj.target - u, axis=1) / U)


def test_without_a_result_on_disk_the_fit_is_reduced(tmp_path, monkeypatch) -> None:
    scene = load_scene("fig8-fni")
    monkeypatch.setattr(F, "RESULTS_ROOT", tmp_path / "nothing")
    fit = F.fit_model(scene, "homogenized", ("patch",), FECache(tmp_path / "cache"))
    assert fit.source == "reduced" and fit.level == F.REDUCED_LEVEL and fit.date is None
    # the identified patch beats the scene's (the measured reduced value: 0.053 a)
    assert fit.rms < 0.1 * fit.rms_default
    assert 0.0 < fit.values["patch"] < 0.5
    rms = np.sqrt(np.mean(fit.node_error**2))
    assert rms == pytest.approx(fit.rms, rel=1e-9)


def test_with_model_adds_a_model_without_changing_the_rest() -> None:
    scene = load_scene("fig5-static-sni")
    out = F.with_model(scene, "homogenized")
    assert out.continuum.models == (*scene.continuum.models, "homogenized")
    assert out.continuum.patch == scene.continuum.patch and out.model is scene.model
    assert F.with_model(out, "homogenized") is out


@pytest.fixture(scope="module")
def tiny_ctx(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("identified")
    return tmp, ReportContext(ReportConfig(tiny=True, cache_dir=tmp / "cache", progress=False))


def _build(ctx, start: str):
    with figure_style():
        for _, title, build in registered_sections():
            if title.startswith(start):
                return build(ctx)
    raise AssertionError(f"no section {start!r}")


@pytest.fixture(scope="module")
def section(tiny_ctx):
    tmp, ctx = tiny_ctx
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(F, "RESULTS_ROOT", tmp / "no-results")
        return _build(ctx, TITLE)


def test_a_warm_build_keys_every_identified_figure_as_the_cold_one_did(
    section, tiny_ctx, same_recipe_keys
) -> None:
    tmp, ctx = tiny_ctx
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(F, "RESULTS_ROOT", tmp / "no-results")
        warm = _build(ReportContext(ctx.config), TITLE)  # a new context: from the caches only
    assert same_recipe_keys({TITLE: section}, {TITLE: warm}) >= 3


def test_fig8_error_maps_are_the_tables_errors(section, tiny_ctx) -> None:
    """The Fig 8 section (same context: its comparisons are already made) maps every pair."""
    sec = _build(tiny_ctx[1], "Fig 8")
    emap = sec.figures[1]
    rows = {r[0]: r[1] for r in sec.tables[0].rows}
    drawn = [
        (c, ax.get_title())
        for ax in emap.fig.axes
        for c in ax.collections
        if c.get_gid() == ERRORMAP_GID
    ]
    assert len(drawn) == len(rows) == 6 and len({c.get_clim() for c, _ in drawn}) == 1
    for col, title in drawn:
        pair = title.split("\n")[0]
        rms = float(np.sqrt(np.mean(np.asarray(col.get_array()) ** 2)))
        assert rms == pytest.approx(rows[pair], rel=1e-9), pair
    assert "mesh edges are not drawn" in sec.figures[0].caption


def test_section_is_registered_right_after_fig8() -> None:
    orders = {title.split(":")[0]: order for order, title, _ in registered_sections()}
    assert orders["Fig 8"] < orders[TITLE] < orders["Fig 9-12"]


def _table(section, start):
    return next(t for t in section.tables if t.title.startswith(start))


def test_section_prints_no_missing_value_words(section) -> None:
    from comparisons.report._context import fmt

    words = [section.verdict_text, section.claim]
    for t in section.tables:  # cells print as the report prints them
        words += [fmt(c) for row in t.rows for c in row] + [t.note, t.title]
    text = " ".join(words)
    for bad in ("None", "nan", "inf"):
        assert bad not in text.split() and f" {bad}," not in text, bad


def test_identified_rms_is_never_worse_than_the_scenes_for_toolkit_fits(section) -> None:
    rows = _table(section, "Identified continuum").rows
    fitted = [r for r in rows if "scan" not in r[3]]
    assert fitted and all(r[5] <= r[4] + 1e-12 for r in fitted)
    assert all(r[6].startswith("reduced") for r in rows)


def test_verdict_text_carries_the_table_numbers(section) -> None:
    from comparisons.report._context import fmt

    close = _table(section, "Closest continuum").rows
    for row in close:
        assert f"{row[0]} is closest to {row[1]} (rms / U {fmt(row[2])}" in section.verdict_text
    stencil = _table(section, "Continuum limit").rows
    sni = next(r for r in stencil if r[0] == "SNI")
    assert f"l^2 = {fmt(sni[4])} a^2" in section.verdict_text
    # SNI's l^2 is negative: the text must say no real l matches, and the prediction column
    # must agree with the measured profile
    assert sni[4] < 0 and "no real l matches" in section.verdict_text
    assert sni[8] in ("agrees", "disagrees")


def test_error_maps_share_one_scale_and_the_overlay_shares_axes(section) -> None:
    overlay, emap = section.figures[:2]
    cols = [c for ax in emap.fig.axes for c in ax.collections if c.get_gid() == ERRORMAP_GID]
    assert len(cols) >= 4 and len({c.get_clim() for c in cols}) == 1
    axes = [ax for ax in overlay.fig.axes if ax.get_xlabel() == "x / a"]
    assert len(axes) == 4
    assert len({ax.get_xlim() for ax in axes}) == 1 and len({ax.get_ylim() for ax in axes}) == 1
    assert "mesh edges not drawn" in overlay.caption


def test_length_profile_figure_draws_the_sni_scan(section) -> None:
    prof = section.figures[2].fig.axes[0]
    lines = [ln for ln in prof.get_lines() if ln.get_linestyle() == "-"]
    assert any(ln.get_label().startswith("SNI") for ln in lines)
    sni = next(ln for ln in lines if ln.get_label().startswith("SNI"))
    # the scanned lengths of the tiny report, the first the Cauchy limit
    np.testing.assert_allclose(sni.get_xdata(), sorted(F.TINY_LENGTHS))


def test_a_reduced_fit_is_stored_and_read_back_without_refitting(tmp_path, monkeypatch) -> None:
    from comparisons.engine import Store

    scene = load_scene("fig8-fni")
    monkeypatch.setattr(F, "RESULTS_ROOT", tmp_path / "nothing")
    cache, store = FECache(tmp_path / "cache"), Store("identified", tmp_path / "cache")
    first = F.fit_model(scene, "homogenized", ("patch",), cache, store)
    assert store.misses == 1 and len(list((tmp_path / "cache" / "identified").iterdir())) == 1

    def refit(*args, **kw):
        raise AssertionError("a stored fit was recomputed")

    monkeypatch.setattr(F, "identify", refit)
    again = F.fit_model(scene, "homogenized", ("patch",), cache, store)
    assert store.hits == 1
    assert again.values == first.values and again.rms == first.rms
    assert again.interval == first.interval and again.flags == first.flags
    np.testing.assert_array_equal(again.u, first.u)
    np.testing.assert_array_equal(again.node_error, first.node_error)
    # another model or scene is another entry: it is fitted, not read
    with pytest.raises(AssertionError, match="recomputed"):
        F.fit_model(scene, "cauchy", ("patch",), cache, store)


def test_why_text_says_only_what_the_rules_found() -> None:
    from comparisons.report._identified_text import why_text as _why_text
    from comparisons.report._rules import closest_rule, gradient_helps_rule, stencil_sign_rule

    hom = {"FNI": closest_rule({"homogenized": 0.002, "cauchy": 0.03}, "cauchy")}
    no = gradient_helps_rule([(0.01, 0.04), (1.0, 0.1)])
    text = _why_text(hom, {"FNI": no}, {"FNI": stencil_sign_rule(0.6, no.holds)})
    assert "Every lattice is closest to the homogenized continuum" in text and "15 to 15 x" in text
    assert "(FNI), the fourth-order term is not what limits the fit" in text
    cau = {"FNI": closest_rule({"homogenized": 0.05, "cauchy": 0.03}, "cauchy")}
    yes = gradient_helps_rule([(0.01, 0.04), (1.0, 0.01)])
    assert _why_text(cau, {"FNI": yes}, {"FNI": stencil_sign_rule(0.6, yes.holds)}) == ""


def test_gradient_text_for_an_interior_and_a_boundary_optimum() -> None:
    from comparisons.report._identified_text import gradient_text
    from comparisons.report._rules import gradient_helps_rule, stencil_sign_rule

    def fit(profile):
        z = np.zeros((4, 2))
        return F.Fit(
            "s",
            "second_gradient",
            ("length",),
            {"length": 0.3, "patch": 0.1},
            0.02,
            None,
            {"length": None},
            ["scan"],
            "reduced",
            0,
            z,
            1.0,
            profile=profile,
        )

    inner = [(0.01, 0.04), (0.3, 0.02), (1.0, 0.05)]
    h = gradient_helps_rule(inner)
    text = gradient_text(
        {"SNI neg": {"second_gradient": fit(inner)}},
        {"SNI neg": h},
        {"SNI neg": stencil_sign_rule(0.625, h.holds)},
        {"SNI neg": {"l2": 0.625, "l2_diagonal": 0.708, "l2_axis": 0.542}},
    )
    assert "term helps SNI neg" in text and "smallest at l = 0.3 a (0.02, 50 % below 0.04" in text
    assert "implied l = 0.791 a; prediction agrees" in text
    edge = [(0.01, 0.04), (1.0, 0.1)]
    h = gradient_helps_rule(edge)
    text = gradient_text(
        {"SNI": {"second_gradient": fit(edge)}},
        {"SNI": h},
        {"SNI": stencil_sign_rule(-0.34, h.holds)},
        {"SNI": {"l2": -0.34, "l2_diagonal": -0.39, "l2_axis": -0.28}},
    )
    assert (
        "does not help SNI" in text
        and "the Cauchy limit (0.04 at l = 0.01 a, 0.1 at l = 1 a)" in text
    )
    assert "no real l matches; prediction agrees" in text
