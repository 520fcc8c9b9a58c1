"""The picture of a run outcome: its deformed lattice, for notebooks and quick looks.

:func:`run_figure` draws the final positions with the intact first-neighbour
bonds, the broken bonds in red and the true leaders as red dots; a chain is
drawn along a line. It uses the toolkit's style and colours
(:mod:`comparisons.figures._style`) but draws with matplotlib directly, so the
engine does not depend on the figure wing (which depends on the engine).
matplotlib is imported inside the functions only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["run_figure", "run_png"]


def _first_neighbour_pairs(shape: tuple[int, ...]) -> np.ndarray:
    """Index pairs ``(m, 2, d)`` of the orthogonal first-neighbour pairs of a grid."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), -1)
    idx = idx.reshape(-1, len(shape))
    pairs = []
    for axis in range(len(shape)):
        step = np.eye(len(shape), dtype=np.int64)[axis]
        k = idx[idx[:, axis] < shape[axis] - 1]
        pairs.append(np.stack([k, k + step], axis=1))
    return np.concatenate(pairs) if pairs else np.zeros((0, 2, len(shape)), dtype=np.int64)


def _as_plane(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    return p if p.shape[-1] == 2 else np.concatenate([p, np.zeros_like(p)], axis=-1)


def run_figure(outcome: Any) -> Any:
    """A :class:`matplotlib.figure.Figure` of a :class:`~comparisons.engine.RunOutcome`."""
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    from ..figures._style import COLORS, FIG_SQUARE

    lat = outcome.scene.model.lattice
    shape = tuple(lat.shape)
    x = np.asarray(outcome.positions, dtype=float)
    broken = {tuple(map(tuple, b)) for b in np.asarray(outcome.broken).tolist()}
    broken |= {(q, k) for k, q in broken}
    pairs = [
        p for p in _first_neighbour_pairs(shape).tolist() if tuple(map(tuple, p)) not in broken
    ]

    def segments(index_pairs) -> np.ndarray:
        return _as_plane(np.array([[x[tuple(k)], x[tuple(q)]] for k, q in index_pairs]))

    chain = lat.dim == 1
    fig = Figure(figsize=(FIG_SQUARE[0], 1.8) if chain else FIG_SQUARE, layout="constrained")
    ax = fig.subplots()
    if pairs:
        ax.add_collection(LineCollection(segments(pairs), colors=COLORS["discrete"], lw=0.6))
    if len(outcome.broken):
        ax.add_collection(
            LineCollection(
                segments(outcome.broken.tolist()), colors=COLORS["broken"], lw=1.0, linestyles=":"
            )  # fmt: skip
        )
    flat = _as_plane(x.reshape(-1, lat.dim))
    ax.scatter(*flat.T, s=float(np.clip(900.0 / len(flat), 2.0, 14.0)), c=COLORS["discrete"], lw=0)
    lead = outcome.leader_positions()
    if len(lead):
        ax.scatter(*_as_plane(lead).T, s=30, c=COLORS["leader"], lw=0, zorder=3)
    ax.autoscale_view()
    if chain:
        ax.set(xlabel="x / a", yticks=[])
        ax.spines["left"].set_visible(False)
    else:
        ax.set_aspect("equal")
        ax.set(xlabel="x / a", ylabel="y / a")
    split = ", split" if outcome.split else ""
    ax.set_title(
        f"{outcome.scene.name}: {outcome.method}, t = {outcome.t}, "
        f"{len(outcome.broken)} broken{split}",
        fontsize=9,
    )
    return fig


def run_png(outcome: Any) -> bytes:
    """:func:`run_figure` as a palette PNG, drawn in the toolkit's style."""
    from ..figures._gallery import png_bytes
    from ..figures._style import figure_style

    with figure_style():
        return png_bytes(run_figure(outcome))
