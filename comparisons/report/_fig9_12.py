"""Report section of paper Fig 9-12: spontaneous evolution from a prestressed start.

The DEE of three prestressed starts relaxes; the stretched exponential
``exp(a t^b)`` is fitted to the two decays by :func:`decay_fit`, the same fit on
the same window (:data:`comparisons.engine.DEE_FIT_FLOOR`) as ``compare`` and
``check`` use. The fit constants are shown with their sensitivity to the
window and to the spectrum of the random start, and the severe start shows a
non-monotone DEE. The verdict is :func:`comparisons.report._rules.decay_rule`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..engine import DEE_FIT_FLOOR, StretchedExponentialFit, fit_stretched_exponential
from ..figures import Series, energy_figure, snapshots_figure
from ._context import Figure, Recipe, ReportContext, Section, Table, fmt, register_section
from ._rules import GOOD_FIT, RELAXED, RISE, decay_rule

__all__ = ["fig9_12", "decay_fit", "PAPER_FIT", "WINDOWS", "SPECTRA", "SIZES"]

#: Paper values of the fit (Fig 11 caption: exp(-0.5912 x^0.5155)).
PAPER_FIT = (-0.5912, 0.5155)
#: Floors of E/E0 of the sensitivity study (the fit itself uses DEE_FIT_FLOOR only).
WINDOWS = (1e-3, 1e-4, DEE_FIT_FLOOR, 1e-8, 1e-12)
#: Spectral exponents of the smoother starts compared with fig9's white one.
SPECTRA = (0.0, 1.0, 2.0)
#: Lattice sizes of the size study and the steps each runs (enough to pass the window's floor).
SIZES = ((13, 400), (25, 1500), (49, 4000))


def decay_fit(energy: np.ndarray, floor: float = DEE_FIT_FLOOR) -> StretchedExponentialFit:
    """The fit of a DEE history recorded every step: ``t`` is the step index."""
    e = np.asarray(energy, dtype=float)
    return fit_stretched_exponential(np.arange(e.size, dtype=float), e, floor=floor)


def _short(v: float) -> str:
    """``1e-9`` rather than ``1e-09``."""
    return f"{v:.0e}".replace("e-0", "e-")


def _increase(E: np.ndarray) -> tuple[float, int]:
    """Largest rise ``E(t+1) - E(t)`` relative to ``E(0)`` and the step it happens."""
    d = np.diff(E)
    k = int(np.argmax(d))
    return float(d[k] / E[0]), k + 1


def _variant(scene: Any, **initial: Any) -> Any:
    """The scene's model with a different start (same lattice, pseudo-leader, steps)."""
    start = dataclasses.replace(scene.model.initial, **initial)
    return dataclasses.replace(scene.model, initial=start)


def _decades(e1: np.ndarray, e2: np.ndarray) -> float:
    """Largest gap in decades between two normalised histories, on the fit window of both."""
    m = min(len(e1), len(e2))
    y1, y2 = e1[:m] / e1[0], e2[:m] / e2[0]
    both = (y1 > DEE_FIT_FLOOR) & (y2 > DEE_FIT_FLOOR)
    return float(np.max(np.abs(np.log10(y1[both]) - np.log10(y2[both]))))


def _tail_gap(e: np.ndarray) -> float:
    """Relative gap between the decay rate per step at the window's floor and in the tail.

    The tail rate is the median of ``-d log E / dt`` while ``E/E0`` runs from 1e-8 to
    1e-12 (one slowest mode left, still far above round-off); 0 means the decay is
    already geometric where the window ends.
    """
    y = e / e[0]
    rate = -np.diff(np.log(np.maximum(y, np.finfo(float).tiny)))
    tail = rate[(y[:-1] < 1e-8) & (y[:-1] > 1e-12)]
    k = int(np.argmax(y < DEE_FIT_FLOOR))
    if tail.size == 0 or k == 0:
        return float("nan")
    return float(abs(rate[min(k, rate.size - 1)] / np.median(tail) - 1.0))


def _starts(ctx: ReportContext, s9: Any, s10: Any) -> dict[str, np.ndarray]:
    """DEE histories of fig9, fig10 and of spectral starts on fig9's lattice."""
    out = {
        "fig9: uniform, seed 0": ctx.run(s9, record=("energy",)).energy,
        "fig10: uniform, seed 1": ctx.run(s10, record=("energy",)).energy,
    }
    for s in SPECTRA:
        model = _variant(s9, kind="spectral", exponent=s)
        out[f"spectral s = {s:g}, seed 0"] = ctx.run(s9, model=model, record=("energy",)).energy
    return out


def _sizes(ctx: ReportContext, s9: Any) -> list[list[Any]]:
    """fig9's white start and the smoothest spectral start on larger square lattices."""
    rows = []
    for n, steps in SIZES:
        lattice = dataclasses.replace(s9.model.lattice, shape=(n, n))
        for label, start in (
            ("uniform, seed 0", {}),
            (
                f"spectral s = {SPECTRA[-1]:g}, seed 0",
                {"kind": "spectral", "exponent": SPECTRA[-1]},
            ),
        ):
            model = dataclasses.replace(
                _variant(s9, **start), lattice=lattice, pseudo_leaders=((n // 2, n // 2),)
            )
            e = ctx.run(s9, model=model, steps=steps, record=("energy",)).energy
            f = decay_fit(e)
            y = e / e[0]
            t3 = int(np.argmax(y < 1e-3)) if np.any(y < 1e-3) else None
            rows.append([f"{n}x{n}", label, steps, t3, f.a, f.b, f.residual, f.n_points])
    return rows


def _bracket(size_rows: list[list[Any]]) -> str:
    """Whether the paper's (a, b) lie between two neighbouring sizes of the smooth start."""
    smooth = [r for r in size_rows if r[1].startswith("spectral")]
    white_b = max(r[5] for r in size_rows if r[1].startswith("uniform"))
    paper = ((4, PAPER_FIT[0]), (5, PAPER_FIT[1]))
    for lo, hi in zip(smooth, smooth[1:], strict=False):
        if all(min(lo[k], hi[k]) <= p <= max(lo[k], hi[k]) for k, p in paper):
            return (
                f"; the paper's a and b both lie between our {lo[0]} and {hi[0]} values for "
                "that smooth start, so its numbers are consistent with a lattice of that order "
                "and a smooth start (the paper states neither), while the uniform start stays "
                f"at b <= {fmt(white_b)} at every size tried"
            )
    return (
        "; the paper's a and b do not both lie between two neighbouring sizes tried, and the "
        f"uniform start stays at b <= {fmt(white_b)}"
    )


def _sensitivity(starts: dict[str, np.ndarray]) -> tuple[list[list[Any]], dict[str, Any]]:
    """Rows of (a, b) per start and window, and the ranges of b."""
    rows, b_window, b_start, a_all, b_all = [], [], [], [], []
    for n, (label, e) in enumerate(starts.items()):
        fits = [decay_fit(e, w) for w in WINDOWS]
        used = fits[WINDOWS.index(DEE_FIT_FLOOR)]
        rows.append(
            [label, e[0]]
            + [f"{fmt(f.a)} / {fmt(f.b)}" for f in fits]
            + [used.residual, used.n_points]
        )
        a_all += [f.a for f in fits]
        b_all += [f.b for f in fits]
        b_start.append(used.b)
        if n == 0:
            b_window = [f.b for f in fits]
    ranges = {
        "b_window": (min(b_window), max(b_window)),
        "b_start": (min(b_start), max(b_start)),
        "a_all": (min(a_all), max(a_all)),
        "b_all": (min(b_all), max(b_all)),
    }
    return rows, ranges


def _paper_comparison(a9: float, b9: float, rng: dict[str, Any], t3: int) -> str:
    pa, pb = PAPER_FIT
    t_paper = (math.log(1e-3) / pa) ** (1.0 / pb)
    lo, hi = rng["b_all"]
    inside = "inside" if lo <= pb <= hi else "outside"
    return (
        f"Beside the paper: its Fig 11 fit is a = {pa}, b = {pb}; ours on fig9 is "
        f"a = {fmt(a9)}, b = {fmt(b9)}. The constants are not a property of the model "
        f"alone: on fig9, b runs from {fmt(rng['b_window'][0])} to {fmt(rng['b_window'][1])} "
        f"as the window's floor moves from 1e-3 to 1e-12, and from {fmt(rng['b_start'][0])} "
        f"to {fmt(rng['b_start'][1])} over the five starts on the fixed window; the paper's "
        f"b lies {inside} the whole range found ({fmt(lo)} to {fmt(hi)}; a from "
        f"{fmt(rng['a_all'][0])} to {fmt(rng['a_all'][1])}). What differs: the paper states "
        "neither its lattice size, nor the distribution of its random start, nor its fit "
        f"window. Ours is 13x13 with a uniform (white) start, whose short waves the centroid "
        f"step damps at once: E/E0 = 1e-3 after {t3} steps, where the paper's curve needs "
        f"about {t_paper:.0f}; smoother (spectral) starts decay more slowly and come closer "
        "to the paper's constants."
    )


@register_section(90, "Fig 9-12: spontaneous evolution, DEE decay and its fit")
def fig9_12(ctx: ReportContext) -> Section:
    names = ["fig9-spontaneous", "fig10-spontaneous-stressed", "fig12-spontaneous-severe"]
    scenes = [ctx.scene(n) for n in names]
    rows, series, fits = [], [], {}
    recs = {}
    for scene in scenes:
        rec = ctx.run(scene, record=("energy", "trajectory"), every=max(1, scene.run.every))
        recs[scene.name] = rec
        E = rec.energy
        t = np.arange(len(E), dtype=float)
        fit = decay_fit(E)
        fits[scene.name] = fit
        rise, at = _increase(E)
        rows.append(
            [
                scene.name,
                E[0],
                E[-1] / E[0],
                rec.t,
                fit.a,
                fit.b,
                fit.residual,
                fit.n_points,
                max(rise, 0.0),
                at if rise > 0 else None,
            ]
        )
        series.append(Series(scene.name, t, E, fit=(fit.a, fit.b), fit_range=(0.0, fit.t_end)))
    r9 = recs["fig9-spontaneous"]
    steps = r9.trajectory_steps
    pick = [int(np.argmin(np.abs(steps - s))) for s in (0, 5, 20, steps[-1])]
    pseudo = [tuple(k) for k in scenes[0].model.pseudo_leaders]
    free = [np.array([r9.trajectory[k][p] for p in pseudo]).reshape(-1, 2) for k in pick]
    snaps = Recipe(snapshots_figure, r9.trajectory[pick], steps[pick], ncols=4, free_leaders=free)
    t9 = np.arange(len(r9.energy), dtype=float)
    paper = Series(
        f"paper Fig 11: exp({PAPER_FIT[0]} t$^{{{PAPER_FIT[1]}}}$)",
        t9,
        np.exp(PAPER_FIT[0] * t9 ** PAPER_FIT[1]),
        color="#999999",
    )
    efig = Recipe(
        energy_figure,
        [*series[:2], paper],
        title="Fig 9-11: DEE decay, stretched-exponential fits",
        xlog=True,
    )
    sev = recs["fig12-spontaneous-severe"]
    E12 = sev.energy
    efig12 = Recipe(
        energy_figure,
        [Series("fig12-spontaneous-severe", np.arange(len(E12), dtype=float), E12)],
        title="Fig 12: severe prestress, non-monotone DEE",
        xlog=True,
    )
    starts = _starts(ctx, scenes[0], scenes[1])
    sens_rows, rng = _sensitivity(starts)
    spec = []
    for label, e in starts.items():
        if label.startswith("spectral"):
            f = decay_fit(e)
            te = np.arange(len(e), dtype=float)
            spec.append(Series(label, te, e, fit=(f.a, f.b), fit_range=(0.0, f.t_end)))
    sfig = Recipe(
        energy_figure, spec, title="DEE decay from starts of different spectra", xlog=True
    )
    amp = scenes[1].model.initial.amplitude
    rescaled = ctx.run(scenes[0], model=_variant(scenes[0], amplitude=amp), record=("energy",))
    decades = _decades(r9.energy, rescaled.energy)
    gap = max(_tail_gap(e) for e in starts.values())
    size_rows = _sizes(ctx, scenes[0])
    smooth = [r for r in size_rows if r[1].startswith("spectral") and r[0] != "13x13"]
    white = [r for r in size_rows if r[1].startswith("uniform") and r[0] != "13x13"]
    rise12, at12 = _increase(E12)
    rule = decay_rule([r[2] for r in rows], [fits[n].residual for n in names[:2]], rise12)
    decays = rule["decays"]
    a9, b9 = fits["fig9-spontaneous"].a, fits["fig9-spontaneous"].b
    y9 = r9.energy / r9.energy[0]
    t3 = int(np.argmax(y9 < 1e-3))
    text = (
        f"Rule: every DEE falls below {RELAXED:g} E(0); the stretched exponential fits the "
        f"fig9 and fig10 decays with an rms misfit of log(E/E0) below {GOOD_FIT:g} (within a "
        f"factor {math.exp(GOOD_FIT):.2g}); the severe start (fig12) shows a rise of the DEE "
        f"(> {_short(RISE)} E(0)). Fit window, the same for this report, compare and check: "
        f"from E/E0 = 1 down to {_short(DEE_FIT_FLOOR)}; below it the decay of every 13x13 "
        "start measured here is geometric (one slowest mode left: at the floor the rate per "
        f"step is already within {fmt(100 * gap, 2)} % of its tail value), which exp(a t^b) "
        "cannot describe, and the round-off end (about 1e-15) is nine decades lower. "
        f"Measured: decay {'yes' if decays else 'no'}; fig9 fit a = {fmt(a9)}, "
        f"b = {fmt(b9)}, residuals {fmt(fits[names[0]].residual)} (fig9), "
        f"{fmt(fits[names[1]].residual)} (fig10); fig12 largest rise {fmt(rise12)} E(0) at "
        f"step {at12}. "
        + _paper_comparison(a9, b9, rng, t3)
        + " Lattice size: on "
        + " and ".join(r[0] for r in white)
        + " the uniform start gives b = "
        + " and ".join(fmt(r[5]) for r in white)
        + f", the spectral s = {SPECTRA[-1]:g} start a = "
        + " and ".join(fmt(r[4]) for r in smooth)
        + ", b = "
        + " and ".join(fmt(r[5]) for r in smooth)
        + " (table of sizes)"
        + _bracket(size_rows)
        + "."
        + f" The amplitude alone only rescales the DEE: fig9's pattern at amplitude {amp:g} "
        f"(as fig10) gives a normalised history within {decades:.2g} decades of fig9's on the "
        "fit window (without fracture the step is affine in the positions), so fig10 starts "
        "from another random pattern (seed 1) and adds a second sample, not a rescaled copy."
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 9-12: from a prestressed start with the centre as pseudo-leader the body "
            'relaxes; "the energy decay is well interpolated by an exponential behavior; in '
            "Fig. 11 the interpolation of the form e^(a x^b), with a ≈ -0.59 and b ≈ 0.52 is "
            'shown"; from a severely prestressed start the DEE is not monotone (Fig 12).'
        ),
        figures=[
            Figure(
                snaps,
                "fig9-spontaneous: the lattice during the relaxation on common axes, the "
                "pseudo-leader ringed red (paper Fig 9 a-d).",
            ),
            Figure(
                efig,
                "DEE histories and stretched-exponential fits (dashed, on the fit window), "
                "log-log; grey: the paper's fitted curve.",
                gallery="dee-decay-fig9",
            ),
            Figure(
                sfig,
                "Starts of different spectra on fig9's lattice (Fourier amplitudes falling as "
                "|k|^-s, largest displacement 0.1 a): s = 0 is white, larger s smoother.",
            ),
            Figure(efig12, "Severe prestress: DEE history (log-log), the rise is visible."),
        ],
        tables=[
            Table(
                "Spontaneous evolution: decay and fit E(t)/E(0) = exp(a t^b)",
                [
                    "scene",
                    "E(0)",
                    "E(end)/E(0)",
                    "steps",
                    "a",
                    "b",
                    "residual",
                    "n fit",
                    "max rise/E(0)",
                    "at step",
                ],
                rows,
            ),
            Table(
                "Sensitivity of the fit: a / b by floor of the window and by start",
                ["start", "E(0)"]
                + [_short(w) + (" (used)" if w == DEE_FIT_FLOOR else "") for w in WINDOWS]
                + ["residual", "n fit"],
                sens_rows,
                note=(
                    "Each window runs from E/E0 = 1 down to the floor in the column head; "
                    "residual and n fit are those of the window used. The spectral starts "
                    "replace fig9's uniform start on the same 13x13 lattice and pseudo-leader "
                    f"(paper: a = {PAPER_FIT[0]}, b = {PAPER_FIT[1]})."
                ),
            ),
            Table(
                "Sensitivity of the fit to the lattice size (window down to "
                f"{_short(DEE_FIT_FLOOR)})",
                ["lattice", "start", "steps", "steps to 1e-3", "a", "b", "residual", "n fit"],
                size_rows,
                note=(
                    "The same FNI model, the centre element as pseudo-leader, amplitude 0.1 a "
                    "(uniform: the bound per coordinate; spectral: the largest displacement). "
                    "On the larger lattices the slowest mode decays more slowly, so the "
                    "geometric tail begins at other levels of E/E0 than on 13x13; the window "
                    "is kept fixed so that the numbers "
                    f"compare (paper: a = {PAPER_FIT[0]}, b = {PAPER_FIT[1]})."
                ),
            ),
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={"fig9 a": a9, "fig9 b": b9, "fig12 max rise/E0": rise12},
    )


# ------------------------------------------------------------ Appendix
