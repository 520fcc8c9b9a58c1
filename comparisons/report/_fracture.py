"""The report's sections for the fracture rows of the catalogue (Fig 13-18 of the paper).

Registered on import through the hook of :mod:`comparisons.report` (orders
130-180). Each builder runs the shipped fracture scenes through the report's
cached runner, measures the crack (:mod:`discrete.crack`), the Griffith
quantities (:mod:`comparisons.engine`) and -- for Fig 18 -- the critical
threshold and the growth of the plateau, draws the figures of
:mod:`comparisons.figures`, and decides the verdict by the rule its text
states (:mod:`comparisons.report._rules`); the critical study is cached by
:mod:`comparisons.report._critical`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..figures import (
    broken_lattice_figure,
    crack_energy_figure,
    crack_history_figure,
    crack_snapshots_figure,
    plateau_figure,
)
from ._context import NEVER, Figure, ReportContext, Section, Table, fmt, register_section
from ._critical import critical_study, digits
from ._rules import (
    BALANCE_TOL,
    FLAT,
    OPEN_DROP,
    OPEN_WITHIN,
    crack_outcome_rule,
    notch_rule,
    plateau_rule,
    uniaxial_rule,
)

__all__ = ["fig13", "fig14_15", "fig16_17", "fig18"]


def _history(scene: Any, rec: Any):
    from discrete.crack import crack_history

    return crack_history(scene.model.lattice, rec)


def _leader_ranks(scene: Any) -> list[int]:
    lat = scene.model.lattice
    return [
        int(np.ravel_multi_index(tuple(k), lat.shape))
        for g in scene.model.leaders
        for k in g.indices
        if lat.is_true(k)
    ]


def _snapshots(scene: Any, rec: Any, times: list[int], title: str):
    return crack_snapshots_figure(
        rec.trajectory,
        rec.trajectory_steps,
        rec.broken,
        rec.broken_step,
        times,
        leader_ranks=_leader_ranks(scene),
        suptitle=title,
    )


# ------------------------------------------------------------------ Fig 13


@register_section(130, "Fig 13: uniaxial pull to equilibrium, DEE history and sigma^D")
def fig13(ctx: ReportContext) -> Section:
    import discrete

    from ..engine import deformed_area, discrete_stress_squared

    scene = ctx.scene("fig13-uniaxial")
    rec = ctx.run(scene, record=("energy",))
    x_direct = discrete.equilibrium(scene.model)
    gap = float(np.max(np.abs(rec.positions - x_direct)))
    e = float(rec.energy[-1])
    area = deformed_area(scene.model.lattice.shape, rec.positions)
    s2 = discrete_stress_squared(e, area)
    t_stop = max(int(g.motion.end_time) for g in scene.model.leaders)
    efig = crack_energy_figure(rec.energy, np.zeros(0), markers={"stop": t_stop})
    lat_fig = broken_lattice_figure(
        rec.positions,
        np.zeros((0, 2, 2), int),
        np.zeros(0, int),
        title=f"equilibrium, t = {rec.t}",
        leaders=rec.positions.reshape(-1, 2)[_leader_ranks(scene)],
    )
    rule = uniaxial_rule(bool(rec.equilibrium_reached), gap, s2)
    return Section(
        title="",
        claim=(
            "Paper Fig 13 / eq. (3): the left side held, the right side pulled along x and "
            "stopped, the body reaches an equilibrium; its DEE and the area of the deformed "
            "body define the discrete uniaxial stress (sigma^D)^2 = alpha E^D / A "
            "(paper: 12.5 / 382 ~ 0.03 alpha). Here the leaders stop at t = 360, not 180: "
            "the same load drives the notched scenes of Fig 16-18, and at 12x12 the pull "
            "they need, applied within 180 steps, breaks the 12 bonds next to the pulled "
            "column instead of opening the notch (measured; scene description)."
        ),
        figures=[
            Figure(efig, "DEE history: loading ramp to the stop, relaxation to equilibrium."),
            Figure(lat_fig, "Equilibrium configuration (leaders red)."),
        ],
        tables=[
            Table(
                "Uniaxial equilibrium",
                ["t (equilibrium)", "E^D", "A", "(sigma^D)^2", "|x_step - x_direct| max"],
                [[rec.t, e, area, s2, gap]],
                note="A: shoelace area of the deformed boundary polygon (image of the "
                "boundary-node loop).",
            )
        ],
        verdict=rule.holds,
        verdict_text=(
            "Rule: the stepping stops at equilibrium (tol 1e-10) and agrees with the direct "
            f"sparse solve within 1e-6 a. Measured: reached = {rec.equilibrium_reached}, "
            f"max difference {fmt(gap)} a; (sigma^D)^2 = {fmt(s2, 4)}."
        ),
        parameters=ctx.parameters(scene),
        summary={"E^D": e, "(sigma^D)^2": s2},
    )


# --------------------------------------------------------------- Fig 14/15


@register_section(140, "Fig 14/15: the crack stabilises (s_f = 1.17) or splits the body (1.12)")
def fig14_15(ctx: ReportContext) -> Section:
    rows, figs = [], []
    outcome = {}
    for name in ("fig14-crack-stable", "fig15-crack-split"):
        scene = ctx.scene(name)
        rec = ctx.run(scene, record=("energy", "broken", "trajectory"))
        h = _history(scene, rec)
        outcome[name] = h
        t_end = int(rec.t)
        times = [80, 160, h.split_step or 300, t_end]
        figs.append(
            Figure(
                _snapshots(scene, rec, times, f"{name}, s_f = {scene.model.fracture.threshold}"),
                f"{name}: cracked lattice at t = 80 (stop), 160, "
                f"{'the split' if h.split_step else '300'} and the end.",
            )
        )
        figs.append(
            Figure(
                crack_history_figure(h, markers={"stop": 80}),
                f"{name}: broken bonds and crack length against time.",
            )
        )
        rows.append(
            [
                name,
                scene.model.fracture.threshold,
                int(h.broken_count[-1]),
                h.growth_stopped(),
                h.final_length,
                h.split_step,
            ]
        )
    rule = crack_outcome_rule(
        outcome["fig14-crack-stable"].split_step, outcome["fig15-crack-split"].split_step
    )
    from discrete.crack_study import critical_threshold

    ctx.status("fig14-crack-stable: critical threshold by bisection")
    crit = critical_threshold(
        ctx.scene("fig14-crack-stable").model, stable=1.17, splitting=1.12, steps=2000, tol=1e-4
    )
    slowest = max((st for _, sp, st in crit.evaluations if sp and st is not None), default=None)
    return Section(
        title="",
        claim=(
            "Paper Fig 14/15: two bottom leaders pushed at 45 degrees, stopped at t = 80: with "
            "s_f = 1.17 the crack keeps growing after the stop and stabilises (~160); with "
            "s_f = 1.12 it does not stop and splits the body (~250)."
        ),
        figures=figs,
        tables=[
            Table(
                "Outcomes",
                ["scene", "s_f", "broken", "last break", "length / a", "split step"],
                rows,
                note="Split: first step whose intact-bond graph has more than one component.",
            ),
            Table(
                "Critical threshold of this scene (bisection, runs of 2000 steps)",
                ["s_c", "stable", "splitting", "runs", "latest split seen"],
                [[*digits(crit), len(crit.evaluations), slowest]],
                note="Between the paper's two thresholds; near it the split comes late "
                "(the almost-steady behaviour of Fig 18 in this scene too).",
            ),
        ],
        verdict=rule.holds,
        verdict_text=(
            "Rule: fig14 keeps one component to the end of its run, fig15 splits. Measured: "
            f"fig14 split step {fmt(outcome['fig14-crack-stable'].split_step, missing=NEVER)}, "
            f"fig15 split step {fmt(outcome['fig15-crack-split'].split_step, missing=NEVER)}; "
            "the outcome "
            f"changes at s_c = {crit.threshold:.5f}."
        ),
        parameters=ctx.parameters(ctx.scene("fig14-crack-stable"), ctx.scene("fig15-crack-split")),
        summary={
            "fig14 last break": outcome["fig14-crack-stable"].growth_stopped(),
            "fig15 split step": outcome["fig15-crack-split"].split_step,
            "fig14 s_c": crit.threshold,
        },
    )


# --------------------------------------------------------------- Fig 16/17


@register_section(160, "Fig 16/17: notched uniaxial pull, stable crack, Griffith estimates")
def fig16_17(ctx: ReportContext) -> Section:
    from ..engine import griffith_for_model

    scene = ctx.scene("fig16-notch")
    rec = ctx.run(scene, record=("energy", "broken", "trajectory"))
    h = _history(scene, rec)
    g = griffith_for_model(scene.model, rec)
    t_stop = max(int(gr.motion.end_time) for gr in scene.model.leaders)
    last = h.growth_stopped()
    rule = notch_rule(h.split_step, last, rec.t, g.balance_notched)
    figs = [
        Figure(
            broken_lattice_figure(
                rec.positions,
                rec.broken,
                rec.broken_step,
                title=f"fig16-notch, t = {rec.t}",
                leaders=rec.positions.reshape(-1, 2)[_leader_ranks(scene)],
            ),
            "Fig 17: the notch (grey) and the bond broken by the load (red), drawn as crack "
            "faces on the deformed lattice at equilibrium (leaders red).",
        ),
        Figure(
            crack_energy_figure(rec.energy, rec.broken_step, markers={"stop": t_stop}),
            "DEE history with the break events and the cumulative broken count.",
        ),
    ]
    rows = [[name, value, text] for name, value, text in g.rows()]
    return Section(
        title="",
        claim=(
            "Paper Fig 16/17, eq. (5)-(7): the uniaxial load of Fig 13 on a body with a "
            "6-bond notch at the bottom (s_f = 2.62) opens a crack at the notch that reaches "
            "a stable length; the paper reads beta ~ 25.7 from eq. (6) and finds "
            "E_b + E^D (12.68) close to the unbroken E^D (12.5)."
        ),
        figures=figs,
        tables=[
            Table(
                "Griffith quantities (alpha = 1)",
                ["quantity", "value", "definition"],
                rows,
                note="E_b paper uses n = l (the bonds the load broke; defects cost nothing; "
                "the paper multiplies by 6). 'Notched' is the same body and load with a "
                "threshold never reached.",
            )
        ],
        verdict=rule.holds,
        verdict_text=(
            "Rule: the body stays whole and no bond breaks in the second half of the run "
            f"(stable crack), and |(E_b + E^D crack) / E^D notched - 1| < {BALANCE_TOL}. "
            f"Measured: last break at step {fmt(last, missing=NEVER)} of {rec.t}, "
            f"split {fmt(h.split_step, missing=NEVER)}, "
            f"balance {fmt(g.balance_notched, 4)} (against the unnotched body "
            f"{fmt(g.balance_sum, 4)}: the defects alone remove "
            f"{fmt(1 - g.energy_notched / g.energy_unbroken, 3)} of the DEE); "
            f"beta = {fmt(g.beta, 4)} with l = {g.l}."
        ),
        parameters=ctx.parameters(scene),
        summary={"beta": g.beta, "balance notched": g.balance_notched, "l": g.l},
    )


# ------------------------------------------------------------------ Fig 18


@register_section(180, "Fig 18: almost-steady state, critical threshold and plateau growth")
def fig18(ctx: ReportContext) -> Section:
    from discrete.crack import leaders_stop, plateau

    scene = ctx.scene("fig18-almost-steady")
    base = ctx.scene("fig16-notch")
    rec = ctx.run(scene, record=("energy", "broken", "trajectory"))
    h = _history(scene, rec)
    t_stop = leaders_stop(scene.model)
    p = plateau(rec.broken_step, t_stop, h.split_step)
    e = np.asarray(rec.energy)
    steps = 1500 if ctx.config.tiny else 3000
    search, fine, study = critical_study(ctx, base.model, steps)
    var = drop = float("nan")
    if p.t_open is not None:
        quiet = e[min(t_stop + 100, p.t_open - 1) : p.t_open]
        var = float((quiet.max() - quiet.min()) / quiet.mean())
        j = min(p.t_open + OPEN_WITHIN, len(e) - 1)
        drop = float(e[j] / e[p.t_open - 1])
    s_f = scene.model.fracture.threshold
    rule = plateau_rule(
        t_open=p.t_open,
        duration=p.duration,
        t_stop=t_stop,
        variation=var,
        drop=drop,
        threshold=s_f,
        splitting=fine.splitting,
        stable=fine.stable,
    )
    fit = study.fit
    figs = [
        Figure(
            crack_energy_figure(
                e, rec.broken_step, markers={"stop": t_stop, "opening": p.t_open or 0}
            ),
            "DEE history: loading, the almost flat plateau, the abrupt opening.",
        ),
        Figure(
            _snapshots(
                scene,
                rec,
                [t_stop, (t_stop + (p.t_open or rec.t)) // 2, h.split_step or rec.t, rec.t],
                f"fig18, s_f = {s_f}",
            ),
            "Snapshots: the stop, mid-plateau, the split, the end.",
        ),
        Figure(
            plateau_figure(study, title="plateau growth near s_c"),
            "Plateau duration against s_c - s_f with the two fitted laws.",
        ),
    ]
    rows = [
        [f"{d:.0e}", f"{s:.12f}", _int(to), _int(dur), _int(sp)]
        for d, s, to, dur, sp in zip(
            study.delta,
            study.thresholds,
            study.t_open,
            study.duration,
            study.split_step,
            strict=True,
        )
    ]
    fit_rows = []
    if fit is not None:
        fit_rows = [
            [
                "logarithmic",
                f"{fit.logarithmic[0]:.4g} + {fit.logarithmic[1]:.4g} ln(1/d)",
                fit.rms_logarithmic,
            ],
            ["power", f"{fit.power[0]:.4g} d^-{fit.power[1]:.4g}", fit.rms_power],
        ]
    return Section(
        title="",
        claim=(
            "Paper Fig 18 / 3.4: with a finely tuned threshold (2.5741) the notched body "
            "shows a long almost-steady phase after the leaders stop, the DEE nearly flat, "
            "then an abrupt, spontaneous crack opening. Here: the critical threshold of the "
            "fig16 system by bisection, the scene just below it, and how the plateau grows "
            "as s_f approaches s_c."
        ),
        figures=figs,
        tables=[
            Table(
                f"Critical threshold (bisection, runs of {steps} steps)",
                ["tol", "s_c", "stable", "splitting", "runs"],
                [
                    ["1e-4", *digits(search), len(search.evaluations)],
                    ["fine", *digits(fine), len(fine.evaluations)],
                ],
            ),
            Table(
                "Plateau study (s_f = s_c - d)",
                ["d", "s_f", "t_open", "plateau", "split step"],
                rows,
                note=f"Leaders stop at {t_stop}; plateau = t_open - t_stop (crack module).",
            ),
            Table("Growth law fits", ["law", "fit", "rms rel. residual"], fit_rows),
        ],
        verdict=rule.holds,
        verdict_text=(
            f"Rule: s_f of the scene lies within 1e-6 below s_c; the plateau lasts longer than "
            f"the loading ({t_stop} steps); the DEE varies by < {FLAT:.0%} over it; after the "
            f"opening it falls below {OPEN_DROP:.0%} within {OPEN_WITHIN} steps. Measured: "
            f"s_c - s_f = {fmt(fine.stable - s_f)}, plateau {fmt(p.duration)} steps (opening "
            f"{fmt(p.t_open, missing=NEVER)}, split {fmt(h.split_step, missing=NEVER)}), "
            f"variation {fmt(var)}, drop to {fmt(drop)}. "
            + (
                f"Growth: {fit.best} fits better (rms {fmt(fit.rms_logarithmic)} vs "
                f"{fmt(fit.rms_power)}), {fmt(fit.logarithmic[1] * np.log(10), 3)} steps "
                "per decade of s_c - s_f."
                if fit is not None
                else ""
            )
        ),
        parameters=ctx.parameters(scene),
        summary={
            "s_c": fine.threshold,
            "plateau": p.duration,
            "growth law": fit.best if fit else None,
        },
    )


def _int(v: float) -> int | None:
    return int(v) if np.isfinite(v) else None
