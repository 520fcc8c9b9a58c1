"""Report section: which continuum is the lattice, and the comparison claims re-judged there.

The Fig 4/5 (b) and Fig 8 sections compare each lattice with continua at
hand-picked parameters (a rigid patch of half-width a/2, nu = 0, l = a). Here
the continua's parameters are first fitted to each lattice
(:mod:`._identified_fits`), and every claim is judged twice, at the scene's
parameters and at the identified ones. The stencil's continuum limit
(:func:`discrete.stencil_of`) says whether Mindlin's gradient term can help at
all: its fourth-order coefficient against Mindlin's ``+l^2``.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from ..engine import FECache, Store
from ..figures import (
    MODEL_LABELS,
    ErrorMap,
    FEField,
    Panel,
    errormap_figure,
    length_profile_figure,
    panels_figure,
)
from ._context import (
    Figure,
    Recipe,
    ReportConfig,
    ReportContext,
    Section,
    Table,
    build_late,
    fmt,
    register_section,
)
from ._identified_fits import (
    LENGTHS,
    REDUCED_LEVEL,
    TINY_LENGTHS,
    Fit,
    fit_model,
    result_key,
    scan_length,
)
from ._identified_fits import identify_command as command
from ._identified_text import (
    closest_text,
    gradient_text,
    small,
    source_cell,
    values_cell,
    verdict_text,
    why_text,
    word,
)
from ._prefetch import Job, compare_job, register_jobs
from ._rules import (
    SHAPE_RMS_OK,
    closest_rule,
    gradient_helps_rule,
    overlay_rule,
    static_pull_rule,
    stencil_sign_rule,
)
from ._shapes import (
    fe_panel,
    grid,
    leader_positions,
    leader_ranks,
    scale,
    shape_error_rows,
)
from ._vertex import local_measures

__all__ = ["identified_section", "stencil_numbers", "LATTICES"]

#: The Fig 8 lattices, their scenes and the continuum the paper pairs each with.
LATTICES = {
    "FNI": ("fig8-fni", "cauchy"),
    "SNI": ("fig8-sni", "second_gradient"),
    "SNI ring": ("fig8-sni-ring", "second_gradient"),
    "SNI neg": ("fig8-sni-neg", "second_gradient"),
}
#: The tiny (CI) report identifies the paper's two lattices only.
TINY_LATTICES = ("FNI", "SNI")


def stencil_numbers(lattice: Any) -> dict[str, float]:
    """The continuum limit of a lattice's stencil, relative to its Laplacian.

    Per component the lattice's limit is ``-Lap u + c1 a^2 Lap^2 u + c2 a^2
    (d_x^4 + d_y^4) u``; on a plane wave of direction ``phi`` the fourth-order
    term relative to the second is ``(c1 + c2 (cos^4 + sin^4)) a^2 |k|^2``,
    Mindlin's one-length model gives ``+l^2 |k|^2``. Returns ``c1``, ``c2``,
    ``l2`` (the direction average ``c1 + 3 c2 / 4``, units of a^2), ``l2_axis``
    (``c1 + c2``), ``l2_diagonal`` (``c1 + c2 / 2``) and ``diffusivity``.
    """
    s = lattice.stencil
    return {
        "c1": float(s.c1),
        "c2": float(s.c2),
        "l2": float(s.c1 + 0.75 * s.c2),
        "l2_axis": float(s.c1 + s.c2),
        "l2_diagonal": float(s.c1 + 0.5 * s.c2),
        "diffusivity": float(s.diffusivity),
    }


def _plan(ctx: ReportContext) -> dict[str, Any]:
    tiny = ctx.config.tiny
    return {
        "lattices": TINY_LATTICES if tiny else tuple(LATTICES),
        "cauchy": ("patch",) if tiny else ("poisson", "patch"),
        "lengths": TINY_LENGTHS if tiny else LENGTHS,
        "sg_for_fni": not tiny,
    }


def _fits(ctx: ReportContext, scene: Any, plan: dict, caches: tuple, *, models: tuple[str, ...]):
    """``{model: Fit}`` of one scene for ``models``: the homogenized patch, Cauchy, and the
    second-gradient scan (at the homogenized patch, so ``models`` then holds that too)."""
    cache, store = caches
    out: dict[str, Fit] = {}
    if "homogenized" in models:
        ctx.status(f"{scene.name}: identifying the homogenized patch")
        out["homogenized"] = fit_model(scene, "homogenized", ("patch",), cache, store)
    if "cauchy" in models:
        ctx.status(f"{scene.name}: identifying Cauchy {', '.join(plan['cauchy'])}")
        out["cauchy"] = fit_model(scene, "cauchy", plan["cauchy"], cache, store)
    if "second_gradient" in models:
        ctx.status(f"{scene.name}: second gradient over l")
        out["second_gradient"] = scan_length(
            scene,
            out["homogenized"].values["patch"],
            plan["lengths"],
            cache,
            "the homogenized fit",
            store,
        )
    return out


def _vertex_local(
    scene: Any, f: Fit | None, u: np.ndarray | None = None
) -> dict[str, float] | None:
    """The local convexity measures at the pulled vertex of a displacement (None: not computed).

    The same measures as the Fig 4/5 (b) section's, so that its rule is re-judged as it
    judges there: turning angles at boundary nodes 1-3 and the local-hull defect.
    """
    if f is None and u is None:
        return None
    pts = scene.model.lattice.reference()
    disp = f.u if u is None else u
    x = pts + np.asarray(disp).reshape(pts.shape)
    return local_measures(x, leader_ranks(scene)[0], scene.model.lattice.a)


def _hull(m: dict[str, float] | None) -> float | None:
    """The local-hull defect of a set of local measures (the number the text quotes)."""
    return None if m is None else float(m["hull_defect"])


def _jobs(ctx: ReportContext) -> list[tuple[str, tuple[str, ...]]]:
    """``(scene, models)`` of every job, in the helper's order.

    A scene's fits are two jobs: the homogenized patch with the second-gradient scan
    it holds (the long one), and the Cauchy fit. The long jobs come first: the
    helper takes the queue from the front and the section from the back, so that
    the two meet over short jobs and neither waits long for the other's last one.
    """
    plan = _plan(ctx)
    scenes = [
        (LATTICES[kind][0], kind != "FNI" or plan["sg_for_fni"], True) for kind in plan["lattices"]
    ]
    scenes += [("fig5-static-fni", False, True), ("fig5-static-sni", True, False)]
    long, short = [], []
    for name, sg, cauchy in scenes:
        if sg or "homogenized" in ctx.scene(name).continuum.models:
            long.append((name, ("homogenized", "second_gradient") if sg else ("homogenized",)))
        if cauchy:
            short.append((name, ("cauchy",)))
    return long + short


def _job_name(scene: str, models: tuple[str, ...]) -> str:
    return f"identify {scene}: {', '.join(models)}"


def _caches(ctx: ReportContext) -> tuple[FECache, Store]:
    return (
        FECache(ctx.cache_dir, enabled=ctx.config.use_cache),
        Store("identified", ctx.cache_dir, enabled=ctx.config.use_cache),
    )


def _fit_job(config: ReportConfig, scene: str, models: tuple[str, ...]) -> None:
    """In the helper: one job's fits, for their side effect (the filled caches)."""
    ctx = ReportContext(config)
    _fits(ctx, ctx.scene(scene), _plan(ctx), _caches(ctx), models=models)


def _job(ctx: ReportContext, scene: str, models: tuple[str, ...]) -> Job:
    """The helper's job of one scene's fits; its mark is keyed by all they depend on."""
    config = dataclasses.replace(ctx.config, cache_dir=ctx.cache_dir, progress=False)
    key = result_key("job", ctx.scene(scene), plan=_plan(ctx), fitted=list(models))
    return Job(_job_name(scene, models), _fit_job, (config, scene, models), key)


#: The second-gradient comparisons at the scenes' parameters the section reads
#: (those of the Fig 4/5 (b) and Fig 8 sections: queued once when both are built).
COMPARED = ("fig5-static-sni", "fig8-sni")


def _section_jobs(ctx: ReportContext) -> list[Job]:
    compared = [compare_job(ctx.scene(n)) for n in COMPARED]
    return compared + [_job(ctx, *j) for j in _jobs(ctx)]


register_jobs("Identified continua", _section_jobs)


def _fit_all(ctx: ReportContext) -> dict[str, dict[str, Fit]]:
    """``{scene: {model: Fit}}`` of every job, the helper's share read from the caches.

    The helper (if any) takes the jobs from the front of its queue; taken here from
    the back, the section and the helper meet in the middle instead of waiting for
    each other.
    """
    plan, caches = _plan(ctx), _caches(ctx)
    done: dict[str, dict[str, Fit]] = {}
    for scene, models in reversed(_jobs(ctx)):
        if ctx.prefetch is not None:
            ctx.prefetch.wait(_job_name(scene, models))
        got = _fits(ctx, ctx.scene(scene), plan, caches, models=models)
        done.setdefault(scene, {}).update(got)
        if ctx.prefetch is not None:
            ctx.prefetch.done(_job(ctx, scene, models))
    order = ("homogenized", "cauchy", "second_gradient")  # as the tables list them
    return {scene: {m: per[m] for m in sorted(per, key=order.index)} for scene, per in done.items()}


@register_section(85, "Identified continua: which continuum is each lattice, claims re-judged")
@build_late  # its fits are the helper's first jobs after the comparisons: let it do more
def identified_section(ctx: ReportContext) -> Section:
    t_start = time.perf_counter()
    plan = _plan(ctx)
    done = _fit_all(ctx)
    fits = {kind: done[LATTICES[kind][0]] for kind in plan["lattices"]}
    s5f, s5s = ctx.scene("fig5-static-fni"), ctx.scene("fig5-static-sni")
    f5 = {"FNI": done[s5f.name], "SNI": done[s5s.name]}

    # -- the claims, at the scene's parameters and at the identified ones
    c5f, c5s = ctx.compare(s5f), ctx.compare(s5s)
    m_scene = {
        "fni": _vertex_local(s5f, None, c5f.u_discrete),
        "sni": _vertex_local(s5s, None, c5s.u_discrete),
        "cauchy": _vertex_local(s5f, None, c5f.u_models.get("cauchy")),
        "sg": _vertex_local(s5s, None, c5s.u_models.get("second_gradient")),
    }
    pull_scene = static_pull_rule(m_scene["fni"], m_scene["sni"], m_scene["cauchy"], m_scene["sg"])
    m_id = {"cauchy": _vertex_local(s5f, f5["FNI"]["cauchy"])}
    m_id["sg"] = _vertex_local(s5s, f5["SNI"]["second_gradient"])
    pull_id = static_pull_rule(m_scene["fni"], m_scene["sni"], m_id["cauchy"], m_id["sg"])
    d_scene = {k: _hull(m) for k, m in m_scene.items()}  # local-hull defects, units of a
    d_id = {k: _hull(m) for k, m in m_id.items()}
    # at the scene's parameters: the Fig 8 section's own comparison (its FE level and numbers)
    cf, cs = ctx.compare(ctx.scene("fig8-fni")), ctx.compare(ctx.scene("fig8-sni"))
    _, rms_scene = shape_error_rows(cf, cs, scale(cf, ctx.scene("fig8-fni")), "fig8")
    rms_id = {(k, m): f.rms for k in ("FNI", "SNI") for m, f in fits[k].items()}
    over_scene, over_id = overlay_rule(rms_scene), overlay_rule(rms_id)

    # -- closest continuum, gradient profile, stencil
    closest, helps, sign, stencil = {}, {}, {}, {}
    for kind, per in fits.items():
        closest[kind] = closest_rule({m: f.rms for m, f in per.items()}, LATTICES[kind][1])
        stencil[kind] = stencil_numbers(ctx.scene(LATTICES[kind][0]).model.lattice)
        if "second_gradient" in per:
            helps[kind] = gradient_helps_rule(per["second_gradient"].profile)
            sign[kind] = stencil_sign_rule(stencil[kind]["l2"], helps[kind].holds)
    sni_helps = helps.get("SNI")
    verdict = bool(pull_id.holds and over_id.holds and sni_helps is not None and sni_helps.holds)

    id_rows = []
    for label, per in [*fits.items(), *(("Fig 5 " + k, v) for k, v in f5.items())]:
        for m, f in per.items():
            id_rows.append(
                [
                    f"{label} ({f.scene})",
                    MODEL_LABELS.get(m, m),
                    values_cell(f),
                    ", ".join(f.flags) or "none",
                    f.rms_default,
                    f.rms,
                    source_cell(f),
                ]
            )
    close_rows = []
    for kind, v in closest.items():
        close_rows.append(
            [
                kind,
                MODEL_LABELS[v["closest"]],
                v["best"],
                MODEL_LABELS.get(v["runner_up"], v["runner_up"]),
                v["margin"],
                MODEL_LABELS[LATTICES[kind][1]],
                "yes" if v.holds else "no",
            ]
        )
    st_rows = []
    for kind, n in stencil.items():
        h, sg_ = helps.get(kind), sign.get(kind)
        st_rows.append(
            [
                kind,
                n["diffusivity"],
                n["c1"],
                n["c2"],
                n["l2"],
                f"{fmt(n['l2_diagonal'])} .. {fmt(n['l2_axis'])}",
                fmt(sg_["length"]) if sg_ is not None and sg_["sign"] > 0 else "none (l^2 < 0)",
                "—"
                if h is None
                else f"{'yes' if h.holds else 'no'}: best l {fmt(h['best_length'])}"
                + (
                    " (the smallest)"
                    if h["best_length"] == h["smallest"]
                    else f", {fmt(100 * h['gain'], 2)} % below l = {fmt(h['smallest'])}"
                ),
                "—" if sg_ is None else ("agrees" if sg_.holds else "disagrees"),
            ]
        )
    disc = pull_scene["discrete"]
    lattices = f"lattices FNI {fmt(d_scene['fni'])} a vs SNI {fmt(d_scene['sni'])} a: {word(disc)}"

    def pull_cell(d: dict, v: Any) -> str:
        cont = v["continua"]
        said = "not computed" if cont is None else word(cont)
        return f"Cauchy {fmt(d['cauchy'])} a vs SG {fmt(d['sg'])} a: {said}; with the {lattices}"

    claim_rows = [
        [
            "Fig 4/5 (b): FNI and Cauchy lose convexity near the vertex, SNI and SG much less",
            pull_cell(d_scene, pull_scene) + f"; overall {word(pull_scene)}",
            pull_cell(d_id, pull_id) + f"; overall {word(pull_id)}",
        ],
        [
            f"Fig 8: FNI vs Cauchy and SNI vs SG both rms / U < {SHAPE_RMS_OK:g}",
            f"{fmt(over_scene['fni'])}, {fmt(over_scene['sni'])}: {word(over_scene)}",
            f"{fmt(over_id['fni'])}, {fmt(over_id['sni'])}: {word(over_id)}",
        ],
    ]

    text = verdict_text(pull_scene, pull_id, d_scene, d_id, over_scene, over_id)
    text += " " + closest_text(closest) + " " + gradient_text(fits, helps, sign, stencil)
    text += why_text(closest, helps, sign)
    figs = _figures(ctx, fits)
    reduced = (
        f"Reduced identification (the report's default, labelled 'reduced'): every FE solve on "
        f"mesh level {REDUCED_LEVEL}; Cauchy fits {', '.join(plan['cauchy'])} and the "
        f"homogenized model patch with the toolkit's fit (grid, least squares, 1 % profile "
        f"intervals); the second gradient is scanned over l = "
        f"{', '.join(f'{v:g}' for v in plan['lengths'])} a at the homogenized fit's patch "
        f"(no interval: a scan; its rms at the scene's own parameters is not solved, the Fig 8 "
        f"section gives it for the paper's pair). For any row, a full-size result left under "
        f"reports/ by "
        f"'centroid-fe identify SCENE --model MODEL --fit NAMES' (default output folder, or "
        f"--out reports/...) with that row's scene, model and names (the second gradient: "
        f"length,patch, e.g. '{command('fig8-sni', 'second_gradient', ('length', 'patch'))}') "
        f"replaces the reduced one, marked 'full' with its date."
    )
    ctx.timings["identified section"] = time.perf_counter() - t_start
    return Section(
        title="",
        claim=(
            "Paper Fig 4/5 and Fig 8: the FNI lattice behaves like the first-gradient (Cauchy) "
            "continuum and the SNI lattice like the second-gradient one ('the shape of the "
            "sample is accurately approximated'; the paper gives no number). Here the continua's "
            "parameters are fitted to each lattice first, and each claim is judged at the "
            "scene's parameters and at the identified ones; also: which continuum each lattice "
            "(and the SNI variants ring and neg) is closest to, and whether Mindlin's gradient "
            "term helps at any l."
        ),
        figures=figs,
        tables=[
            Table(
                "Claims at the scene's parameters and at the identified ones",
                ["claim", "at the scene's parameters", "at the identified ones"],
                claim_rows,
                note="Convexity judged as in the Fig 4/5 (b) section, on the local measures at "
                "the pulled vertex (a re-entrant turn at boundary nodes 1-3 and the local-hull "
                "defect, quoted in units of a); the lattices' measures are those of that section.",
            ),
            Table(
                "Identified continuum parameters (rms / U of u_D - u_C at the lattice nodes)",
                [
                    "lattice",
                    "model",
                    "identified [1 % interval]",
                    "flags",
                    "rms/U scene's",
                    "rms/U identified",
                    "source",
                ],
                id_rows,
                note=reduced,
            ),
            Table(
                "Closest continuum of each lattice (identified parameters)",
                [
                    "lattice",
                    "closest",
                    "rms / U",
                    "runner-up",
                    "runner-up / best",
                    "paper's pair",
                    "paper's pair closest",
                ],
                close_rows,
            ),
            Table(
                "Continuum limit of the stencil against Mindlin's +l^2",
                [
                    "lattice",
                    "D (a^2/step)",
                    "c1",
                    "c2",
                    "l^2/a^2 (mean)",
                    "l^2/a^2 diag .. axis",
                    "implied l / a",
                    "gradient helps (measured)",
                    "prediction",
                ],
                st_rows,
                note="Per component the lattice's limit is -Lap u + c1 a^2 Lap^2 u + c2 a^2 "
                "(d_x^4 + d_y^4) u; relative to its Laplacian the fourth-order term is "
                "(c1 + c2 (cos^4 + sin^4)) a^2 |k|^2 along a direction, Mindlin's one-length "
                "model has +l^2 |k|^2 (stiffer at short waves). A real l exists only where "
                "l^2 > 0; the prediction is that the gradient term then helps, otherwise not.",
            ),
        ],
        verdict=verdict,
        verdict_text=text,
        parameters=ctx.parameters(*(ctx.scene(LATTICES[k][0]) for k in fits), s5f, s5s),
        summary={
            "FNI vs Cauchy rms/U identified": over_id["fni"],
            "SNI vs SG rms/U identified": over_id["sni"],
            "SNI gradient gain": None if sni_helps is None else sni_helps["gain"],
        },
    )


def _figures(ctx: ReportContext, fits: dict[str, dict[str, Fit]]) -> list[Figure]:
    maps = []
    for kind, per in fits.items():
        scene = ctx.scene(LATTICES[kind][0])
        for m in ("cauchy", "second_gradient", "homogenized"):
            if m in per:
                f = per[m]
                lead = leader_positions(scene, scene.model.x0())
                maps.append(
                    ErrorMap(
                        f"{kind} vs {MODEL_LABELS[m]}\nrms/U {f.rms:.3g} (identified)",
                        f.points,
                        f.node_error,
                        lead,
                    )
                )
    emap = Recipe(errormap_figure, maps, ncols=3)
    panels = []
    for kind in ("FNI", "SNI"):
        scene_name, paper = LATTICES[kind]
        scene = ctx.scene(scene_name)
        cmp = ctx.compare(scene)
        xd = grid(cmp, cmp.u_discrete)
        lead = leader_positions(scene, xd)
        if paper in cmp.u_models:
            panels.append(
                fe_panel(f"{kind} on {MODEL_LABELS[paper]} (scene's parameters)", scene, cmp, paper)
            )
        best = closest_rule({m: f.rms for m, f in fits[kind].items()}, paper)["closest"]
        fb = fits[kind][best]
        panels.append(
            Panel(
                f"{kind} on {MODEL_LABELS[best]} (identified, best)",
                positions=xd,
                field=FEField.from_grid(fb.points, fb.u, label=best),
                leaders=lead,
            )
        )
    overlay = Recipe(panels_figure, panels, ncols=2, share=True)
    prof = {
        f"{kind} (patch {small(per['second_gradient'].values.get('patch'))} a)": per[
            "second_gradient"
        ].profile
        for kind, per in fits.items()
        if "second_gradient" in per and len(per["second_gradient"].profile) > 1
    }
    return [
        Figure(
            overlay,
            "The paper's pairs at the scene's parameters (FE displacement drawn on the "
            "deformed FE domain, coloured by |u|, mesh edges not drawn) beside the best-fitting "
            "continuum at its identified parameters (its displacement at the lattice nodes, "
            "drawn on the deformed lattice triangulation); discrete equilibria as dots and "
            "bonds on top, leaders red; common axes and one colour scale.",
            gallery="overlay-identified",
        ),
        Figure(
            emap,
            "|u_D - u_C| / U at every lattice node for each lattice and continuum at the "
            "identified parameters, one colour scale; leaders red.",
        ),
    ] + (
        [
            Figure(
                Recipe(length_profile_figure, prof),
                "Second gradient: rms / U over the gradient length l at the patch given per "
                "lattice (open circle: the smallest l, the Cauchy limit; dot: the best l).",
            )
        ]
        if prof
        else []
    )
