"""The vertex zooms draw the local convexity measures they print, from the drawn artists."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons import figures as P
from comparisons.engine import boundary_loop, local_convexity, turning_angles
from comparisons.figures import figure_style


def _grid(nx: int, ny: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([i, j], -1).astype(float)


def _pulled(amp: float, width: float = 1.5) -> np.ndarray:
    """A 12x12 grid whose top-right vertex is pulled out along the diagonal."""
    X = _grid(12, 12)
    r = np.linalg.norm(X - X[-1, -1], axis=-1)
    return X + amp * np.exp(-r / width)[..., None] * np.array([1.0, 1.0]) / np.sqrt(2)


def _panel(x: np.ndarray, title: str, color: str = "#0072B2") -> P.ZoomPanel:
    loop_idx = boundary_loop(x.shape[:2])
    ref = _grid(*x.shape[:2]).reshape(-1, 2)[loop_idx]
    loop = x.reshape(-1, 2)[loop_idx]
    v = int(np.flatnonzero(loop_idx == x.shape[0] * x.shape[1] - 1)[0])
    return P.ZoomPanel(title, loop, loop[v], 3.0, color=color, index=v, reference=ref)


def _by_gid(ax, gid: str) -> list:
    return [a for a in [*ax.lines, *ax.collections] if a.get_gid() == gid]


def _check_drawn(ax, p: P.ZoomPanel) -> dict[str, float]:
    """Recompute the local measures from what is drawn in ``ax`` for panel ``p``."""
    want = local_convexity(p.loop, p.reference, p.index, a=p.unit)
    nodes = [np.asarray(c.get_offsets()) for c in _by_gid(ax, P.TURN_GID)]
    hit = [n for n in nodes if np.allclose(n[3], p.loop[(p.index + 1) % len(p.loop)])]
    assert len(hit) == 1
    drawn = hit[0]  # nodes 3, 2, 1 before the vertex, then 1, 2, 3 after it
    local = np.vstack([drawn[:3], np.asarray(p.vertex)[None], drawn[3:]])
    turns = turning_angles(np.asarray(p.loop))
    m = len(p.loop)
    for k, s in enumerate([-3, -2, -1, 1, 2, 3]):
        # the drawn node is the loop's node, and its turning angle is the table's
        idx = (p.index + s) % m
        assert np.array_equal(local[k if s < 0 else k + 1], p.loop[idx])
        assert turns[idx] in [want[key] for key in want if key.startswith("turn_")]
    assert min(turns[(p.index + s) % m] for s in (-3, -2, -1, 1, 2, 3)) == want["turn_min"]
    marked = [q for c in _by_gid(ax, P.TURN_MIN_GID) for q in np.asarray(c.get_offsets())]
    on_loop = [np.flatnonzero(np.all(p.loop == q, axis=1)) for q in marked]
    worst = [turns[i[0]] for i in on_loop if len(i)]
    assert worst and all(abs(t - want["turn_min"]) < 1e-12 for t in worst)
    return want


def test_zoom_draws_and_prints_exactly_the_local_measures() -> None:
    panels = [_panel(_pulled(a), f"amp {a}") for a in (0.5, 1.5)]
    with figure_style():
        fig = P.vertex_zoom_figure(panels, ncols=2, same_window=True)
    for ax, p in zip(fig.axes, panels, strict=False):
        want = _check_drawn(ax, p)
        (seg,) = [np.asarray(ln.get_xydata()) for ln in _by_gid(ax, P.DEFECT_GID)]
        assert abs(np.linalg.norm(seg[1] - seg[0]) - want["hull_defect"]) < 1e-12
        (hull,) = _by_gid(ax, P.LOCAL_HULL_GID)
        hv = np.asarray(hull.get_xydata())[:-1]
        local = P.draw_local.__globals__["local_polygon"](p.loop, p.index)
        assert all(any(np.allclose(h, q) for q in local) for h in hv)  # hull of those 7 points
        printed = " ".join(t.get_text() for t in ax.texts).replace("\n", ", ")
        assert printed == P.local_label(want)


def test_four_way_overlay_draws_every_boundarys_local_measures() -> None:
    shapes = [_pulled(a, w) for a, w in ((1.0, 1.5), (1.0, 3.0), (1.4, 1.5), (1.4, 3.0))]
    panels = [_panel(x, f"b{n}", c) for n, (x, c) in enumerate(zip(shapes, "rgbk", strict=True))]
    with figure_style():
        fig = P.vertex_overlay_figure(panels, title="four")
    (ax,) = fig.axes
    segs = [np.asarray(ln.get_xydata()) for ln in _by_gid(ax, P.DEFECT_GID)]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    for p in panels:
        want = _check_drawn(ax, p)
        assert f"{p.title}: {P.local_label(want)}" in legend
        if want["hull_defect"] > 0:
            assert any(abs(np.linalg.norm(s[1] - s[0]) - want["hull_defect"]) < 1e-12 for s in segs)
    assert len(_by_gid(ax, P.LOCAL_HULL_GID)) == 4


def test_local_zoom_needs_a_vertex_in_the_loop() -> None:
    x = _pulled(1.0)
    p = _panel(x, "ok")
    with pytest.raises(P.PlotError, match="index"):
        P.ZoomPanel("bad", p.loop, p.vertex, index=len(p.loop))
    with pytest.raises(P.PlotError, match="reference"):
        P.ZoomPanel("bad", p.loop, p.vertex, index=0, reference=p.loop[:-1])


def test_zoom_groups_share_a_window_and_every_panel_the_span() -> None:
    a, b = _pulled(0.5), _pulled(2.5) - 3.0  # two vertices far apart
    panels = [_panel(a, "a1"), _panel(a * 1.01, "a2"), _panel(b, "b1"), _panel(b * 0.99, "b2")]
    with figure_style():
        fig = P.vertex_zoom_figure(panels, ncols=4, groups=[0, 0, 1, 1])
    lims = [(ax.get_xlim(), ax.get_ylim()) for ax in fig.axes[:4]]
    assert lims[0] == lims[1] and lims[2] == lims[3] and lims[0] != lims[2]
    spans = {round(float(np.diff(lim[0])[0]), 12) for lim in lims}
    spans |= {round(float(np.diff(lim[1])[0]), 12) for lim in lims}
    assert len(spans) == 1
    with pytest.raises(P.PlotError, match="groups"):
        P.vertex_zoom_figure(panels, groups=[0, 1])
