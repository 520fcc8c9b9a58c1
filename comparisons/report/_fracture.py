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
from ._context import NEVER, Figure, Recipe, ReportContext, Section, Table, fmt, register_section
from ._critical import critical_search, critical_study, digits
from ._rules import (
    BALANCE_TOL,
    FLAT,
    GAP_MARGIN,
    NOTCH_GROWTH,
    OPEN_DROP,
    OPEN_WITHIN,
    PAPER_FACTOR,
    PAPER_SIGMA2,
    PAPER_SPLIT_AT,
    PAPER_STABLE_BY,
    crack_outcome_rule,
    crack_timing_rule,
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


def _held(scene: Any) -> np.ndarray:
    """Positions of the fictitious elements held by a leader group (a frame held still)."""
    lat = scene.model.lattice
    state0 = lat.pad(scene.model.x0())
    out = []
    for g in scene.model.leaders:
        if g.release is not None or not np.isfinite(g.motion.end_time):
            continue
        idx = np.asarray(g.index_array).reshape(-1, lat.dim)
        fict = np.array([not lat.is_true(k) for k in idx], dtype=bool)
        if fict.any():
            flat = np.atleast_1d(lat.flat(idx[fict]))
            end = np.array([g.motion.end_time])
            out.append(state0[flat] + g.motion.displacement(end)[0])
    return np.concatenate(out) if out else np.zeros((0, 2))


def _snapshots(scene: Any, rec: Any, times: list[int], title: str):
    return Recipe(
        crack_snapshots_figure,
        rec.trajectory,
        rec.trajectory_steps,
        rec.broken,
        rec.broken_step,
        times,
        leader_ranks=_leader_ranks(scene),
        held=_held(scene),
        suptitle=title,
    )


# ------------------------------------------------------------------ Fig 13


def equilibrium_gap_bound(move: float, steps_per_decade: float) -> float:
    """Distance to the fixed point a stop at per-step ``move`` leaves: ``move rho / (1 - rho)``.

    ``rho = 10^(-1 / steps_per_decade)`` is the per-step contraction of the
    slowest mode, read off two runs stopped one decade of tolerance apart (the
    steps that decade took); the moves after the stop form a geometric series.
    """
    if not (steps_per_decade > 0):
        return float("nan")
    rho = 10.0 ** (-1.0 / steps_per_decade)
    return float(move * rho / (1.0 - rho))


@register_section(130, "Fig 13: uniaxial pull to equilibrium, DEE history and sigma^D")
def fig13(ctx: ReportContext) -> Section:
    import discrete
    from discrete.simulate import stop_tolerance

    from ..engine import deformed_area, discrete_stress_squared

    scene = ctx.scene("fig13-uniaxial")
    tol = float(scene.run.tol)
    rec = ctx.run(scene, record=("energy",))
    coarse = ctx.run(scene, tol=10 * tol, record=("final",))
    x_direct = discrete.equilibrium(scene.model)
    gap = float(np.max(np.abs(rec.positions - x_direct)))
    move = stop_tolerance(scene.model, tol)
    per_decade = int(rec.t) - int(coarse.t)
    bound = equilibrium_gap_bound(move, per_decade)
    e = float(rec.energy[-1])
    area = deformed_area(scene.model.lattice.shape, rec.positions)
    s2 = discrete_stress_squared(e, area)
    t_stop = max(int(g.motion.end_time) for g in scene.model.leaders)
    pull = sum(float(g.motion.displacement(np.array([t_stop]))[0][0]) for g in scene.model.leaders)
    width = (scene.model.lattice.shape[0] - 1) * float(scene.model.lattice.spacing)
    efig = Recipe(crack_energy_figure, rec.energy, np.zeros(0), markers={"stop": t_stop})
    lat_fig = Recipe(
        broken_lattice_figure,
        rec.positions,
        np.zeros((0, 2, 2), int),
        np.zeros(0, int),
        title=f"equilibrium, t = {rec.t}",
        leaders=rec.positions.reshape(-1, 2)[_leader_ranks(scene)],
        held=_held(scene),
    )
    rule = uniaxial_rule(bool(rec.equilibrium_reached), gap, bound, s2)
    return Section(
        title="",
        claim=(
            "Paper Fig 13 / eq. (3): the left side held, the right side pulled along x and "
            "stopped, the body reaches an equilibrium; its DEE and the area of the deformed "
            "body define the discrete uniaxial stress (sigma^D)^2 = alpha E^D / A "
            f"(paper: 12.5 / 382 ~ 0.03 alpha). Here the right column is pulled by {pull:.2f} a "
            f"over the {width:.0f} a between it and the held frame ({pull / width:.1%} nominal "
            "strain), a load chosen so that the stress is of the paper's order. Both numbers "
            "are alpha = 1, lengths in units of a and 2E = 1, as in the paper; A is intensive "
            "in neither, but E^D / A is, so the ratio compares across the two body sizes (the "
            "paper's A = 382 is a larger lattice than our 12x12, A = 139). The leaders stop "
            f"at t = {t_stop}, not 180: the notched scenes of Fig 16-18 share this load, and a "
            "180-step ramp breaks the bonds next to the pulled column before the notch grows "
            "(measured; scene descriptions). The equilibrium depends only on where the "
            "leaders stop."
        ),
        figures=[
            Figure(efig, "DEE history: loading ramp to the stop, relaxation to equilibrium."),
            Figure(
                lat_fig,
                "Equilibrium configuration: the pulled column (red dots) and the held frame "
                "of the left side (open red circles).",
            ),
        ],
        tables=[
            Table(
                "Uniaxial equilibrium",
                ["t (equilibrium)", "E^D", "A", "(sigma^D)^2", "paper", "ratio to the paper"],
                [[rec.t, e, area, s2, "12.5 / 382 = 0.0327", rule["ratio"]]],
                note="A: shoelace area of the deformed boundary polygon (image of the "
                "boundary-node loop).",
            ),
            Table(
                "Stepped against direct equilibrium",
                ["stop move / a", "steps per decade", "bound / a", "max |x - x_direct| / a"],
                [[move, per_decade, bound, gap]],
                note="The stepping stops when no element moves more than the stop move. "
                "Steps per decade: the run stopped at ten times that move ends that many "
                "steps earlier; the slowest mode contracts by rho = 10^(-1/steps) per step, "
                "and the moves left after the stop sum to at most move rho / (1 - rho).",
            ),
        ],
        verdict=rule.holds,
        verdict_text=(
            f"Rule: the stepping stops by its own criterion (a move of at most {fmt(move)} a "
            "per step, the scene's tolerance) within "
            f"{GAP_MARGIN:g} x the distance such a stop leaves to the fixed point of the "
            f"direct sparse solve, and (sigma^D)^2 is within a factor {PAPER_FACTOR:g} of the "
            f"paper's 12.5 / 382. Measured: reached = {rec.equilibrium_reached}, max "
            f"difference {fmt(gap)} a against a bound of {fmt(bound)} a "
            f"({per_decade} steps per decade); (sigma^D)^2 = {fmt(s2, 4)} against the "
            f"paper's {fmt(PAPER_SIGMA2, 3)} (ratio {fmt(rule['ratio'], 3)})."
        ),
        parameters=ctx.parameters(scene),
        summary={"E^D": e, "(sigma^D)^2": s2, "gap": gap, "gap bound": bound},
    )


# --------------------------------------------------------------- Fig 14/15


#: Breaks more than this many steps apart belong to different bursts.
BURST_GAP = 50


def break_bursts(broken_step: np.ndarray, gap: int = BURST_GAP) -> list[tuple[int, int]]:
    """First and last step of each burst of breaks (defects, step 0, are no breaks)."""
    s = np.sort(np.asarray(broken_step, dtype=np.int64).reshape(-1))
    s = s[s > 0]
    if not s.size:
        return []
    cut = np.flatnonzero(np.diff(s) > gap)
    starts = np.concatenate([[0], cut + 1])
    ends = np.concatenate([cut, [s.size - 1]])
    return [(int(s[a]), int(s[b])) for a, b in zip(starts, ends, strict=True)]


@register_section(140, "Fig 14/15: the crack stabilises (s_f = 1.17) or splits the body (1.12)")
def fig14_15(ctx: ReportContext) -> Section:
    rows, figs = [], []
    outcome = {}
    for name in ("fig14-crack-stable", "fig15-crack-split"):
        scene = ctx.scene(name)
        rec = ctx.run(scene, record=("energy", "broken", "trajectory"))
        h = _history(scene, rec)
        outcome[name] = h
        if name == "fig14-crack-stable":
            outcome["steps14"] = np.asarray(rec.broken_step)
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
                Recipe(
                    crack_history_figure,
                    h,
                    markers={"stop": 80}
                    | (
                        {f"paper: stable ~{PAPER_STABLE_BY}": PAPER_STABLE_BY}
                        if name == "fig14-crack-stable"
                        else {f"paper: split ~{PAPER_SPLIT_AT}": PAPER_SPLIT_AT}
                    ),
                ),
                f"{name}: broken bonds and crack length against time, with the time the "
                "paper reads for this outcome.",
            )
        )
        stable = name == "fig14-crack-stable"
        rows.append(
            [
                name,
                scene.model.fracture.threshold,
                int(h.broken_count[-1]),
                h.growth_stopped(),
                f"~{PAPER_STABLE_BY}" if stable else "—",
                h.final_length,
                h.split_step,
                "—" if stable else f"~{PAPER_SPLIT_AT}",
            ]
        )
    h14, h15 = outcome["fig14-crack-stable"], outcome["fig15-crack-split"]
    rule = crack_outcome_rule(h14.split_step, h15.split_step)
    timing = crack_timing_rule(h14.growth_stopped(), h15.split_step)
    bursts = ", ".join(f"{a}-{b}" for a, b in break_bursts(outcome["steps14"]))
    ctx.status("fig14-crack-stable: critical threshold by bisection")
    crit = critical_search(
        ctx,
        ctx.scene("fig14-crack-stable").model,
        stable=1.17,
        splitting=1.12,
        steps=2000,
        tol=1e-4,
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
                [
                    "scene",
                    "s_f",
                    "broken",
                    "last break",
                    "paper: stable by",
                    "length / a",
                    "split step",
                    "paper: split at",
                ],
                rows,
                note="Split: first step whose intact-bond graph has more than one component. "
                "Last break: the step after which no bond breaks (the crack length is "
                "constant from then on). Paper: read from its text (Fig 14: the crack "
                "length stabilises around t = 160; Fig 15: the split around t = 250).",
            ),
            Table(
                "Critical threshold of this scene (bisection, runs of 2000 steps)",
                ["s_c", "stable", "splitting", "runs", "latest split seen"],
                [[*digits(crit), len(crit.evaluations), slowest]],
                note="Between the paper's two thresholds; near it the split comes late "
                "(the almost-steady behaviour of Fig 18 in this scene too).",
            ),
        ],
        verdict=rule.holds and timing.holds,
        verdict_text=(
            "Rule: fig14 keeps one component to the end of its run, fig15 splits, and the "
            f"two times are within a factor {PAPER_FACTOR:g} of the paper's (the last break "
            f"of fig14 against its ~{PAPER_STABLE_BY}, the split of fig15 against ~"
            f"{PAPER_SPLIT_AT}). Measured: fig14 split step "
            f"{fmt(h14.split_step, missing=NEVER)}, fig15 split step "
            f"{fmt(h15.split_step, missing=NEVER)} (outcomes "
            f"{'as the paper' if rule.holds else 'not as the paper'}); fig14's crack stops "
            f"growing at step {fmt(h14.growth_stopped(), missing=NEVER)} (its breaks come in "
            f"bursts, steps {bursts or '—'}), "
            f"{fmt(timing['stable_ratio'], 3)} x the paper's "
            f"({'within' if timing['stable_ok'] else 'outside'} the factor), fig15 splits at "
            f"{fmt(timing['split_ratio'], 3)} x the paper's "
            f"({'within' if timing['split_ok'] else 'outside'}); "
            f"the outcome changes at s_c = {crit.threshold:.5f}."
        ),
        parameters=ctx.parameters(ctx.scene("fig14-crack-stable"), ctx.scene("fig15-crack-split")),
        summary={
            "fig14 last break": h14.growth_stopped(),
            "fig15 split step": h15.split_step,
            "fig14 s_c": f"{crit.threshold:.4f}",
        },
    )


# --------------------------------------------------------------- Fig 16/17


#: Thresholds of the fig16 system shown in the section's search table (the scene's
#: own threshold is added): every distinct outcome of the grid over s_f.
SEARCH_THRESHOLDS = (1.30, 1.25, 1.18, 1.1762, 1.1758, 1.1752, 1.1745, 1.17)
#: The paper's Fig 16 numbers: beta (eq. 6), E_b + E^D over the unbroken E^D, bonds
#: broken by the load (9 stretched beyond s_f minus the 6 defects).
PAPER_BETA, PAPER_BALANCE, PAPER_L = 25.7, 12.68 / 12.5, 3


def _search_rows(ctx: ReportContext, scene: Any) -> list[list[Any]]:
    """Outcome of the fig16 system for the thresholds of :data:`SEARCH_THRESHOLDS`."""
    import dataclasses

    from discrete.crack import split_step

    model = scene.model
    own = float(model.fracture.threshold)
    rows = []
    for s_f in sorted({*SEARCH_THRESHOLDS, own}, reverse=True):
        m = dataclasses.replace(model, fracture=dataclasses.replace(model.fracture, threshold=s_f))
        r = ctx.run(scene, model=m, record=("final", "broken"))
        step = np.asarray(r.broken_step)
        load = step[step > 0]
        first = split_step(m.lattice, r.broken, r.broken_step) if r.split else None
        rows.append(
            [
                f"{s_f:.4f}" + (" (scene)" if s_f == own else ""),
                int(load.size),
                int(load.max()) if load.size else "—",
                "split" if first is not None else "whole",
                first if first is not None else "—",
            ]
        )
    return rows


@register_section(160, "Fig 16/17: notched uniaxial pull, stable crack, Griffith estimates")
def fig16_17(ctx: ReportContext) -> Section:
    from ..engine import NOTCHED_MAX_STEPS, NOTCHED_TOL, griffith_for_model, notched_twin

    scene = ctx.scene("fig16-notch")
    rec = ctx.run(scene, record=("energy", "broken", "trajectory"))
    h = _history(scene, rec)
    twin = ctx.run(  # the notched twin, stepped as griffith_for_model would, but cached
        scene,
        model=notched_twin(scene.model),
        until_equilibrium=True,
        tol=NOTCHED_TOL,
        max_steps=NOTCHED_MAX_STEPS,
        record=("final",),
    )
    g = griffith_for_model(scene.model, rec, notched=twin)
    t_stop = max(int(gr.motion.end_time) for gr in scene.model.leaders)
    last = h.growth_stopped()
    rule = notch_rule(h.split_step, last, rec.t, g.balance_notched, g.l)
    s_f = scene.model.fracture.threshold
    # when the same run, stepped to equilibrium instead, stops (the fixed-length run
    # only gives the "second half" of the rule its room)
    settled = ctx.run(scene, until_equilibrium=True, tol=1e-10, max_steps=20_000)
    t_eq = int(settled.t) if settled.equilibrium_reached else None
    figs = [
        Figure(
            Recipe(
                broken_lattice_figure,
                rec.positions,
                rec.broken,
                rec.broken_step,
                title=f"fig16-notch, t = {rec.t}",
                leaders=rec.positions.reshape(-1, 2)[_leader_ranks(scene)],
                held=_held(scene),
            ),
            f"Fig 17: the notch (grey) and the {g.l} bonds broken by the load (red), drawn as "
            "crack faces on the deformed lattice at the end (pulled column red dots, held "
            "frame open red circles).",
        ),
        Figure(
            Recipe(crack_energy_figure, rec.energy, rec.broken_step, markers={"stop": t_stop}),
            "DEE history with the break events and the cumulative broken count.",
        ),
    ]
    rows = [[name, value, text] for name, value, text in g.rows()]
    crack_share = g.energy_crack / g.energy_unbroken
    paper_rows = [
        ["bonds broken by the load l", g.l, PAPER_L],
        ["beta (eq. 6)", g.beta, PAPER_BETA],
        ["E^D crack / E^D unbroken", crack_share, 5 / 12.5],
        ["(E_b paper + E^D crack) / E^D unbroken", g.balance_paper, PAPER_BALANCE],
        ["(E_b sum + E^D crack) / E^D notched", g.balance_notched, "—"],
    ]
    return Section(
        title="",
        claim=(
            "Paper Fig 16/17, eq. (5)-(7): the uniaxial load of Fig 13 on a body with a "
            "6-bond notch at the bottom (s_f = 2.62) opens a crack at the notch that reaches "
            "a stable length; the paper reads beta ~ 25.7 from eq. (6) and finds "
            "E_b + E^D (12.68) close to the unbroken E^D (12.5), a ratio of 1.01. Here the "
            "load is the moderate one of Fig 13 ((sigma^D)^2 of the paper's order), under "
            "which bonds stretch to about 1.18, so the paper's s_f = 2.62 would break "
            f"nothing; the scene's s_f = {s_f} was found by a search (scene description): "
            "a grid over the ramp length (180-720 steps for the same pull), the notch column "
            "(x = 2.5-8.5) and depth (2-6 rows) and s_f in steps of 1e-3, refined to 1e-4. "
            "Found: a 180-step ramp breaks the bonds next to the pulled column first; a "
            "crack that runs from a deeper notch does not stop (the tip stretch at "
            "equilibrium grows with the depth), so growth stops only where the lattice holds "
            "the tip on its less stretched diagonals; with the 480-step ramp and this notch a "
            "band of s_f about 1e-3 wide grows the notch by seven bonds (the table below "
            "shows the outcomes around it)."
        ),
        figures=figs,
        tables=[
            Table(
                "Outcomes of this system over s_f (same load, notch and run)",
                ["s_f", "broken by the load", "last break", "body", "split step"],
                _search_rows(ctx, scene),
                note=f"Runs of {rec.t} steps; the leaders stop at {t_stop}.",
            ),
            Table(
                "Griffith quantities (alpha = 1)",
                ["quantity", "value", "definition"],
                rows,
                note="E_b paper uses n = l (the bonds the load broke; defects cost nothing; "
                "the paper multiplies by 6). 'Notched' is the same body and load with a "
                "threshold never reached.",
            ),
            Table(
                "Against the paper's Fig 16",
                ["quantity", "ours", "paper"],
                paper_rows,
                note="The paper's E^D of the cracked body is about 5 against 12.5 unbroken; "
                "its beta = (12.5 - 5) / (0.03 x 3^2) follows from that. Ours keeps most of "
                "the DEE (the crack relaxes a small region), hence the small beta.",
            ),
        ],
        verdict=rule.holds,
        verdict_text=(
            f"Rule: the load breaks at least {NOTCH_GROWTH} bonds (the notch grows), the body "
            "stays whole and no bond breaks in the second half of the run (stable crack), "
            f"and |(E_b + E^D crack) / E^D notched - 1| < {BALANCE_TOL}. "
            f"Measured: {g.l} bonds broken by the load, the last at step "
            f"{fmt(last, missing=NEVER)} of {rec.t}, split {fmt(h.split_step, missing=NEVER)}, "
            f"equilibrium (moves below 1e-10 a) at step {fmt(t_eq, missing=NEVER)}; "
            f"balance {fmt(g.balance_notched, 4)} "
            f"({'within' if rule['balance_ok'] else 'outside'} the tolerance; against the "
            f"unnotched body {fmt(g.balance_paper, 4)} with the paper's E_b, the paper "
            f"{PAPER_BALANCE:.2f}: the defects alone remove "
            f"{fmt(1 - g.energy_notched / g.energy_unbroken, 3)} of the DEE, and the crack "
            "releases more DEE than its bonds held at breaking, the rest being relaxed "
            f"away); beta = {fmt(g.beta, 3)} (paper {PAPER_BETA}) with l = {g.l} "
            f"(paper {PAPER_L})."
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
            Recipe(
                crack_energy_figure,
                e,
                rec.broken_step,
                markers={"stop": t_stop, "opening": p.t_open or 0},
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
            Recipe(plateau_figure, study, title="plateau growth near s_c"),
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
            "then an abrupt, spontaneous crack opening (paper: leaders stopped at 180, the "
            "DEE flat from about 500 to 1000, the opening around 900-1000). Here: the "
            "critical threshold of the fig16 system (same load and notch) by bisection "
            "between 1.18 (two bonds break, the tip is then held) and 1.1761 (the body "
            "splits), the scene just below it, and how the plateau grows as s_f approaches "
            "s_c. This s_c lies above fig16's own threshold: the seven-bond crack of fig16 "
            "is a separate band of s_f, below the splitting ones."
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
            "s_c": f"{fine.threshold:.11f}",
            "plateau": p.duration,
            "growth law": fit.best if fit else None,
        },
    )


def _int(v: float) -> int | None:
    return int(v) if np.isfinite(v) else None
