"""Report sections of paper Fig 4 and 5: a loaded vertex and the convexity of the boundary.

* Fig 4 (a): a vertex leader pulled or pushed along the diagonal, FNI vs every
  SNI reading, the local convexity at the vertex and its dependence on time;
* Fig 4 (a), matched speeds: the same pull at speeds proportional to each
  stencil's propagation diffusivity (:mod:`comparisons.report._matched`);
* Fig 4/5 (b): the static counterpart against the Cauchy and second-gradient
  continua, with the four-way zoom on the vertex.

Every convexity verdict is judged on the local measures at the vertex
(:mod:`comparisons.report._vertex`: turning angles at the boundary nodes 1-3
along both edges, local-hull defect); the hull defects within 3 a and over
the whole boundary stay as labelled extra columns. The figures draw the
tables' numbers, and the verdicts are the rules of
:mod:`comparisons.report._rules`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..figures import (
    COLORS,
    MODEL_LABELS,
    Panel,
    panels_figure,
    vertex_overlay_figure,
    vertex_zoom_figure,
)
from . import _matched  # noqa: F401  (registers the matched-speed section of Fig 4 (a))
from ._context import (
    NEAR_RADIUS,
    Figure,
    Recipe,
    ReportContext,
    Section,
    Table,
    fmt,
    register_section,
)
from ._prefetch import compare_job, register_jobs
from ._rules import (
    CONVEXITY_FACTOR,
    DEFECT_FLOOR,
    REFLEX_DEG,
    one_side_rule,
    static_pull_rule,
    variants_rule,
    vertex_pull_rule,
)
from ._shapes import (
    defects,
    fe_error,
    fe_field,
    grid,
    leader_positions,
    leader_ranks,
    scale,
    shape_error_rows,
)
from ._vertex import (
    LOCAL_COLUMNS,
    READINGS,
    local_cells,
    local_error,
    local_measures,
    local_zoom,
    reading_label,
)

__all__ = ["fig4_dynamic", "fig5_static", "RULE_TEXT"]

#: The convexity rule in words, as every Fig 4/5 section states it before its numbers.
RULE_TEXT = (
    f"A boundary loses local convexity at the vertex when it turns re-entrant by more than "
    f"{REFLEX_DEG:g} deg at one of the boundary nodes 1-3 from the vertex (along either edge) "
    f"and its local-hull defect (vertex and nodes 1-3 on each side) exceeds {DEFECT_FLOOR:g} a. "
    f"The claim holds for a pair when the first-order shape loses local convexity and the "
    f"second-order one does not turn re-entrant, or has at most 1/{CONVEXITY_FACTOR:g} of its "
    f"local-hull defect."
)

_WORD = {True: "holds", False: "fails"}
_SNI_COLORS = {"SNI ball": COLORS["sni"], "SNI ring": "#CC79A7", "SNI w2 < 0": "#009E73"}


def _color(label: str) -> str:
    return COLORS["fni"] if label == "FNI" else _SNI_COLORS.get(label, COLORS["sni"])


def _pair_text(name: str, v: Any) -> str:
    return (
        f"{name}: min turn {fmt(v['first_turn'])} vs {fmt(v['second_turn'])} deg, local hull "
        f"{fmt(v['first'])} a vs {fmt(v['second'])} a (ratio {fmt(v['ratio'])}) -> "
        f"{_WORD[v.holds]}."
    )


def _variants_text(rule: Any) -> str:
    passing = rule["passing"]
    which = ", ".join(passing) if passing else "none"
    return f"SNI readings that satisfy the claim against FNI: {which}."


def _variant_rows(fni: dict, readings: dict[str, tuple[dict, float]], rule: Any) -> list:
    rows = []
    for label, (m, d) in readings.items():
        v = rule["each"][label]
        rows.append([label, d, m["turn_min"], m["hull_defect"], v["ratio"], _WORD[v.holds]])
    return [["FNI", fni["D"], fni["m"]["turn_min"], fni["m"]["hull_defect"], 1.0, "—"], *rows]


_VARIANT_COLUMNS = ["reading", "D", "min turn / deg", "local hull / a", "FNI / reading", "claim"]
#: The hull defects of the whole boundary, kept as labelled extras beside the local measures.
_EXTRA = ["hull near (extra) / a", "hull global (extra) / a"]


@register_section(40, "Fig 4 (a): vertex pulled and pushed, FNI vs SNI")
def fig4_dynamic(ctx: ReportContext) -> Section:
    names = ["fig4-pull-fni", "fig4-pull-sni", "fig4-push-fni", "fig4-push-sni"]
    names += [dyn for dyn, _ in READINGS.values() if dyn not in names]
    scenes = [ctx.scene(n) for n in names]
    rows, panels, zooms, local, groups = [], [], [], {}, []
    for scene in scenes:
        rec = ctx.run(scene)
        x = rec.positions
        a = scene.model.lattice.a
        vtx = leader_positions(scene, x)[0]
        near, glob = defects(x, vtx, a)
        m = local_measures(x, leader_ranks(scene)[0], a)
        local[scene.name] = m
        label = reading_label(scene)
        action = "pulled" if "pull" in scene.name else "pushed"
        e = rec.energy[-1] if rec.energy is not None else None
        u = np.linalg.norm(x[-1, -1] - scene.model.x0()[-1, -1])
        rows.append([f"{label} {action}", rec.t, float(u), *local_cells(m), near, glob, e])
        if scene.name in names[:4]:
            panels.append(
                Panel(
                    title=f"{label}, vertex {action}, t = {rec.t}",
                    positions=x,
                    leaders=vtx[None],
                    hull=True,
                    reference=scene.model.x0(),
                    unit=a,
                )
            )
        zooms.append(
            local_zoom(
                f"{label} {action}",
                x,
                leader_ranks(scene)[0],
                a,
                _color(label),
                NEAR_RADIUS * a,
            )
        )
        groups.append(0 if action == "pulled" else 1)
    order = [0, 1] + list(range(4, len(zooms))) + [2, 3]  # pulled readings first, then pushed
    zooms, groups = [zooms[k] for k in order], [groups[k] for k in order]
    rule = vertex_pull_rule(
        (local["fig4-pull-fni"], local["fig4-pull-sni"]),
        (local["fig4-push-fni"], local["fig4-push-sni"]),
    )
    readings = {
        reading_label(sc): (local[sc.name], float(sc.model.lattice.stencil.diffusivity))
        for sc in scenes
        if "pull" in sc.name and sc.model.lattice.r > 1
    }
    fni_pull = {
        "m": local["fig4-pull-fni"],
        "D": float(scenes[0].model.lattice.stencil.diffusivity),
    }
    var_rule = variants_rule(fni_pull["m"], {k: m for k, (m, _) in readings.items()})
    sweep, verdicts = [], []  # is the verdict specific to the chosen time (amplitude)?
    sfni, ssni = scenes[0], scenes[1]
    for steps in sorted({max(1, sfni.run.steps // k) for k in (10, 4, 2, 1)}):
        mm = []
        for sc in (sfni, ssni):
            x = ctx.run(sc, steps=steps).positions
            mm.append(local_measures(x, leader_ranks(sc)[0], sc.model.lattice.a))
        verdicts.append(vertex_pull_rule((mm[0], mm[1]), (mm[0], mm[1]))["pull"])
        u = float(np.linalg.norm(sfni.model.leaders[0].motion.displacement(np.array([steps]))[0]))
        sweep.append([steps, u, mm[0]["turn_min"], mm[1]["turn_min"]])
        sweep[-1] += [mm[0]["hull_defect"], mm[1]["hull_defect"], _WORD[verdicts[-1].holds]]
    side = one_side_rule(verdicts)
    text = (
        f"Rule: {RULE_TEXT} Applied to FNI vs SNI (ball) at t = {sfni.run.steps}. "
        + _pair_text("Pulled", rule["pull"])
        + " "
        + _pair_text("Pushed", rule["push"])
        + " "
        + _variants_text(var_rule)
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
                Recipe(panels_figure, panels, ncols=2),
                "Deformed 12x12 lattices at the stated time (reference grid in grey, leader "
                "red, convex hull of the whole boundary dashed orange, its largest defect red).",
            ),
            Figure(
                Recipe(vertex_zoom_figure, zooms, ncols=3, groups=groups),
                "Zoom on the moved vertex, every SNI reading: the boundary nodes 1-3 on each side "
                "(squares) whose turning angles are measured, the smallest turn (cross), the "
                "local hull of the vertex and those nodes (dashed) and its defect (red); the "
                "pulled panels share one window, the pushed ones another, all one span.",
            ),
        ],
        tables=[
            Table(
                "Local convexity at the moved vertex",
                ["shape", "t", "|u_vertex| / a", *LOCAL_COLUMNS, *_EXTRA, "DEE"],
                rows,
                note="turn n: signed turning angle of the boundary at the n-th boundary node "
                "from the vertex, the smaller of the two edges (negative = re-entrant); local "
                "hull: convexity defect of the vertex and its nodes 1-3 on each side. Extra "
                "columns, not used by the rule: the hull defects, distances from the convex hull "
                f"of the whole boundary, within {NEAR_RADIUS:g} a of the vertex (near) and "
                "anywhere (global); they mostly measure the sag of a side. Scenes in the order "
                "of the parameter table.",
            ),
            Table(
                "Pulled vertex, every SNI reading against FNI (same scene, same speed)",
                _VARIANT_COLUMNS,
                _variant_rows(fni_pull, readings, var_rule),
                note="D: the stencil's propagation diffusivity (how far a load spreads per "
                "step); 'claim': the rule above for FNI against that reading. "
                + _variants_text(var_rule),
            ),
            Table(
                "Pulled vertex over the pull: FNI vs SNI (ball)",
                ["t", "|u_vertex| / a", "min turn FNI / deg", "min turn SNI / deg"]
                + ["local hull FNI / a", "local hull SNI / a", "claim"],
                sweep,
                note="The same scenes stopped earlier: the rule decides "
                + (
                    "alike at every time, so the verdict does not hinge on the time chosen."
                    if side.holds
                    else "differently over these times: the verdict depends on the time chosen."
                ),
            ),
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={
            "pull FNI/SNI local-hull ratio": rule["pull"]["ratio"],
            "push FNI/SNI local-hull ratio": rule["push"]["ratio"],
            "pull min turn FNI / SNI (deg)": f"{fmt(rule['pull']['first_turn'])} / "
            f"{fmt(rule['pull']['second_turn'])}",
        },
    )


def _static_shapes(ctx: ReportContext, cf: Any, cs: Any) -> dict[str, tuple[np.ndarray, Any, str]]:
    """Label -> (deformed node grid, owning comparison or None, colour key) of Fig 4/5 (b)."""
    shapes: dict[str, tuple[np.ndarray, Any, str]] = {
        "FNI (discrete)": (grid(cf, cf.u_discrete), None, "FNI"),
        "SNI ball (discrete)": (grid(cs, cs.u_discrete), None, "SNI ball"),
    }
    ss_name = cs.scene
    for label, (_, static) in READINGS.items():
        if static != ss_name:  # the ball's equilibrium is the comparison's own
            sc = ctx.scene(static)
            shapes[f"{label} (discrete)"] = (np.asarray(ctx.run(sc).positions), None, label)
    for cmp in (cf, cs):
        for name in cmp.u_models:
            if name in ("cauchy", "second_gradient") and MODEL_LABELS[name] not in shapes:
                shapes[MODEL_LABELS[name]] = (grid(cmp, cmp.u_models[name]), cmp, name)
    return shapes


# the second-gradient comparison (seconds cold) is solved ahead by the helper process
register_jobs("Fig 4/5 (b)", lambda ctx: [compare_job(ctx.scene("fig5-static-sni"))])


@register_section(45, "Fig 4/5 (b): static vertex pull vs Cauchy and second gradient")
def fig5_static(ctx: ReportContext) -> Section:
    sf, ss = ctx.scene("fig5-static-fni"), ctx.scene("fig5-static-sni")
    cf, cs = ctx.compare(sf), ctx.compare(ss)
    a = sf.model.lattice.a
    U = scale(cf, sf)
    X = sf.model.x0()
    vtx_idx = leader_ranks(sf)[0]
    rows, zooms, four, panels, local = [], [], [], [], {}
    for label, (x, cmp, key) in _static_shapes(ctx, cf, cs).items():
        vtx = x[vtx_idx]
        near, glob = defects(x, vtx, a)
        m = local_measures(x, vtx_idx, a)
        local[key] = m
        err = local_error(cmp, key, vtx_idx)
        near_err = fe_error(cmp, key, "convexity_defect_near", vtx_idx)
        rows.append([label, *local_cells(m), err, near, glob, near_err])
        color = COLORS[key] if cmp is not None else _color(key)
        zoom = local_zoom(label, x, vtx_idx, a, color, NEAR_RADIUS * a)
        zooms.append(zoom)
        if key in ("FNI", "SNI ball", "cauchy", "second_gradient"):
            four.append(zoom)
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
                        outline=zoom.loop,
                        leaders=vtx[None],
                        unit=a,
                    )
                )
    err_rows, _ = shape_error_rows(cf, cs, U, "fig5-static-fni and -sni")
    rule = static_pull_rule(
        local["FNI"], local["SNI ball"], local.get("cauchy"), local.get("second_gradient")
    )
    var_rule = variants_rule(local["FNI"], {k: local[k] for k in READINGS})
    disc, cont = rule["discrete"], rule["continua"]
    text = (
        f"Rule: {RULE_TEXT} "
        + _pair_text("Discrete, FNI vs SNI (ball)", disc)
        + " "
        + (
            "Continua: not computed."
            if cont is None
            else _pair_text("Continua, Cauchy vs second gradient", cont)
        )
        + " "
        + _variants_text(var_rule)
    )
    diffusivity = {
        label: float(ctx.scene(static).model.lattice.stencil.diffusivity)
        for label, (_, static) in READINGS.items()
    }
    fni_d = {"m": local["FNI"], "D": float(sf.model.lattice.stencil.diffusivity)}
    readings = {k: (local[k], diffusivity[k]) for k in READINGS}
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
                Recipe(panels_figure, panels, ncols=2, share=True),
                "Equilibrium shapes on common axes and one colour map and scale of |u|: discrete "
                "FNI / SNI lattices (top, their cells coloured like the FE fields) and the "
                "Cauchy / second-gradient FE solutions (bottom), convex hulls of the whole "
                "boundary dashed, their largest defect in red.",
            ),
            Figure(
                Recipe(vertex_zoom_figure, zooms, ncols=3, same_window=True),
                "Zoom on the pulled vertex (paper Fig 5), every shape in one window: boundary "
                "through the lattice's boundary nodes, nodes 1-3 on each side (squares), the "
                "smallest turn (cross), the local hull (dashed) and its defect (red).",
                gallery="vertex-zoom-fig5",
            ),
            Figure(
                Recipe(vertex_overlay_figure, four, title="local convexity at the pulled vertex"),
                "The four boundaries together, with the local measures the table prints: "
                "lattices solid, continua dotted, first order blue, second order orange.",
            ),
        ],
        tables=[
            Table(
                "Local convexity at the pulled vertex",
                ["shape", *LOCAL_COLUMNS, "FE error / a", *_EXTRA, "FE error near / a"],
                rows,
                note="FE shapes are the images of the lattice's boundary nodes under the FE "
                "displacement, so every shape is measured at the same material points. FE "
                "error estimates: the change of the local-hull defect (and of the near hull "
                "defect) between refinement levels L and L+1. Extra columns as in Fig 4 (a): "
                f"hull defects within {NEAR_RADIUS:g} a of the vertex (near) and anywhere "
                "(global), not used by the rule.",
            ),
            Table(
                "Every SNI reading against FNI (static pull)",
                _VARIANT_COLUMNS,
                _variant_rows(fni_d, readings, var_rule),
                note=_variants_text(var_rule),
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
        parameters=ctx.parameters(
            sf, ss, *(ctx.scene(s) for _, s in READINGS.values() if s != "fig5-static-sni")
        ),
        summary={
            "FNI/SNI local-hull ratio": disc["ratio"],
            "Cauchy/SG local-hull ratio": None if cont is None else cont["ratio"],
            "any SNI reading satisfies": var_rule.holds,
        },
    )
