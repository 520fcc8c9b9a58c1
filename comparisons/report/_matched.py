"""Report section: the Fig 4 (a) pull at speeds matched to each stencil's diffusivity.

A load spreads through the lattice at a rate set by the stencil's propagation
diffusivity ``D`` (SNI's ball spreads about 2.8 times as far per step as
FNI). Pulled at the same speed per step, a faster-spreading lattice has more
time to relax, so an FNI / SNI contrast in convexity at one speed may only say
which one relaxes faster. Here every reading is pulled the same distance at
the FNI speed times ``D / D_FNI`` (:func:`comparisons.studies.convexity_variants`,
its runs cached through the report's run cache), and the local measures at the
vertex are compared with those at equal speed.
"""

from __future__ import annotations

from typing import Any

from ..studies import PULL, VARIANTS, convexity_variants
from ._context import ReportContext, Section, Table, fmt, register_section
from ._rules import matched_speed_rule, variants_rule

__all__ = ["fig4_matched", "SPEED"]

#: FNI pull speed per step and axis of the comparison: the slow pull at which SNI looks
#: more convex than FNI at equal speed (the fast scene speed shows SNI less convex anyway).
SPEED = 0.001

_WORD = {True: "holds", False: "fails"}


def _runner(ctx: ReportContext) -> Any:
    return lambda scene: ctx.run(scene).positions


@register_section(42, "Fig 4 (a), matched speeds: FNI vs SNI pulled relative to their diffusivity")
def fig4_matched(ctx: ReportContext) -> Section:
    ctx.status("matched-speed pulls")
    rows = convexity_variants(speeds=(SPEED,), matched=SPEED, run=_runner(ctx))
    fni = rows[0]
    fe, fm = fni["dynamic"][SPEED], fni["matched"]
    table, survives, equal, matched = [], {}, {}, {}
    for r in rows:
        e, m = r["dynamic"][SPEED], r["matched"]
        d = r["diffusivity"] / fni["diffusivity"]
        cells = [r["label"], r["diffusivity"], d, SPEED, e["turn_min"], e["hull_defect"]]
        cells += [m["speed"], m["turn_min"], m["hull_defect"]]
        if r is fni:
            table.append([*cells, "—"])
            continue
        v = matched_speed_rule((fe, e), (fm, m))
        survives[r["label"]] = v
        equal[r["label"]], matched[r["label"]] = e, m
        table.append([*cells, "survives" if v.holds else "no" if v["equal_contrast"] else "none"])
    at_equal = variants_rule(fe, equal)
    at_matched = variants_rule(fm, matched)
    ball = survives["SNI ball"]
    kept = [k for k, v in survives.items() if v.holds]
    sentence = (
        f"At equal speed ({fmt(SPEED)} per step) FNI's local-hull defect is "
        f"{fmt(ball['equal_ratio'])} x that of SNI (ball); pulled at matched speed it is "
        f"{fmt(ball['matched_ratio'])} x: the FNI/SNI contrast "
        + (
            "survives at matched speed."
            if ball.holds
            else "does not survive at matched speed: it is a speed effect."
            if ball["equal_contrast"]
            else "is absent already at equal speed."
        )
    )
    text = (
        "Rule: the contrast is FNI less convex than the SNI reading at the vertex (a larger "
        "local-hull defect and a more negative smallest turn); it survives when it is there "
        "both at equal and at matched speed. The paper's claim at matched speeds is then "
        "judged by the Fig 4 (a) rule for FNI against every SNI reading. "
        + sentence
        + f" Readings whose contrast survives: {', '.join(kept) if kept else 'none'}. "
        + f"Claim at equal speed: {_WORD[at_equal.holds]}"
        + (f" ({', '.join(at_equal['passing'])})" if at_equal.holds else "")
        + f"; at matched speed: {_WORD[at_matched.holds]}"
        + (f" ({', '.join(at_matched['passing'])})." if at_matched.holds else ".")
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 4 (a): FNI loses convexity around a vertex moved with uniform speed, SNI "
            "does not. Does the contrast measured at one speed per step survive when every "
            "stencil is pulled at the same speed relative to how fast it spreads a load?"
        ),
        tables=[
            Table(
                f"Vertex pulled {PULL:g} a per axis along the diagonal: equal vs matched speed",
                ["reading", "D", "D / D_FNI", "v equal", "min turn equal / deg"]
                + ["local hull equal / a", "v matched", "min turn matched / deg"]
                + ["local hull matched / a", "contrast"],
                table,
                note="D: propagation diffusivity of the stencil (SNI's ball spreads a load "
                f"{fmt(rows[1]['diffusivity'] / fni['diffusivity'])} x as far per step as FNI). "
                "Matched speed: the FNI speed times D / D_FNI, so each lattice is pulled the "
                "same distance in proportionally fewer steps. 'contrast': survives / no (a "
                "speed effect) / none (no contrast at equal speed). " + sentence,
            )
        ],
        verdict=at_matched.holds,
        verdict_text=text,
        parameters=(
            "The Fig 4 (a) scene of each reading ("
            + ", ".join(v.dynamic for v in VARIANTS)
            + f") with the leader's velocity replaced, run until the vertex has moved "
            f"{PULL:g} a per axis, record final: "
            + "; ".join(
                f"{r['label']} at {fmt(SPEED)} (equal) and {fmt(r['matched']['speed'])} "
                f"(matched) per step, {round(PULL / SPEED)} and "
                f"{round(PULL / r['matched']['speed'])} steps"
                for r in rows
            )
            + "."
        ),
        summary={
            "FNI/SNI local-hull ratio, equal speed": ball["equal_ratio"],
            "FNI/SNI local-hull ratio, matched speed": ball["matched_ratio"],
        },
    )
