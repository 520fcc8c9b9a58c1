"""Report section of paper Fig 9-12: spontaneous evolution from a prestressed start.

The DEE of three prestressed starts relaxes; the stretched exponential
``exp(a t^b)`` is fitted to two of them (:func:`comparisons.engine.fit_stretched_exponential`),
and the severe start shows a non-monotone DEE. The verdict is
:func:`comparisons.report._rules.decay_rule`.
"""

from __future__ import annotations

import numpy as np

from ..engine import fit_stretched_exponential
from ..figures import Series, energy_figure, snapshots_figure
from ._context import Figure, ReportContext, Section, Table, fmt, register_section
from ._rules import GOOD_FIT, RELAXED, RISE, decay_rule

__all__ = ["fig9_12", "FIT_FLOOR", "PAPER_FIT"]

#: The stretched-exponential fit uses E(t)/E(0) down to this floor (below: round-off tail).
FIT_FLOOR = 1e-6
#: Paper values of the fit (Fig 11).
PAPER_FIT = (-0.5912, 0.5155)


def _short(v: float) -> str:
    """``1e-9`` rather than ``1e-09``."""
    return f"{v:.0e}".replace("e-0", "e-")


def _increase(E: np.ndarray) -> tuple[float, int]:
    """Largest rise ``E(t+1) - E(t)`` relative to ``E(0)`` and the step it happens."""
    d = np.diff(E)
    k = int(np.argmax(d))
    return float(d[k] / E[0]), k + 1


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
        fit = fit_stretched_exponential(t, E, floor=FIT_FLOOR)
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
        window = t[E > FIT_FLOOR * E[0]]
        series.append(
            Series(scene.name, t, E, fit=(fit.a, fit.b), fit_range=(0.0, float(window.max())))
        )
    r9 = recs["fig9-spontaneous"]
    steps = r9.trajectory_steps
    pick = [int(np.argmin(np.abs(steps - s))) for s in (0, 5, 20, steps[-1])]
    pseudo = [tuple(k) for k in scenes[0].model.pseudo_leaders]
    free = [np.array([r9.trajectory[k][p] for p in pseudo]).reshape(-1, 2) for k in pick]
    snaps = snapshots_figure(r9.trajectory[pick], steps[pick], ncols=4, free_leaders=free)
    efig = energy_figure(
        series[:2], title="Fig 9-11: DEE decay, stretched-exponential fits", xlog=True
    )
    sev = recs["fig12-spontaneous-severe"]
    E12 = sev.energy
    efig12 = energy_figure(
        [Series("fig12-spontaneous-severe", np.arange(len(E12), dtype=float), E12)],
        title="Fig 12: severe prestress, non-monotone DEE",
        xlog=True,
    )
    e9, e10 = recs[names[0]].energy, recs[names[1]].energy
    m = min(len(e9), len(e10))
    y9, y10 = e9[:m] / e9[0], e10[:m] / e10[0]
    both = (y9 > FIT_FLOOR) & (y10 > FIT_FLOOR)
    decades = float(np.max(np.abs(np.log10(y9[both]) - np.log10(y10[both]))))
    i9, i10 = scenes[0].model.initial, scenes[1].model.initial
    same_start = i9.kind == i10.kind == "random" and i9.seed == i10.seed
    rise12, at12 = _increase(E12)
    rule = decay_rule([r[2] for r in rows], [fits[n].residual for n in names[:2]], rise12)
    decays = rule["decays"]
    a9, b9 = fits["fig9-spontaneous"].a, fits["fig9-spontaneous"].b
    text = (
        f"Rule: every DEE falls below {RELAXED:g} E(0); the stretched exponential fits the "
        f"fig9/fig10 decays with an rms misfit of log(E/E0) below {GOOD_FIT:g} (fit window: "
        f"E/E0 > {FIT_FLOOR:g}); the severe start (fig12) shows a rise of the DEE "
        f"(> {_short(RISE)} E(0)). "
        f"Measured: decay {'yes' if decays else 'no'}; fig9 fit a = {fmt(a9)}, b = {fmt(b9)} "
        f"(paper a = {PAPER_FIT[0]}, b = {PAPER_FIT[1]}; sizes differ), residuals "
        f"{fmt(fits[names[0]].residual)}, {fmt(fits[names[1]].residual)}; fig12 largest rise "
        f"{fmt(rise12)} E(0) at step {at12}."
        + (
            f" Note: fig9 and fig10 start from the same random pattern (seed {i9.seed}) at "
            f"amplitudes {i9.amplitude:g} and {i10.amplitude:g}; their normalised DEE histories "
            f"differ by at most {decades:.2g} decades down to {FIT_FLOOR:g} (without fracture "
            "the step is affine in the positions, so the prestress level hardly changes the "
            "relative decay)."
            if same_start
            else ""
        )
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 9-12: from a prestressed start with the centre as pseudo-leader the body "
            "relaxes; the DEE decays like a stretched exponential exp(a t^b) with a ~ -0.59, "
            "b ~ 0.52 (Fig 11); from a severely prestressed start the DEE is not monotone "
            "(Fig 12)."
        ),
        figures=[
            Figure(
                snaps,
                "fig9-spontaneous: the lattice during the relaxation on common axes, the "
                "pseudo-leader ringed red (paper Fig 9 a-d).",
            ),
            Figure(
                efig,
                "DEE histories and stretched-exponential fits (on the fit window), log-log.",
                gallery="dee-decay-fig9",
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
            )
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={"fig9 a": a9, "fig9 b": b9, "fig12 max rise/E0": rise12},
    )


# ------------------------------------------------------------ Appendix
