"""Report sections of paper Fig 4 and 5: a loaded vertex and the convexity of the boundary.

* Fig 4 (a): a vertex leader pulled or pushed along the diagonal, FNI vs SNI
  lattices, the convexity defect near the vertex, and its dependence on time;
* Fig 4/5 (b): the static counterpart against the Cauchy and second-gradient
  continua, with the four-way zoom on the vertex.

Defects come from :func:`comparisons.engine.convexity_defect`; the figures
draw the same numbers (:mod:`comparisons.figures` asks the engine too), and
the verdicts are the rules of :mod:`comparisons.report._rules`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..engine import convexity_defect
from ..figures import (
    COLORS,
    MODEL_LABELS,
    Panel,
    ZoomPanel,
    panels_figure,
    vertex_overlay_figure,
    vertex_zoom_figure,
)
from ._context import NEAR_RADIUS, Figure, ReportContext, Section, Table, fmt, register_section
from ._rules import (
    CONVEXITY_FACTOR,
    DEFECT_FLOOR,
    one_side_rule,
    ratio,
    static_pull_rule,
    vertex_pull_rule,
)
from ._shapes import (
    defects,
    fe_error,
    fe_field,
    grid,
    lattice_kind,
    leader_positions,
    leader_ranks,
    loop,
    scale,
    shape_error_rows,
)

__all__ = ["fig4_dynamic", "fig5_static"]


def _word(v: Any) -> str:
    return "holds" if v.holds else "fails"


@register_section(40, "Fig 4 (a): vertex pulled and pushed, FNI vs SNI")
def fig4_dynamic(ctx: ReportContext) -> Section:
    names = ["fig4-pull-fni", "fig4-pull-sni", "fig4-push-fni", "fig4-push-sni"]
    scenes = [ctx.scene(n) for n in names]
    rows, panels, zooms, d = [], [], [], {}
    for scene in scenes:
        rec = ctx.run(scene)
        x = rec.positions
        a = scene.model.lattice.a
        vtx = leader_positions(scene, x)[0]
        near, glob = defects(x, vtx, a)
        local = convexity_defect(loop(x), centre=vtx, radius=1.5 * a, unit=a)
        d[scene.name] = near
        e = rec.energy[-1] if rec.energy is not None else None
        r = scene.model.lattice.r
        kind = lattice_kind(r)
        action = "pulled" if "pull" in scene.name else "pushed"
        rows.append(
            [
                scene.name,
                r,
                rec.t,
                fmt(np.linalg.norm(x[-1, -1] - scene.model.x0()[-1, -1])),
                local,
                near,
                glob,
                e,
            ]
        )
        panels.append(
            Panel(
                title=f"{kind}, vertex {action}, t = {rec.t}",
                positions=x,
                leaders=vtx[None],
                hull=True,
                reference=scene.model.x0(),
                unit=a,
            )
        )
        zooms.append(
            ZoomPanel(
                f"{kind} {action}",
                loop(x),
                vtx,
                radius=NEAR_RADIUS * a,
                color=COLORS["fni" if r == 1 else "sni"],
                unit=a,
            )
        )
    rule = vertex_pull_rule(
        (d["fig4-pull-fni"], d["fig4-pull-sni"]), (d["fig4-push-fni"], d["fig4-push-sni"])
    )
    pull, push = rule["pull"], rule["push"]
    sweep = []  # is the verdict specific to the chosen time (amplitude)?
    sfni, ssni = scenes[0], scenes[1]
    for steps in sorted({max(1, sfni.run.steps // k) for k in (10, 4, 2, 1)}):
        dd = []
        for sc in (sfni, ssni):
            x = ctx.run(sc, steps=steps).positions
            dd.append(defects(x, leader_positions(sc, x)[0], sc.model.lattice.a)[0])
        u = float(np.linalg.norm(sfni.model.leaders[0].motion.displacement(np.array([steps]))[0]))
        sweep.append([steps, u, dd[0], dd[1], ratio(dd[0], dd[1])])
    side = one_side_rule([r[4] for r in sweep])
    text = (
        f"Rule: the FNI defect within {NEAR_RADIUS:g} a of the vertex exceeds {DEFECT_FLOOR:g} a "
        f"and is at least {CONVEXITY_FACTOR:g} x the SNI defect. Pulled: FNI "
        f"{fmt(pull['first'])} a vs SNI {fmt(pull['second'])} a (ratio "
        f"{fmt(pull['ratio'])}) -> {_word(pull)}. Pushed: FNI {fmt(push['first'])} a vs SNI "
        f"{fmt(push['second'])} a (ratio {fmt(push['ratio'])}) -> {_word(push)}."
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 4 (c, d) and Fig 5 (b): a vertex leader moved along the diagonal with "
            "uniform speed; with first-neighbour interaction (FNI) the boundary loses its "
            "convexity around the vertex, with second-neighbour interaction (SNI) it does not."
        ),
        figures=[
            Figure(
                panels_figure(panels, ncols=2),
                "Deformed 12x12 lattices at the stated time (reference grid in grey, leader "
                "red, convex hull of the boundary dashed orange).",
            ),
            Figure(
                vertex_zoom_figure(zooms, ncols=4),
                f"Zoom on the moved vertex: boundary polygon, its convex hull, and the largest "
                f"distance of a boundary point within {NEAR_RADIUS:g} a from the hull (red).",
            ),
        ],
        tables=[
            Table(
                "Convexity defect of the deformed boundary (units of a)",
                [
                    "scene",
                    "r",
                    "t",
                    "|u_vertex|",
                    "defect <= 1.5 a",
                    f"defect <= {NEAR_RADIUS:g} a",
                    "defect global",
                    "DEE",
                ],
                rows,
                note="'defect <= R': largest distance from the convex hull of the boundary "
                "points within R of the vertex's deformed position (exact along the polygon).",
            ),
            Table(
                f"Pulled vertex: defect within {NEAR_RADIUS:g} a over the pull (units of a)",
                ["t", "|u_vertex|", "FNI", "SNI", "FNI / SNI"],
                sweep,
                note=f"The same scenes stopped earlier: the FNI / SNI ratio stays between "
                f"{fmt(side['lo'])} and {fmt(side['hi'])} over these times"
                + (
                    ", on one side of the factor: the verdict does not hinge on the time chosen."
                    if side.holds
                    else ", across the factor: the verdict depends on the time chosen."
                ),
            ),
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={
            "pull FNI/SNI defect ratio": pull["ratio"],
            "push FNI/SNI defect ratio": push["ratio"],
        },
    )


@register_section(45, "Fig 4/5 (b): static vertex pull vs Cauchy and second gradient")
def fig5_static(ctx: ReportContext) -> Section:
    sf, ss = ctx.scene("fig5-static-fni"), ctx.scene("fig5-static-sni")
    cf, cs = ctx.compare(sf), ctx.compare(ss)
    a = sf.model.lattice.a
    U = scale(cf, sf)
    X = sf.model.x0()
    shapes: dict[str, tuple[np.ndarray, Any, str]] = {
        "FNI (discrete)": (grid(cf, cf.u_discrete), None, "fni"),
        "SNI (discrete)": (grid(cs, cs.u_discrete), None, "sni"),
    }
    fe_models = []
    for cmp in (cf, cs):
        for name in cmp.u_models:
            if name in ("cauchy", "second_gradient") and name not in fe_models:
                fe_models.append(name)
                shapes[MODEL_LABELS[name]] = (grid(cmp, cmp.u_models[name]), cmp, name)
    vtx_idx = leader_ranks(sf)[0]
    rows, zooms, panels, d = [], [], [], {}
    for label, (x, cmp, key) in shapes.items():
        vtx = x[vtx_idx]
        near, glob = defects(x, vtx, a)
        d[key] = near
        err = fe_error(cmp, key, "convexity_defect_near", vtx_idx)
        rows.append([label, near, glob, err])
        zooms.append(ZoomPanel(label, loop(x), vtx, NEAR_RADIUS * a, color=COLORS[key], unit=a))
        if cmp is None:
            panels.append(
                Panel(
                    label,
                    positions=x,
                    hull=True,
                    leaders=vtx[None],
                    reference=X,
                    shade=True,
                    unit=a,
                )
            )
        else:
            panels.append(
                Panel(
                    label,
                    field=fe_field(cmp, key),
                    hull=True,
                    outline=loop(x),
                    leaders=vtx[None],
                    unit=a,
                )
            )
    err_rows, _ = shape_error_rows(cf, cs, U, "fig5-static-fni and -sni")
    rule = static_pull_rule(d["fni"], d["sni"], d.get("cauchy"), d.get("second_gradient"))
    disc, cont = rule["discrete"], rule["continua"]
    text = (
        f"Rule: defect within {NEAR_RADIUS:g} a of the vertex > {DEFECT_FLOOR:g} a and >= "
        f"{CONVEXITY_FACTOR:g} x the second-order one. Discrete: FNI {fmt(d['fni'])} a vs SNI "
        f"{fmt(d['sni'])} a -> {_word(disc)}. Continua: Cauchy "
        f"{fmt(d.get('cauchy'))} a vs second gradient {fmt(d.get('second_gradient'))} a -> "
        f"{'not computed' if cont is None else _word(cont)}."
    )
    four_way = vertex_overlay_figure(
        zooms, title=f"within {1.3 * NEAR_RADIUS:g} a of the pulled vertex"
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 4 (a-d) and Fig 5: the Cauchy (first-gradient) continuum and the FNI "
            "lattice lose boundary convexity around a pulled vertex; the second-gradient "
            "continuum and the SNI lattice do not. Static counterpart, computed here: left and "
            "bottom fictitious frames held (clamped edges in FE), the vertex pulled and held, "
            "equilibrium."
        ),
        figures=[
            Figure(
                panels_figure(panels, ncols=2, share=True),
                "Equilibrium shapes on common axes and one colour scale of |u|: discrete FNI / "
                "SNI lattices (top) and the Cauchy / second-gradient FE solutions (bottom), "
                "convex hulls dashed, the largest defect of each boundary in red.",
            ),
            Figure(
                vertex_zoom_figure(zooms, ncols=4, same_window=True),
                f"Zoom on the pulled vertex (paper Fig 5): boundary through the lattice's boundary "
                f"nodes, convex hull, largest defect within {NEAR_RADIUS:g} a in red.",
                gallery="vertex-zoom-fig5",
            ),
            Figure(
                four_way,
                "The four boundaries of the zoom together: lattices solid, continua dotted, "
                "first order blue, second order orange; each one's largest defect drawn thick.",
            ),
        ],
        tables=[
            Table(
                "Convexity defect near the pulled vertex and globally (units of a)",
                ["shape", "defect near vertex", "defect global", "FE error est."],
                rows,
                note="FE shapes are the images of the lattice's boundary nodes under the FE "
                "displacement, so both sides are compared at the same material points.",
            ),
            Table(
                f"Shape errors relative to U = {fmt(U)} a",
                ["pair", "rms / U", "max / U", "Hausdorff / U", "FE error est. (rms)"],
                err_rows,
                note="Both lattices share the nodes and the load, so each is compared with both "
                "continua; the FE error estimate is |rms(level L) - rms(level L+1)| of the "
                "model against its own scene's lattice.",
            ),
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(sf, ss),
        summary={
            "FNI/SNI defect ratio": disc["ratio"],
            "Cauchy/SG defect ratio": ratio(d.get("cauchy", np.nan), d.get("second_gradient", 0)),
        },
    )
