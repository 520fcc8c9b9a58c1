"""Energy histories: the DEE against time, its stretched-exponential fit, bond breaks.

:func:`energy_figure` draws Fig 6, 9-12 and (through the fracture figures)
13-18; :func:`stretched_exponential` is the fitted curve ``exp(a t^b)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._data import Series
from ._grid import PlotError, new_figure
from ._style import COLORS, FIG_SQUARE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["energy_figure", "mark_events", "stretched_exponential"]


def mark_events(ax: Any, markers: Mapping[str, float]) -> None:
    """A dotted vertical line and a small label at each named time step (stop, split, ...)."""
    for name, step in markers.items():
        ax.axvline(step, color=COLORS["reference"], lw=0.8, ls=":")
        ax.annotate(
            name,
            (step, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, -10),
            textcoords="offset points",
            fontsize=7.5,
            color="#555555",
        )


def stretched_exponential(t: np.ndarray, a: float, b: float) -> np.ndarray:
    """``exp(a t^b)``, the paper's fit of ``E(t)/E(0)`` (Fig 11)."""
    t = np.asarray(t, dtype=float)
    return np.exp(a * np.power(np.maximum(t, 0.0), b))


def energy_figure(
    series: Sequence[Series],
    *,
    log: bool = True,
    normalise: bool = True,
    title: str | None = None,
    size: tuple[float, float] = FIG_SQUARE,
    xlog: bool = False,
) -> Figure:
    """DEE histories, optionally with the stretched-exponential fit and break events.

    Parameters
    ----------
    series : sequence of Series
    log : bool
        Logarithmic energy axis (non-positive values are left out of the curve).
    normalise : bool
        Plot ``E(t) / E(0)`` (``E(0) = 0`` falls back to the maximum).
    xlog : bool
        Logarithmic time axis (``t = 0`` left out).
    """
    if not series:
        raise PlotError("energy_figure needs at least one series")
    fig = new_figure(size)
    ax = fig.subplots()
    palette = ["#000000", "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00"]
    twin = None
    for n, s in enumerate(series):
        t = np.asarray(s.t, dtype=float)
        e = np.asarray(s.energy, dtype=float)
        if t.shape != e.shape:
            raise PlotError(f"series {s.label!r}: t {t.shape} and energy {e.shape} differ")
        color = s.color or palette[n % len(palette)]
        ref = 1.0
        if normalise:
            ref = e[0] if e.size and e[0] > 0 else (e.max() if e.size and e.max() > 0 else 1.0)
        y = e / ref
        keep = np.ones_like(y, dtype=bool)
        if log:
            keep &= y > 0
        if xlog:
            keep &= t > 0
        ax.plot(t[keep], y[keep], color=color, label=s.label)
        if s.fit is not None:
            a, b = s.fit
            tt = t[t > 0] if xlog else t
            if s.fit_range is not None:
                tt = tt[(tt >= s.fit_range[0]) & (tt <= s.fit_range[1])]
            yf = stretched_exponential(tt, a, b) * (e[0] / ref if normalise else e[0])
            ax.plot(
                tt,
                yf,
                "--",
                color=color if len(series) > 1 else COLORS["fit"],
                lw=1.6,
                alpha=0.75,
                label=f"fit exp({a:.3g} t$^{{{b:.3g}}}$)",
            )
        if s.events is not None and len(s.events):
            ev = np.sort(np.asarray(s.events, dtype=float))
            ev = ev[ev > 0]
            if len(ev):
                yi = np.interp(ev, t, y)
                ax.plot(ev, yi, "|", color=COLORS["event"], ms=9, mew=1.2, label="bond breaks")
                if twin is None:
                    twin = ax.twinx()
                    twin.spines["right"].set_visible(True)
                    twin.set_ylabel("broken bonds (cumulative)")
                cum = np.arange(1, len(ev) + 1)
                twin.step(
                    np.concatenate([ev, [t.max()]]),
                    np.concatenate([cum, [cum[-1]]]),
                    where="post",
                    color=COLORS["event"],
                    lw=0.8,
                    alpha=0.6,
                )
        mark_events(ax, s.markers)
    if log:
        ax.set_yscale("log")
    if xlog:
        ax.set_xscale("log")
    ax.set_xlabel("time step t")
    ax.set_ylabel("E$^D$(t) / E$^D$(0)" if normalise else "DEE E$^D$")
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return fig
