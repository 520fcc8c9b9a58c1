"""Figure functions on constructed arrays: grid helpers exact, figures well formed."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest

from comparisons import figures as P
from comparisons.figures._style import figure_style


def _grid(nx: int, ny: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([i, j], -1).astype(float)


def _bent(nx: int = 6, ny: int = 5) -> np.ndarray:
    """A grid whose top-right vertex is pulled out along the diagonal."""
    X = _grid(nx, ny)
    r = np.linalg.norm(X - X[-1, -1], axis=-1)
    return X + 1.5 * np.exp(-r / 1.5)[..., None] * np.array([1.0, 1.0]) / np.sqrt(2)


def _pdf_bytes(fig) -> bytes:
    buf = io.BytesIO()
    with figure_style():
        fig.savefig(buf, format="pdf")
    return buf.getvalue()


def _labels(fig) -> list[str]:
    return [ax.get_xlabel() for ax in fig.axes if ax.get_visible()]


# ----------------------------------------------------------------- geometry


def test_grid_triangles_tile_the_rectangle() -> None:
    nx, ny = 4, 3
    X = _grid(nx, ny).reshape(-1, 2)
    t = P.grid_triangles((nx, ny))
    assert t.shape == (2 * (nx - 1) * (ny - 1), 3)
    a, b, c = X[t[:, 0]], X[t[:, 1]], X[t[:, 2]]
    area = 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    )
    assert np.all(area > 0)  # counter-clockwise, none degenerate
    assert area.sum() == pytest.approx((nx - 1) * (ny - 1))


def test_lattice_bonds_counts_and_intact_table() -> None:
    from discrete import Lattice

    nx, ny = 5, 4
    orth = P.lattice_bonds((nx, ny))
    assert len(orth) == nx * (ny - 1) + ny * (nx - 1)
    diag = P.lattice_bonds((nx, ny), diagonals=True)
    assert len(diag) == len(orth) + 2 * (nx - 1) * (ny - 1)
    X = _grid(nx, ny).reshape(-1, 2)
    length = np.linalg.norm(X[orth[:, 0]] - X[orth[:, 1]], axis=1)
    assert np.allclose(length, 1.0)
    lat = Lattice((nx, ny), order=1)
    intact = np.ones((lat.n_true, lat.n_slots), dtype=bool)
    k, q = 2 * ny + 1, 3 * ny + 1  # bond (2, 1)-(3, 1)
    s = int(np.flatnonzero((lat.offsets == [1, 0]).all(1))[0])
    intact[k, s] = intact[q, lat.opposite(s)] = False
    kept = P.lattice_bonds((nx, ny), intact=intact, offsets=lat.offsets)
    assert len(kept) == len(orth) - 1
    assert not any((a, b) == (k, q) for a, b in kept.tolist())
    with pytest.raises(P.PlotError, match="offsets"):
        P.lattice_bonds((nx, ny), intact=intact)


def test_boundary_polygon_is_the_engine_loop() -> None:
    from comparisons.engine import boundary_loop

    x = _bent()
    poly = P.boundary_polygon(x)
    assert np.array_equal(poly, x.reshape(-1, 2)[boundary_loop(x.shape[:2])])
    assert not hasattr(P, "grid_boundary_loop") and not hasattr(P, "hull_defect")


def test_fefield_validation_and_grid_constructor() -> None:
    X = _grid(3, 3).reshape(-1, 2)
    fe = P.FEField.from_grid(X, 0.1 * X)
    assert fe.triangles.shape == (8, 3)
    assert np.allclose(fe.magnitude, 0.1 * np.linalg.norm(X, axis=1))
    with pytest.raises(P.PlotError, match="u must"):
        P.FEField(X, fe.triangles, np.zeros((2, 2)))
    with pytest.raises(P.PlotError, match="do not exist"):
        P.FEField(X, fe.triangles + 100, 0 * X)
    with pytest.raises(P.PlotError, match="full"):
        P.grid_shape(X[:-1])


# ------------------------------------------------------------------ figures


def test_panels_overlay_has_field_colorbar_and_labels() -> None:
    x = _bent()
    X = _grid(*x.shape[:2]).reshape(-1, 2)
    u = x.reshape(-1, 2) - X
    with figure_style():
        fig = P.overlay_figure(
            X, u, {"cauchy": 1.1 * u, "second_gradient": P.FEField.from_grid(X, u)}
        )
        pdf = _pdf_bytes(fig)
    titles = [ax.get_title() for ax in fig.axes]
    assert "Cauchy" in titles and "second gradient" in titles
    assert "discrete lattice" in fig.get_suptitle()
    assert any(ax.get_ylabel() == "|u| / a" for ax in fig.axes)  # the shared colour bar
    assert _labels(fig)[:2] == ["x / a", "x / a"]
    assert pdf.startswith(b"%PDF") and pdf.rstrip().endswith(b"%%EOF")


def test_panels_field_colour_scale_is_shared() -> None:
    X = _grid(4, 4).reshape(-1, 2)
    small, big = P.FEField.from_grid(X, 0.1 * X), P.FEField.from_grid(X, 0.5 * X)
    with figure_style():
        fig = P.panels_figure([P.Panel("a", field=small), P.Panel("b", field=big)])
    limits = {
        tuple(np.round(c.get_clim(), 12))
        for ax in fig.axes
        for c in ax.collections
        if hasattr(c, "get_clim")
        and c.get_array() is not None
        and len(fig.axes)
        and c.__class__.__name__ == "TriMesh"
    }
    assert limits == {(0.0, round(float(big.magnitude.max()), 12))}


def test_vertex_zoom_frames_the_vertex() -> None:
    x = _bent()
    loop = P.boundary_polygon(x)
    v = x[-1, -1]
    with figure_style():
        fig = P.vertex_zoom_figure(
            [P.ZoomPanel("FNI", loop, v, 2.0), P.ZoomPanel("SNI", loop, v, 1.0)]
        )
    for ax in fig.axes[:2]:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert x0 < v[0] < x1 and y0 < v[1] < y1
        assert x1 - x0 == pytest.approx(y1 - y0)


def test_energy_figure_fit_curve_and_events() -> None:
    t = np.arange(0, 200, dtype=float)
    E = 5.0 * P.stretched_exponential(t, -0.59, 0.52)
    s = P.Series(
        "run", t, E, fit=(-0.59, 0.52), events=np.array([0, 20, 20, 50]), markers={"release": 150}
    )
    with figure_style():
        fig = P.energy_figure([s])
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    data, fit = ax.lines[0], ax.lines[1]
    assert np.allclose(data.get_ydata(), E / E[0])
    assert np.allclose(fit.get_ydata(), data.get_ydata())  # exact synthetic data
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel().startswith("broken bonds")
    assert max(fig.axes[1].lines[0].get_ydata()) == 3  # defects at t = 0 are not events
    with pytest.raises(P.PlotError, match="differ"):
        P.energy_figure([P.Series("bad", t, E[:-1])])


def test_snapshots_show_only_bonds_broken_by_their_time() -> None:
    X = _grid(4, 3)
    traj = np.stack([X, X + 0.1, X + 0.2])
    broken = np.array([[[1, 0], [2, 0]], [[1, 1], [2, 1]]])
    with figure_style():
        fig = P.snapshots_figure(traj, [0, 10, 20], broken=broken, broken_step=np.array([0, 15]))
    from matplotlib.collections import LineCollection

    red = []
    for ax in fig.axes[:3]:
        segs = [
            c
            for c in ax.collections
            if isinstance(c, LineCollection) and c.get_linestyle()[0][1] is not None
        ]
        red.append(sum(len(c.get_segments()) for c in segs))
    assert red == [1, 1, 2]
    assert [ax.get_title() for ax in fig.axes[:3]] == ["t = 0", "t = 10", "t = 20"]


def test_lattices_figure_legend() -> None:
    X = _grid(3, 3)
    with figure_style():
        fig = P.lattices_figure({"fast": X + 0.1, "slow": X - 0.1}, reference=X)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["fast", "slow"]


def test_importing_figures_does_not_import_matplotlib() -> None:
    code = (
        "import sys, comparisons.figures, comparisons.figures._style; "
        "print('matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_coarsened_field_interpolates_a_linear_field_exactly() -> None:
    nodes = _grid(61, 41).reshape(-1, 2) * 0.2 - 0.5  # 4800 triangles on [-0.5, 11.5] x [-0.5, 7.5]
    u = np.stack([0.1 * nodes[:, 0] - 0.05 * nodes[:, 1], 0.02 * nodes[:, 1] + 0.3], axis=1)
    fe = P.FEField.from_grid(nodes, u, label="cauchy")
    assert fe.coarsened(10_000) is fe
    small = fe.coarsened(600)
    assert len(small.triangles) <= 700 and small.label == "cauchy"
    assert np.allclose(small.nodes.min(0), [-0.5, -0.5]) and np.allclose(
        small.nodes.max(0), [11.5, 7.5]
    )
    x, y = small.nodes.T
    assert np.allclose(small.u, np.stack([0.1 * x - 0.05 * y, 0.02 * y + 0.3], axis=1), atol=1e-12)
