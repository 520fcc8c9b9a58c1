"""Report section of paper Fig 8: opposed corners pulled apart, the lattice over the FE fields.

The FNI lattice is set over the Cauchy continuum and the SNI lattice over the
second-gradient one, on common axes and one colour scale; the shape errors at
the lattice nodes decide the verdict (:func:`comparisons.report._rules.overlay_rule`).
"""

from __future__ import annotations

import numpy as np

from ..figures import MODEL_LABELS, ErrorMap, errormap_figure, panels_figure
from ._context import Figure, Recipe, ReportContext, Section, Table, fmt, register_section
from ._prefetch import compare_job, register_jobs
from ._rules import SHAPE_RMS_OK, overlay_rule
from ._shapes import fe_panel, lattice_kind, leader_positions, scale, shape_error_rows

__all__ = ["fig8_overlay"]


# the second-gradient comparison (seconds cold) is solved ahead by the helper process
register_jobs("Fig 8", lambda ctx: [compare_job(ctx.scene("fig8-sni"))])


@register_section(80, "Fig 8: opposed corners pulled apart, lattice over FE")
def fig8_overlay(ctx: ReportContext) -> Section:
    sf, ss = ctx.scene("fig8-fni"), ctx.scene("fig8-sni")
    cf, cs = ctx.compare(sf), ctx.compare(ss)
    U = scale(cf, sf)
    match = {"fig8-fni": "cauchy", "fig8-sni": "second_gradient"}
    panels, rows = [], []
    for scene, cmp in ((sf, cf), (ss, cs)):
        kind = lattice_kind(scene.model.lattice.r)
        m = match[scene.name]
        if m in cmp.u_models:
            panels.append(fe_panel(f"{kind} on {MODEL_LABELS[m]}", scene, cmp, m))
    shape_rows, best = shape_error_rows(cf, cs, U, "fig8-fni and fig8-sni")
    emap = Recipe(errormap_figure, _error_maps(sf, cf, cs, U), ncols=3)
    rows.extend(shape_rows)
    rule = overlay_rule(best)
    fig = Recipe(panels_figure, panels, ncols=2, share=True)
    closest = rule["closest"]
    text = (
        f"Rule: the matching continuum reproduces the discrete equilibrium with rms / U < "
        f"{SHAPE_RMS_OK:g}. FNI vs Cauchy {fmt(rule['fni'])}, SNI vs second "
        f"gradient {fmt(rule['sni'])}. Closest continuum by rms: FNI "
        f"{MODEL_LABELS[closest['FNI']]}, SNI {MODEL_LABELS[closest['SNI']]}."
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 8: superposed on FE simulations with a similar external action, the FNI "
            "lattice follows the first-gradient (Cauchy) continuum and the SNI lattice the "
            "second-gradient continuum. Measured here as shape errors at the lattice nodes."
        ),
        figures=[
            Figure(
                fig,
                "Discrete equilibria (dots and bonds) over the FE displacement field drawn on the "
                "deformed FE domain, coloured by |u| (one scale; the mesh edges are not drawn), "
                "left FNI on Cauchy, right SNI on second gradient, on common axes; leaders red.",
                gallery="overlay-fig8",
            ),
            Figure(
                emap,
                "Where the shapes differ: |u_D - u_C| / U at every lattice node (reference "
                "positions), each lattice against each continuum at the scene's parameters, one "
                "colour scale; leaders red. The identified continua follow in the next section.",
            ),
        ],
        tables=[
            Table(
                f"Shape errors at the lattice nodes, relative to U = {fmt(U)} a",
                ["pair", "rms / U", "max / U", "Hausdorff / U", "FE error est. (rms)"],
                rows,
                note="Hausdorff: between the deformed boundary polylines of the same boundary "
                "nodes (the same material points on both sides). Both lattices share nodes and "
                "load, so each is compared with every continuum; FE error estimate = "
                "|rms(L) - rms(L+1)| against the model's "
                "own scene's lattice.",
            )
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(sf, ss),
        summary={
            "FNI vs Cauchy rms/U": best.get(("FNI", "cauchy")),
            "SNI vs SG rms/U": best.get(("SNI", "second_gradient")),
        },
    )


def _error_maps(scene, cf, cs, U: float) -> list[ErrorMap]:
    """Both lattices against every model either comparison solved (same nodes and load)."""
    owners = {name: cmp for cmp in (cf, cs) for name in cmp.u_models}
    lead = leader_positions(scene, scene.model.x0())
    maps = []
    for kind, dcmp in (("FNI", cf), ("SNI", cs)):
        for name in ("cauchy", "second_gradient", "homogenized"):
            if name in owners:
                m = ErrorMap.from_fields(
                    f"{kind} vs {MODEL_LABELS[name]}",
                    dcmp.points,
                    dcmp.u_discrete,
                    owners[name].u_models[name],
                    U,
                    lead,
                )
                m = ErrorMap(
                    f"{m.title}\nrms/U {np.sqrt(np.mean(m.error**2)):.3g}",
                    m.points,
                    m.error,
                    m.leaders,
                )
                maps.append(m)
    return maps
