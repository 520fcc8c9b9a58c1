"""Figures of the fracture rows (paper Fig 13-18): broken bonds, snapshots, DEE with breaks.

Every function takes arrays (a lattice shape, positions, the broken-bond lists of
a run, a :class:`discrete.crack.CrackHistory` or
:class:`discrete.crack_study.PlateauStudy`) and returns a pyplot-free
:class:`matplotlib.figure.Figure`, drawn with the pieces and the style of
the lattice and history modules of :mod:`comparisons.figures`:

* :func:`broken_lattice_figure` -- the deformed lattice with its intact bonds
  (orthogonal and diagonal), the bonds broken by the load in red and the
  defects (notch) in grey (Fig 16/17);
* :func:`crack_snapshots_figure` -- the same at several times (Fig 14-18 a-d);
* :func:`crack_energy_figure` -- DEE history with every break marked, the
  cumulative broken count, and the leaders' stop / opening / split (Fig 13-18);
* :func:`crack_history_figure` -- broken count and crack length against time;
* :func:`plateau_figure` -- plateau duration against ``s_c - s_f`` with the
  power-law and logarithmic fits (Fig 18, the critical study).

matplotlib is imported inside the functions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._data import Series
from ._grid import lattice_bonds, new_figure
from ._histories import energy_figure, mark_events
from ._lattice import draw_lattice
from ._style import COLORS, FIG_SQUARE, FIG_WIDE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "broken_ranks",
    "draw_cracked_lattice",
    "broken_lattice_figure",
    "crack_snapshots_figure",
    "crack_energy_figure",
    "crack_history_figure",
    "plateau_figure",
]

_DEFECT = "#7F7F7F"
#: Length (units of a) of the stubs marking the two faces of a broken bond ...
STUB = 0.6
#: ... at most this fraction of the bond's current length each, so a broken bond
#: always shows a gap in its middle, however little the crack has opened.
FACE_FRACTION = 0.34
#: Gid of the markers of held fictitious elements (the frame a side is held by).
HELD_GID = "held-frame"


def broken_ranks(shape: tuple[int, int], broken: np.ndarray) -> np.ndarray:
    """C-order rank pairs ``(m, 2)`` of index pairs ``(m, 2, 2)``."""
    b = np.asarray(broken, dtype=np.int64).reshape(-1, 2, 2)
    return b[..., 0] * int(shape[1]) + b[..., 1]


def _intact_bonds(shape: tuple[int, int], broken_r: np.ndarray) -> np.ndarray:
    bonds = lattice_bonds(shape, diagonals=True)
    if not len(broken_r):
        return bonds
    n = int(np.prod(shape))
    key = np.minimum(bonds[:, 0], bonds[:, 1]) * n + np.maximum(bonds[:, 0], bonds[:, 1])
    bk = np.minimum(broken_r[:, 0], broken_r[:, 1]) * n + np.maximum(broken_r[:, 0], broken_r[:, 1])
    return bonds[~np.isin(key, bk)]


def _stubs(flat: np.ndarray, pairs: np.ndarray, length: float = STUB) -> np.ndarray:
    """Short segments from each end of a broken bond towards the other end, ``(2m, 2, 2)``.

    An opened crack would otherwise be drawn as long red lines across the gap;
    the stubs mark the two crack faces of every broken bond instead.
    """
    a, b = flat[pairs[:, 0]], flat[pairs[:, 1]]
    d = b - a
    n = np.linalg.norm(d, axis=1, keepdims=True)
    u = np.divide(d, n, out=np.zeros_like(d), where=n > 0)
    ln = np.minimum(length, FACE_FRACTION * n)
    return np.concatenate([np.stack([a, a + ln * u], 1), np.stack([b, b - ln * u], 1)])


def draw_cracked_lattice(
    ax: Axes,
    positions: np.ndarray,
    broken: np.ndarray,
    broken_step: np.ndarray,
    *,
    t: int | None = None,
    leaders: np.ndarray | None = None,
    held: np.ndarray | None = None,
    title: str = "",
) -> None:
    """Draw one deformed lattice: intact bonds, load-broken bonds red, defects grey.

    A broken bond is drawn as two stubs on its two elements, pointing at each
    other with a gap between them (at most :data:`STUB` long, and at most
    :data:`FACE_FRACTION` of the bond each): the two faces of the crack.

    Parameters
    ----------
    positions : (nx, ny, 2) float64
    broken : (m, 2, 2) int
        Index pairs of the broken bonds (defects have ``broken_step == 0``).
    broken_step : (m,) int
    t : int or None
        Draw only the bonds broken by step ``t`` (default: all).
    leaders : (k, 2) float64, optional
        Leader positions (red dots).
    held : (h, 2) float64, optional
        Positions of held fictitious elements (a side held by its frame): open
        red circles, as the paper draws them.
    """
    from matplotlib.collections import LineCollection

    x = np.asarray(positions, dtype=float)
    shape = x.shape[:2]
    flat = x.reshape(-1, 2)
    br = broken_ranks(shape, broken)
    bs = np.asarray(broken_step, dtype=np.int64).reshape(-1)
    if t is not None:
        keep = bs <= t
        br, bs = br[keep], bs[keep]
    draw_lattice(ax, x, bonds=_intact_bonds(shape, br), leaders=leaders, bond_width=0.5)
    defect, load = br[bs == 0], br[bs > 0]
    if len(defect):
        ax.add_collection(LineCollection(_stubs(flat, defect), colors=_DEFECT, linewidths=1.8))
    if len(load):
        ax.add_collection(
            LineCollection(_stubs(flat, load), colors=COLORS["broken"], linewidths=2.2, zorder=3)
        )
    if held is not None and len(held):
        hp = np.asarray(held, dtype=float).reshape(-1, 2)
        ax.scatter(
            hp[:, 0],
            hp[:, 1],
            s=22,
            facecolors="none",
            edgecolors=COLORS["leader"],
            linewidths=1.0,
            zorder=4,
            gid=HELD_GID,
        )
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.04)
    ax.set_xlabel("x / a")
    ax.set_ylabel("y / a")
    if title:
        ax.set_title(title)


def _legend_handles(leaders: bool = False, held: bool = False) -> list:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=COLORS["discrete"], lw=0.6, alpha=0.6, label="intact bond"),
        Line2D([], [], color=COLORS["broken"], lw=1.4, label="broken by the load (faces)"),
        Line2D([], [], color=_DEFECT, lw=1.2, label="defect (t = 0)"),
    ]
    if leaders:
        handles.append(
            Line2D([], [], color=COLORS["leader"], marker="o", ls="", ms=4, label="leader")
        )
    if held:
        handles.append(
            Line2D(
                [],
                [],
                color=COLORS["leader"],
                marker="o",
                mfc="none",
                ls="",
                ms=4.5,
                label="held frame",
            )
        )
    return handles


def _legend_below(fig: Figure, handles: list, ncols: int | None = None) -> None:
    """One figure legend below every axes and its labels (constrained layout makes room)."""
    if handles:
        n = ncols or min(len(handles), 4)
        fig.legend(handles=handles, loc="outside lower center", ncols=n, fontsize=7)


def _n(a: np.ndarray | None) -> bool:
    return a is not None and len(a) > 0


def broken_lattice_figure(
    positions: np.ndarray,
    broken: np.ndarray,
    broken_step: np.ndarray,
    *,
    leaders: np.ndarray | None = None,
    held: np.ndarray | None = None,
    title: str = "",
    size: tuple[float, float] = FIG_SQUARE,
) -> Figure:
    """The deformed lattice with every broken bond drawn (paper Fig 17).

    Parameters
    ----------
    positions : (nx, ny, 2) float64
    broken : (m, 2, 2) int
    broken_step : (m,) int
    leaders : (k, 2) float64, optional
    held : (h, 2) float64, optional
        Held fictitious elements (open red circles).
    """
    fig = new_figure(size)
    ax = fig.subplots()
    draw_cracked_lattice(
        ax, positions, broken, broken_step, leaders=leaders, held=held, title=title
    )
    # below the axes and their labels (constrained layout makes room), never over them
    _legend_below(fig, _legend_handles(_n(leaders), _n(held)), ncols=3)
    return fig


def _nearest_records(steps: np.ndarray, times: Sequence[int]) -> list[int]:
    steps = np.asarray(steps)
    out = []
    for t in times:
        i = int(np.argmin(np.abs(steps - t)))
        if i not in out:
            out.append(i)
    return out


def crack_snapshots_figure(
    trajectory: np.ndarray,
    trajectory_steps: np.ndarray,
    broken: np.ndarray,
    broken_step: np.ndarray,
    times: Sequence[int],
    *,
    leader_ranks: Sequence[int] = (),
    held: np.ndarray | None = None,
    ncols: int | None = None,
    suptitle: str | None = None,
) -> Figure:
    """The cracked lattice at the recorded steps nearest to ``times`` (Fig 14-18 a-d).

    Parameters
    ----------
    trajectory : (n_rec, nx, ny, 2) float64
    trajectory_steps : (n_rec,) int
    broken : (m, 2, 2) int
    broken_step : (m,) int
    times : sequence of int
        Wanted times; each snapshot shows the bonds broken by its own step.
    leader_ranks : sequence of int
        C-order ranks of true leaders (drawn red at their current position).
    held : (h, 2) float64, optional
        Held fictitious elements (open red circles; they do not move).
    """
    traj = np.asarray(trajectory, dtype=float)
    idx = _nearest_records(trajectory_steps, times)
    n = len(idx)
    ncols = ncols or min(n, 2 if n == 4 else 3)
    nrows = int(np.ceil(n / ncols))
    fig = new_figure((min(2.9 * ncols + 0.6, 8.2), min(2.9 * nrows + 0.8, 10.5)))
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    ranks = np.asarray(list(leader_ranks), dtype=np.int64)
    for ax, i in zip(axes, idx, strict=False):
        x = traj[i]
        t = int(np.asarray(trajectory_steps)[i])
        lead = x.reshape(-1, 2)[ranks] if ranks.size else None
        draw_cracked_lattice(
            ax, x, broken, broken_step, t=t, leaders=lead, held=held, title=f"t = {t}"
        )
    for ax in axes[n:]:
        ax.set_visible(False)
    _legend_below(fig, _legend_handles(bool(ranks.size), _n(held)), ncols=3)
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def crack_energy_figure(
    energy: np.ndarray,
    broken_step: np.ndarray,
    *,
    markers: Mapping[str, float] | None = None,
    label: str = "DEE",
    log: bool = False,
    title: str | None = None,
) -> Figure:
    """DEE history with every bond break marked and the cumulative broken count.

    Parameters
    ----------
    energy : (t + 1,) float64
        DEE of ``C^0 .. C^t``.
    broken_step : (m,) int
        Break steps (defects, step 0, are not events).
    markers : mapping label -> step
        Vertical lines, e.g. ``{"stop": 360, "split": 842}``.
    """
    e = np.asarray(energy, dtype=float)
    ev = np.asarray(broken_step, dtype=float)
    series = Series(
        label=label,
        t=np.arange(e.size, dtype=float),
        energy=e,
        events=ev[ev > 0],
        markers=dict(markers or {}),
    )
    fig = energy_figure([series], log=log, normalise=False, title=title, size=FIG_WIDE)
    # the history's own legend sits in the axes, over the curves or the twin axis'
    # ticks: one legend below the axes instead, with the cumulative count named
    ax = fig.axes[0]
    handles, _ = ax.get_legend_handles_labels()
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    for tw in fig.axes[1:]:
        for line in tw.get_lines():
            line.set_label("broken bonds (cumulative, right axis)")
            handles.append(line)
    _legend_below(fig, handles)
    return fig


def crack_history_figure(history: Any, *, markers: Mapping[str, float] | None = None) -> Figure:
    """Broken-bond count and crack length against time (a CrackHistory)."""
    fig = new_figure(FIG_WIDE)
    ax = fig.subplots()
    t = np.asarray(history.steps)
    ax.step(t, history.broken_count, where="post", color=COLORS["broken"], label="broken bonds")
    ax.set_xlabel("time step t")
    ax.set_ylabel("broken bonds")
    tw = ax.twinx()
    tw.spines["right"].set_visible(True)
    tw.plot(t, history.length, color=COLORS["discrete"], label=f"crack length from {history.side}")
    tw.set_ylabel("crack length / a")
    mark_events(ax, markers or {})
    h1, _ = ax.get_legend_handles_labels()
    h2, _ = tw.get_legend_handles_labels()
    _legend_below(fig, h1 + h2)
    return fig


def plateau_figure(study: Any, *, title: str | None = None) -> Figure:
    """Plateau duration against ``s_c - s_f`` with both fitted laws (a PlateauStudy)."""
    fig = new_figure(FIG_SQUARE)
    ax = fig.subplots()
    d = np.asarray(study.delta, dtype=float)
    p = np.asarray(study.duration, dtype=float)
    ok = np.isfinite(p)
    ax.plot(d[ok], p[ok], "o", color=COLORS["discrete"], label="plateau t_open - t_stop")
    wait = np.asarray(study.split_step, dtype=float) - study.t_stop
    okw = np.isfinite(wait)
    if okw.any():
        ax.plot(d[okw], wait[okw], "s", mfc="none", color=COLORS["fni"], label="t_split - t_stop")
    if study.fit is not None:
        dd = np.logspace(np.log10(d[ok].min()), np.log10(d[ok].max()), 100)
        c, b = study.fit.logarithmic
        A, g = study.fit.power
        ax.plot(
            dd,
            study.fit.predict(dd, "logarithmic"),
            "-",
            color=COLORS["fit"],
            label=f"{c:.3g} + {b:.3g} ln(1/δ)  (rms {study.fit.rms_logarithmic:.2g})",
        )
        ax.plot(
            dd,
            study.fit.predict(dd, "power"),
            "--",
            color=COLORS["hull"],
            label=f"{A:.3g} δ^-{g:.3g}  (rms {study.fit.rms_power:.2g})",
        )
    ax.set_xscale("log")
    ax.set_xlabel("δ = s_c - s_f")
    ax.set_ylabel("steps after the leaders stop")
    handles, _ = ax.get_legend_handles_labels()
    _legend_below(fig, handles, ncols=2)
    if title:
        ax.set_title(title)
    return fig
