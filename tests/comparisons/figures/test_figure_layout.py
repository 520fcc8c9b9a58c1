"""What a reader sees: the defects drawn are the engine's, shared scales and axes,
leaders marked, no text or legend over another (measured on the drawn artists)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from comparisons import figures as P
from comparisons.engine import convexity_defect
from comparisons.figures import figure_style


def _grid(nx: int, ny: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([i, j], -1).astype(float)


def _bent(nx: int = 12, ny: int = 12, amp: float = 1.5) -> np.ndarray:
    """A grid whose top-right vertex is pulled out along the diagonal: a dented boundary."""
    X = _grid(nx, ny)
    r = np.linalg.norm(X - X[-1, -1], axis=-1)
    return X + amp * np.exp(-r / 1.5)[..., None] * np.array([1.0, 1.0]) / np.sqrt(2)


def _segments(fig, gid: str) -> list[np.ndarray]:
    return [
        np.asarray(line.get_xydata())
        for ax in fig.axes
        for line in ax.lines
        if line.get_gid() == gid
    ]


def _length(seg: np.ndarray) -> float:
    return float(np.linalg.norm(seg[1] - seg[0]))


def _ticks(axis) -> list:
    lo, hi = sorted(axis.get_view_interval())
    locs, labels = axis.get_majorticklocs(), axis.get_majorticklabels()
    return [t for loc, t in zip(locs, labels, strict=False) if lo - 1e-9 <= loc <= hi + 1e-9]


def _texts(fig) -> list:
    """Every text the figure draws: suptitle, titles, axis and tick labels, legends, notes."""
    fig.canvas.draw()
    out = [fig._suptitle] if fig._suptitle is not None else []
    legends = list(fig.legends)
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        out += [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        out += _ticks(ax.xaxis) + _ticks(ax.yaxis)
        if ax.get_legend() is not None:
            legends.append(ax.get_legend())
    for leg in legends:
        out += [*leg.get_texts(), leg.get_title()]
    seen, texts = set(), []
    for t in out:
        if id(t) not in seen and t.get_visible() and t.get_text().strip():
            seen.add(id(t))
            texts.append(t)
    return texts


def _overlaps(fig) -> list[tuple[str, str]]:
    """Pairs of drawn texts whose boxes overlap (by more than a sliver)."""
    texts = _texts(fig)
    boxes = [t.get_window_extent().expanded(0.98, 0.9) for t in texts]
    return [
        (a.get_text(), b.get_text())
        for (a, ba), (b, bb) in itertools.combinations(zip(texts, boxes, strict=True), 2)
        if ba.overlaps(bb)
    ]


# -------------------------------------------------- the figure draws the engine's number


def test_zoom_draws_and_prints_the_engine_defect() -> None:
    x = _bent()
    loop = P.boundary_polygon(x)
    v = x[-1, -1]
    panels = [P.ZoomPanel(f"r = {r}", loop, v, r) for r in (1.0, 2.0, 3.0)]
    with figure_style():
        fig = P.vertex_zoom_figure(panels)
    segs = _segments(fig, P.DEFECT_GID)
    assert len(segs) == 3
    for p, seg, ax in zip(panels, segs, fig.axes, strict=False):
        exact = convexity_defect(loop, centre=v, radius=p.radius)
        assert exact > 0
        assert abs(_length(seg) - exact) < 1e-12
        assert P.defect_label(exact) in [t.get_text() for t in ax.texts]
        assert np.linalg.norm(seg[0] - v) <= p.radius + 1e-12  # the point counted is in the disk
    # the largest defect is reached inside an edge here, not at a vertex: a vertex-only
    # measurement would print a smaller number than the table's
    whole = convexity_defect(loop)
    assert whole > 0


def test_panel_hull_draws_the_engine_defect_of_its_boundary() -> None:
    x = _bent(amp=2.0)
    X = _grid(*x.shape[:2])
    outline = P.boundary_polygon(_bent(amp=1.0))
    fe = P.FEField.from_grid(X.reshape(-1, 2), (x - X).reshape(-1, 2))
    panels = [
        P.Panel("lattice", positions=x, hull=True, unit=0.5),
        P.Panel("field", field=fe, hull=True, outline=outline),
    ]
    with figure_style():
        fig = P.panels_figure(panels, ncols=2)
    segs = _segments(fig, P.DEFECT_GID)
    want = [convexity_defect(P.boundary_polygon(x)), convexity_defect(outline)]
    assert [abs(_length(s) - w) < 1e-12 for s, w in zip(segs, want, strict=True)] == [True, True]
    assert P.defect_label(want[0] / 0.5) in fig.axes[0].get_title()  # printed in units of a
    assert P.defect_label(want[1]) in fig.axes[1].get_title()
    with pytest.raises(P.PlotError, match="hull"):
        P.Panel("nothing", field=fe, hull=True)


def test_four_way_zoom_prints_and_draws_each_engine_defect() -> None:
    v = _bent()[-1, -1]
    loops = {f"b{k}": P.boundary_polygon(_bent(amp=a)) for k, a in enumerate((1.0, 1.3, 1.6, 2.0))}
    vertices = {
        k: P.boundary_polygon(_bent(amp=a))[0] * 0 + _bent(amp=a)[-1, -1]
        for k, a in zip(loops, (1.0, 1.3, 1.6, 2.0), strict=True)
    }
    panels = [
        P.ZoomPanel(k, loops[k], vertices[k], 3.0, color=c)
        for k, c in zip(loops, ["#0072B2", "#D55E00", "#0072B2", "#D55E00"], strict=True)
    ]
    with figure_style():
        fig = P.vertex_overlay_figure(panels, title="four")
    assert len(fig.axes) == 1
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    segs = _segments(fig, P.DEFECT_GID)
    assert len(segs) == 4
    for p, seg in zip(panels, segs, strict=True):
        exact = convexity_defect(p.loop, centre=p.vertex, radius=p.radius)
        assert abs(_length(seg) - exact) < 1e-12
        assert f"{p.title}: {P.defect_label(exact)}" in legend
    assert v[0] > 0


# ---------------------------------------------------------- shared scales and axes


def test_zoom_panels_share_their_span_and_optionally_the_window() -> None:
    small, big = _bent(amp=0.5), _bent(amp=3.0)
    panels = [
        P.ZoomPanel(str(n), P.boundary_polygon(x), x[-1, -1], 3.0)
        for n, x in enumerate([small, small, small, big])
    ]
    with figure_style():
        fig = P.vertex_zoom_figure(panels, ncols=4)
        same = P.vertex_zoom_figure(panels, ncols=4, same_window=True)
    spans = {round(np.diff(ax.get_xlim())[0], 12) for ax in fig.axes} | {
        round(np.diff(ax.get_ylim())[0], 12) for ax in fig.axes
    }
    assert len(spans) == 1  # the 4th panel (another shape) spans what the others do
    limits = {(ax.get_xlim(), ax.get_ylim()) for ax in same.axes}
    assert len(limits) == 1


def test_lattice_and_field_panels_share_one_colour_map_and_scale() -> None:
    x = _bent()
    X = _grid(*x.shape[:2])
    fe = P.FEField.from_grid(X.reshape(-1, 2), 2.0 * (x - X).reshape(-1, 2))
    panels = [
        P.Panel("lattice", positions=x, reference=X, shade=True),
        P.Panel("field", field=fe),
    ]
    with figure_style():
        fig = P.panels_figure(panels, ncols=2, share=True)
    from matplotlib.collections import PathCollection

    mapped = [c for c in fig.axes[0].collections if c.get_array() is not None]
    scat = [c for c in mapped if isinstance(c, PathCollection)]
    cells = [c for c in mapped if not isinstance(c, PathCollection)]
    tri = [c for c in fig.axes[1].collections if c.get_array() is not None]
    assert len(scat) == 1 and len(cells) == 1 and len(tri) == 1
    for c in (scat[0], cells[0]):  # dots and cells: the same colours as the field, not a name
        assert c.get_cmap() == tri[0].get_cmap()
    assert scat[0].get_cmap().name == P.FIELD_CMAP
    top = float(fe.magnitude.max())  # larger than the lattice's |u|: one scale for all
    assert scat[0].get_clim() == cells[0].get_clim() == tri[0].get_clim() == (0.0, top)
    mag = np.linalg.norm((x - X).reshape(-1, 2), axis=1)
    assert np.allclose(scat[0].get_array(), mag)
    assert np.allclose(cells[0].get_array(), mag)  # the lattice's cells carry its own |u|
    assert fig.axes[0].get_xlim() == fig.axes[1].get_xlim()
    assert fig.axes[0].get_ylim() == fig.axes[1].get_ylim()
    with pytest.raises(P.PlotError, match="reference"):
        P.Panel("no reference", positions=x, shade=True)


def test_snapshots_share_their_axes() -> None:
    X = _grid(6, 5)
    traj = np.stack([X, X * 1.3, X + 2.0])
    with figure_style():
        fig = P.snapshots_figure(traj, [0, 10, 20], reference=X)
    used = [ax for ax in fig.axes if ax.get_visible()]
    assert len({ax.get_xlim() for ax in used}) == 1 and len({ax.get_ylim() for ax in used}) == 1
    lo, hi = used[0].get_xlim()
    assert lo < 0 and hi > 5 * 1.3  # every snapshot inside the common frame


# ------------------------------------------------------------------ leaders


def _leader_artists(fig) -> int:
    return sum(c.get_gid() == P.LEADER_GID for ax in fig.axes for c in ax.collections)


def test_leaders_are_marked_in_every_lattice_figure() -> None:
    X = _grid(5, 4)
    traj = np.stack([X, X + 0.1, X + 0.2])
    lead = X[-1, -1][None]
    broken = np.array([[[1, 0], [2, 0]]])
    with figure_style():
        figs = {
            "snapshots": P.snapshots_figure(
                traj, [0, 1, 2], leaders=[lead, lead, None], free_leaders=[None, None, lead]
            ),
            "lattices": P.lattices_figure({"a": X, "b": X + 0.1}, leaders={"a": lead, "b": lead}),
            "broken": P.broken_lattice_figure(X, broken, np.array([3]), leaders=lead),
            "crack snapshots": P.crack_snapshots_figure(
                traj, np.array([0, 1, 2]), broken, np.array([1]), [0, 2], leader_ranks=[19]
            ),
            "overlay": P.overlay_figure(
                X.reshape(-1, 2),
                0.1 * X.reshape(-1, 2),
                {"cauchy": 0.1 * X.reshape(-1, 2)},
                leaders=lead,
            ),
            "zoom": P.vertex_zoom_figure([P.ZoomPanel("z", P.boundary_polygon(X), X[-1, -1])]),
        }
    counts = {name: _leader_artists(fig) for name, fig in figs.items()}
    assert counts == {
        "snapshots": 3,
        "lattices": 2,
        "broken": 1,
        "crack snapshots": 2,
        "overlay": 1,
        "zoom": 1,
    }
    labels = [t.get_text() for t in figs["lattices"].axes[0].get_legend().get_texts()]
    assert labels == ["a", "b", "leader"]


# -------------------------------------------------------------- no overlaps


def _intrusions(fig) -> list[str]:
    """Texts of one axes drawn over the data area of another axes."""
    fig.canvas.draw()
    out = []
    for t in _texts(fig):
        box = t.get_window_extent().expanded(0.98, 0.9)
        for ax in fig.axes:
            if ax.get_visible() and ax is not t.axes and box.overlaps(ax.bbox):
                out.append(t.get_text())
    return out


@pytest.mark.parametrize("styled", [True, False])
@pytest.mark.parametrize("n_models", [1, 2, 3])
def test_compare_overlay_texts_do_not_overlap(n_models: int, styled: bool) -> None:
    x = _bent()
    X = _grid(*x.shape[:2]).reshape(-1, 2) - 1.0  # a frame of fictitious elements around
    u = x.reshape(-1, 2) - X - 1.0
    names = ["cauchy", "second_gradient", "homogenized"][:n_models]
    fields = {n: (1.0 + 0.1 * k) * u for k, n in enumerate(names)}

    def check():
        fig = P.overlay_figure(X, u, fields, title="fig8-sni-with-a-long-name")
        assert _overlaps(fig) == []
        assert _intrusions(fig) == []

    if styled:  # the report draws in the style; the compare verb draws without it
        with figure_style():
            check()
    else:
        check()


def test_overlap_checks_see_overlapping_texts() -> None:
    """The checks themselves, on a figure without a layout engine: they can fail."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.0, 2.0))
    FigureCanvasAgg(fig)
    a, b = fig.subplots(1, 2)
    a.set_title("a very long title that runs over")
    b.set_title("another very long title")
    assert _overlaps(fig)
    b.set_ylabel("y / a", fontsize=30)
    assert "y / a" in _intrusions(fig)


def test_crack_legend_clears_the_axis_labels() -> None:
    x = _bent(nx=26, ny=11, amp=0.5)
    broken = np.array([[[12, 0], [13, 0]], [[12, 1], [13, 1]]])
    with figure_style():
        fig = P.broken_lattice_figure(x, broken, np.array([0, 40]), title="t = 860", leaders=x[-1])
        assert _overlaps(fig) == []
        fig.canvas.draw()
        legend = fig.legends[0].get_window_extent()
        ax = fig.axes[0]
        for label in [ax.xaxis.label, *ax.get_xticklabels()]:
            assert not legend.overlaps(label.get_window_extent())
        assert legend.y1 <= ax.xaxis.label.get_window_extent().y0 + 1e-9
