"""The report's sections for the deformation rows of the catalogue (SPEC 6, Fig 4-12, Appendix).

Each builder reads shipped scenes, runs them through :class:`ReportContext`
(cached), computes the metrics of SPEC 5 with :mod:`comparisons.engine._metrics`, draws
the figures of :mod:`comparisons.figures._plots`, and returns a :class:`Section` with a
verdict decided by a rule stated in its text. Registered on import (see the
hook described in :mod:`comparisons.report`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..engine import RunRecord, cached_run
from ..engine import _metrics as M
from ..figures import COLORS, MODEL_LABELS
from ..figures import _plots as P
from ._context import (
    CONVEXITY_FACTOR,
    DEFECT_FLOOR,
    NEAR_RADIUS,
    Figure,
    ReportContext,
    Section,
    Table,
    fmt,
    register_section,
)

#: Energy ratio below which a relaxation counts as complete (DEE -> 0).
RELAXED = 1e-8
#: The stretched-exponential fit uses E(t)/E(0) down to this floor (below: round-off tail).
FIT_FLOOR = 1e-6
#: "Not instantly": the DEE needs more than this many steps after release to drop to 1 %.
NOT_INSTANT_STEPS = 5
#: Fig 7: configurations differ if some element differs by more than this (units of a).
DIFFERENT = 1e-3
#: Fig 8: the matching continuum reproduces the discrete shape if rms / U is below this.
SHAPE_RMS_OK = 0.1
#: Pseudo-leader independence: limits agree up to a translation within this (units of a).
INDEPENDENT = 1e-6
#: Paper values of the fit (Fig 11).
PAPER_FIT = (-0.5912, 0.5155)


# ------------------------------------------------------------------ helpers


def _leader_ranks(scene: Any) -> list[tuple[int, ...]]:
    """True element indices of the scene's leader groups (fictitious ones left out)."""
    lat = scene.model.lattice
    out = []
    for g in scene.model.leaders:
        for k in g.indices:
            if lat.is_true(k):
                out.append(tuple(k))
    return out


def _leader_positions(scene: Any, x: np.ndarray) -> np.ndarray:
    """Current positions of the true leaders, ``(k, 2)``."""
    idx = _leader_ranks(scene)
    return np.array([x[k] for k in idx]).reshape(-1, 2)


def _final_displacement(scene: Any) -> float:
    """``U``: the largest final leader displacement magnitude (units of a)."""
    best = 0.0
    for g in scene.model.leaders:
        m = g.motion
        t_end = m.end_time if np.isfinite(m.end_time) else float(scene.run.steps or 0)
        best = max(best, float(np.linalg.norm(m.displacement(np.array([t_end]))[0])))
    return best


def _scale(cmp: Any, scene: Any) -> float:
    """``U`` as the comparison engine used it (``metrics["U"]``), else from the leaders."""
    U = (getattr(cmp, "metrics", None) or {}).get("U")
    return float(U) if U else _final_displacement(scene)


def _loop(x: np.ndarray) -> np.ndarray:
    """Deformed boundary polygon of a 2D lattice state ``(nx, ny, 2)`` -> ``(m, 2)``."""
    return x.reshape(-1, 2)[M.boundary_loop(x.shape[:2])]


def _defects(x: np.ndarray, vertex: np.ndarray, a: float) -> tuple[float, float]:
    """Convexity defect (units of a) within NEAR_RADIUS of ``vertex`` and globally."""
    loop = _loop(x)
    near = M.convexity_defect(loop, centre=vertex, radius=NEAR_RADIUS * a, unit=a)
    return near, M.convexity_defect(loop, unit=a)


def _convexity_rule(d_first: float, d_second: float) -> bool:
    """The paper's claim as a rule: the first-order shape loses convexity, the other much less."""
    return d_first > DEFECT_FLOOR and d_first >= CONVEXITY_FACTOR * d_second


def _ratio(a: float, b: float) -> float:
    return float(a / b) if b > 0 else float("inf")


def _fe_field(ctx: ReportContext, cmp: Any, name: str) -> P.FEField:
    """Display field of a model: its FE mesh and vertex values (``Comparison.fe``).

    Falls back to the lattice nodes' triangulation if the comparison kept no mesh.
    """
    fe = (getattr(cmp, "fe", None) or {}).get(name)
    if fe is not None and getattr(fe, "mesh_points", None) is not None:
        return P.FEField(fe.mesh_points, fe.mesh_triangles, fe.mesh_u, label=name)
    return P.FEField.from_grid(cmp.points, cmp.u_models[name], label=name)


def _fe_error(cmp: Any, name: str, metric: str, vertex: tuple[int, ...] | None = None):
    """The FE discretisation error estimate of a metric (``Comparison.metrics``), if any.

    ``metric`` is a key of ``metrics["models"][name]["error"]`` (``rms``, ``max``,
    ``hausdorff``, ``convexity_defect``, ``convexity_defect_near`` with ``vertex``).
    """
    if cmp is None:
        return None
    err = ((getattr(cmp, "metrics", None) or {}).get("models", {}).get(name, {})).get("error")
    if not isinstance(err, dict) or metric not in err:
        return None
    v = err[metric]
    if isinstance(v, dict):
        key = ",".join(str(int(c)) for c in vertex) if vertex is not None else None
        v = v.get(key) if key is not None else None
    return None if v is None else float(v)


def _shape_error_rows(cf: Any, cs: Any, U: float, pair: str) -> tuple[list[list[Any]], dict]:
    """Shape errors of the FNI (``cf``) and SNI (``cs``) lattices against every continuum.

    Each lattice is compared with every model either comparison solved (the two
    scenes share nodes and load). Returns the table rows (rms, max, boundary
    Hausdorff, all / U, and the FE error estimate of the rms) and
    ``{(lattice, model): rms}``.
    """
    pts = np.asarray(cf.points)
    if not np.array_equal(pts, np.asarray(cs.points)):
        raise ValueError(f"{pair} must share the lattice nodes")
    loop = M.boundary_loop(P.grid_shape(pts))
    owners = {name: cmp for cmp in (cf, cs) for name in cmp.u_models}
    rows, rms = [], {}
    for kind, dcmp in (("FNI", cf), ("SNI", cs)):
        ud = np.asarray(dcmp.u_discrete)
        for name, owner in owners.items():
            u = np.asarray(owner.u_models[name])
            rms[(kind, name)] = M.rms_error(ud, u, U)
            rows.append(
                [
                    f"{kind} vs {MODEL_LABELS.get(name, name)}",
                    rms[(kind, name)],
                    M.max_error(ud, u, U),
                    M.hausdorff(pts[loop] + ud[loop], pts[loop] + u[loop]) / U,
                    _fe_error(owner, name, "rms"),
                ]
            )
    return rows, rms


def _grid(cmp: Any, u: np.ndarray) -> np.ndarray:
    pts = np.asarray(cmp.points, dtype=float)
    shape = P.grid_shape(pts)
    return (pts + np.asarray(u, dtype=float)).reshape(*shape, 2)


# ------------------------------------------------------------ Fig 4 (a)


@register_section(40, "Fig 4 (a): vertex pulled and pushed, FNI vs SNI")
def fig4_dynamic(ctx: ReportContext) -> Section:
    names = ["fig4-pull-fni", "fig4-pull-sni", "fig4-push-fni", "fig4-push-sni"]
    scenes = [ctx.scene(n) for n in names]
    rows, panels, zooms, d = [], [], [], {}
    for scene in scenes:
        rec = ctx.run(scene)
        x = rec.positions
        a = scene.model.lattice.a
        vtx = _leader_positions(scene, x)[0]
        near, glob = _defects(x, vtx, a)
        local = M.convexity_defect(_loop(x), centre=vtx, radius=1.5 * a, unit=a)
        d[scene.name] = near
        e = rec.energy[-1] if rec.energy is not None else None
        r = scene.model.lattice.r
        kind = "FNI" if r == 1 else "SNI" if r == 2 else f"r = {r}"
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
            P.Panel(
                title=f"{kind}, vertex {action}, t = {rec.t}",
                positions=x,
                leaders=vtx[None],
                hull=True,
                reference=scene.model.x0(),
            )
        )
        zooms.append(
            P.ZoomPanel(
                f"{kind} {action}",
                _loop(x),
                vtx,
                radius=NEAR_RADIUS * a,
                color=COLORS["fni" if r == 1 else "sni"],
                defect=near,
            )
        )
    pull = _convexity_rule(d["fig4-pull-fni"], d["fig4-pull-sni"])
    push = _convexity_rule(d["fig4-push-fni"], d["fig4-push-sni"])
    verdict = pull and push
    sweep = []  # is the verdict specific to the chosen time (amplitude)?
    sfni, ssni = scenes[0], scenes[1]
    for steps in sorted({max(1, sfni.run.steps // k) for k in (10, 4, 2, 1)}):
        dd = []
        for sc in (sfni, ssni):
            x = ctx.run(sc, steps=steps).positions
            dd.append(_defects(x, _leader_positions(sc, x)[0], sc.model.lattice.a)[0])
        u = float(np.linalg.norm(sfni.model.leaders[0].motion.displacement(np.array([steps]))[0]))
        sweep.append([steps, u, dd[0], dd[1], _ratio(dd[0], dd[1])])
    lo, hi = min(r[4] for r in sweep), max(r[4] for r in sweep)
    text = (
        f"Rule: the FNI defect within {NEAR_RADIUS:g} a of the vertex exceeds {DEFECT_FLOOR:g} a "
        f"and is at least {CONVEXITY_FACTOR:g} x the SNI defect. Pulled: FNI "
        f"{fmt(d['fig4-pull-fni'])} a vs SNI {fmt(d['fig4-pull-sni'])} a (ratio "
        f"{fmt(_ratio(d['fig4-pull-fni'], d['fig4-pull-sni']))}) -> "
        f"{'holds' if pull else 'fails'}. Pushed: FNI {fmt(d['fig4-push-fni'])} a vs SNI "
        f"{fmt(d['fig4-push-sni'])} a (ratio "
        f"{fmt(_ratio(d['fig4-push-fni'], d['fig4-push-sni']))}) -> "
        f"{'holds' if push else 'fails'}."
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
                P.panels_figure(panels, ncols=2),
                "Deformed 12x12 lattices at the stated time (reference grid in grey, leader "
                "red, convex hull of the boundary dashed orange).",
            ),
            Figure(
                P.vertex_zoom_figure(zooms, ncols=4),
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
                f"{fmt(lo)} and {fmt(hi)} over these times"
                + (
                    ", on one side of the factor: the verdict does not hinge on the time chosen."
                    if (hi < CONVEXITY_FACTOR or lo >= CONVEXITY_FACTOR)
                    else ", across the factor: the verdict depends on the time chosen."
                ),
            ),
        ],
        verdict=verdict,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={
            "pull FNI/SNI defect ratio": _ratio(d["fig4-pull-fni"], d["fig4-pull-sni"]),
            "push FNI/SNI defect ratio": _ratio(d["fig4-push-fni"], d["fig4-push-sni"]),
        },
    )


# ------------------------------------------------------------ Fig 4/5 (b)


@register_section(45, "Fig 4/5 (b): static vertex pull vs Cauchy and second gradient")
def fig5_static(ctx: ReportContext) -> Section:
    sf, ss = ctx.scene("fig5-static-fni"), ctx.scene("fig5-static-sni")
    cf, cs = ctx.compare(sf), ctx.compare(ss)
    a = sf.model.lattice.a
    U = _scale(cf, sf)
    shapes: dict[str, tuple[np.ndarray, Any, str]] = {
        "FNI (discrete)": (_grid(cf, cf.u_discrete), None, "fni"),
        "SNI (discrete)": (_grid(cs, cs.u_discrete), None, "sni"),
    }
    fe_models = []
    for cmp in (cf, cs):
        for name in cmp.u_models:
            if name in ("cauchy", "second_gradient") and name not in fe_models:
                fe_models.append(name)
                shapes[MODEL_LABELS[name]] = (_grid(cmp, cmp.u_models[name]), cmp, name)
    vtx_idx = _leader_ranks(sf)[0]
    rows, zooms, panels, d = [], [], [], {}
    for label, (x, cmp, key) in shapes.items():
        vtx = x[vtx_idx]
        near, glob = _defects(x, vtx, a)
        d[key] = near
        err = _fe_error(cmp, key, "convexity_defect_near", vtx_idx)
        rows.append([label, near, glob, err])
        zooms.append(
            P.ZoomPanel(label, _loop(x), vtx, NEAR_RADIUS * a, color=COLORS.get(key), defect=near)
        )
        if cmp is None:
            panels.append(P.Panel(label, positions=x, hull=True, leaders=vtx[None]))
        else:
            panels.append(P.Panel(label, field=_fe_field(ctx, cmp, key), hull=True))
    err_rows, _ = _shape_error_rows(cf, cs, U, "fig5-static-fni and -sni")
    disc_ok = _convexity_rule(d["fni"], d["sni"])
    cont_ok = None
    if "cauchy" in d and "second_gradient" in d:
        cont_ok = _convexity_rule(d["cauchy"], d["second_gradient"])
    verdict = disc_ok and bool(cont_ok)
    text = (
        f"Rule: defect within {NEAR_RADIUS:g} a of the vertex > {DEFECT_FLOOR:g} a and >= "
        f"{CONVEXITY_FACTOR:g} x the second-order one. Discrete: FNI {fmt(d['fni'])} a vs SNI "
        f"{fmt(d['sni'])} a -> {'holds' if disc_ok else 'fails'}. Continua: Cauchy "
        f"{fmt(d.get('cauchy'))} a vs second gradient {fmt(d.get('second_gradient'))} a -> "
        f"{'holds' if cont_ok else 'fails' if cont_ok is False else 'not computed'}."
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 4 (a-d) and Fig 5: the Cauchy (first-gradient) continuum and the FNI "
            "lattice lose boundary convexity around a pulled vertex; the second-gradient "
            "continuum and the SNI lattice do not. Static counterpart (SPEC 6 b): left and bottom "
            "fictitious frames held (clamped edges in FE), the vertex pulled and held, "
            "equilibrium."
        ),
        figures=[
            Figure(
                P.panels_figure(panels, ncols=2),
                "Equilibrium shapes: discrete FNI / SNI lattices (top) and the Cauchy / second-"
                "gradient FE solutions (bottom, coloured by |u|), convex hulls dashed.",
            ),
            Figure(
                P.vertex_zoom_figure(zooms, ncols=4),
                f"Zoom on the pulled vertex (paper Fig 5): boundary through the lattice's boundary "
                f"nodes, convex hull, largest defect within {NEAR_RADIUS:g} a in red.",
                gallery="vertex-zoom-fig5",
            ),
        ],
        tables=[
            Table(
                "Convexity defect near the pulled vertex and globally (units of a)",
                ["shape", "defect near vertex", "defect global", "FE error est."],
                rows,
                note="FE shapes are the images of the lattice's boundary nodes under the FE "
                "displacement (SPEC 5: same material points on both sides).",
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
        verdict=verdict,
        verdict_text=text,
        parameters=ctx.parameters(sf, ss),
        summary={
            "FNI/SNI defect ratio": _ratio(d["fni"], d["sni"]),
            "Cauchy/SG defect ratio": _ratio(d.get("cauchy", np.nan), d.get("second_gradient", 0)),
        },
    )


# ------------------------------------------------------------------ Fig 6


@register_section(60, "Fig 6: released vertex, return to the undeformed shape")
def fig6_release(ctx: ReportContext) -> Section:
    scene = ctx.scene("fig6-release")
    every = 5
    rec = ctx.run(scene, record=("energy", "trajectory"), every=every)
    release = next(g.release for g in scene.model.leaders if g.release is not None)
    E = rec.energy
    t = np.arange(len(E))
    e_rel = float(E[release])
    after = np.flatnonzero((t > release) & (E <= 1e-2 * e_rel))
    t_1pc = int(after[0] - release) if len(after) else None
    x, X = rec.positions, scene.model.x0()
    u = (x - X).reshape(-1, 2)
    shape_dev = float(np.max(np.linalg.norm(u - u.mean(0), axis=1)))
    ratio = float(E[-1] / e_rel) if e_rel > 0 else float("nan")
    returns = ratio < RELAXED and shape_dev < 1e-3 * scene.model.lattice.a
    gradual = t_1pc is not None and t_1pc > NOT_INSTANT_STEPS
    steps = rec.trajectory_steps
    want = [0, release, release + 30, int(steps[-1])]
    pick = [int(np.argmin(np.abs(steps - w))) for w in want]
    vidx = _leader_ranks(scene)[0]
    lead = [rec.trajectory[k][vidx][None] if steps[k] <= release else None for k in pick]
    snaps = P.snapshots_figure(
        rec.trajectory[pick], steps[pick], ncols=4, reference=X, leaders=lead
    )
    efig = P.energy_figure(
        [P.Series("DEE", t.astype(float), E, markers={"release": release})], normalise=False
    )
    text = (
        f"Rule: E(end)/E(release) < {RELAXED:g} and the final shape equals the reference up to "
        f"a translation within 1e-3 a (returns), and the DEE needs more than "
        f"{NOT_INSTANT_STEPS} steps after the release to fall to 1 % (not instantly). Measured: "
        f"E(end)/E(release) = {fmt(ratio)}, shape deviation {fmt(shape_dev)} a, "
        f"1 % after {t_1pc} steps."
    )
    return Section(
        title="",
        claim=(
            "Paper Fig 6: a vertex pulled and then released (t = 150) makes the body return to "
            "its original configuration, as an elastic body would, but not instantaneously "
            "(an inertia-like delay, asymptotic convergence)."
        ),
        figures=[
            Figure(
                snaps,
                "Snapshots: start, release, 30 steps later, end (leader red while prescribed, "
                "reference grid grey).",
            ),
            Figure(efig, "DEE history; the leader is released at the dotted line."),
        ],
        tables=[
            Table(
                "Release",
                [
                    "release step",
                    "E(release)",
                    "E(end)",
                    "E(end)/E(release)",
                    "steps to 1 %",
                    "shape deviation / a",
                ],
                [[release, e_rel, E[-1], ratio, t_1pc, shape_dev]],
                note="Shape deviation: max |u_k - mean(u)| over all elements at the end "
                "(the released body may have translated).",
            )
        ],
        verdict=returns and gradual,
        verdict_text=text,
        parameters=ctx.parameters(scene),
        summary={"E(end)/E(release)": ratio, "steps to 1 %": t_1pc},
    )


# ------------------------------------------------------------------ Fig 7


@register_section(70, "Fig 7: same displacement, fast vs slow (rate dependence)")
def fig7_rate(ctx: ReportContext) -> Section:
    sa, sb = ctx.scene("fig7a-fast"), ctx.scene("fig7b-slow")
    ra, rb = ctx.run(sa), ctx.run(sb)
    xa, xb = ra.positions, rb.positions
    la, lb = _leader_positions(sa, xa)[0], _leader_positions(sb, xb)[0]
    diff = np.linalg.norm(xa - xb, axis=-1)
    dmax = float(diff.max())
    ea = ra.energy[-1] if ra.energy is not None else None
    eb = rb.energy[-1] if rb.energy is not None else None
    fig = P.lattices_figure(
        {f"fast: speed 1, {ra.t} steps": xa, f"slow: speed 0.001, {rb.t} steps": xb},
        reference=sa.model.x0(),
    )
    differ = dmax > DIFFERENT
    return Section(
        title="",
        claim=(
            "Paper Fig 7: the same leader displacement imposed fast (speed 1 for 10 steps) or "
            "slowly (speed 0.001 for 10000 steps) gives clearly different configurations: the "
            "model is nonlinear in (depends on the rate of) the imposed action."
        ),
        figures=[
            Figure(fig, "Final configurations of the fast and the slow run (reference grey).")
        ],
        tables=[
            Table(
                "Fast vs slow",
                ["run", "steps", "leader position", "DEE at end"],
                [
                    [sa.name, ra.t, f"({la[0]:.4f}, {la[1]:.4f})", ea],
                    [sb.name, rb.t, f"({lb[0]:.4f}, {lb[1]:.4f})", eb],
                ],
                note=f"max |x_fast - x_slow| = {fmt(dmax)} a, mean {fmt(float(diff.mean()))} a.",
            )
        ],
        verdict=differ,
        verdict_text=(
            f"Rule: with the leaders at the same place ({fmt(float(np.linalg.norm(la - lb)))} a "
            f"apart), some element differs by more than {DIFFERENT:g} a. Measured max difference "
            f"{fmt(dmax)} a -> {'holds' if differ else 'fails'}."
        ),
        parameters=ctx.parameters(sa, sb),
        summary={"max |x_fast - x_slow| / a": dmax},
    )


# ------------------------------------------------------------------ Fig 8


@register_section(80, "Fig 8: opposed corners pulled apart, lattice over FE")
def fig8_overlay(ctx: ReportContext) -> Section:
    sf, ss = ctx.scene("fig8-fni"), ctx.scene("fig8-sni")
    cf, cs = ctx.compare(sf), ctx.compare(ss)
    U = _scale(cf, sf)
    match = {"fig8-fni": "cauchy", "fig8-sni": "second_gradient"}
    panels, rows = [], []
    for scene, cmp in ((sf, cf), (ss, cs)):
        xd = _grid(cmp, cmp.u_discrete)
        kind = "FNI" if scene.model.lattice.r == 1 else "SNI"
        m = match[scene.name]
        if m in cmp.u_models:
            panels.append(
                P.Panel(
                    f"{kind} on {MODEL_LABELS[m]}",
                    positions=xd,
                    field=_fe_field(ctx, cmp, m),
                    leaders=_leader_positions(scene, xd),
                )
            )
    shape_rows, best = _shape_error_rows(cf, cs, U, "fig8-fni and fig8-sni")
    rows.extend(shape_rows)
    ok_f = best.get(("FNI", "cauchy"), np.inf) < SHAPE_RMS_OK
    ok_s = best.get(("SNI", "second_gradient"), np.inf) < SHAPE_RMS_OK
    fig = P.panels_figure(panels, ncols=2)
    closest = {
        kind: min((v, n) for (k, n), v in best.items() if k == kind)[1] for kind in ("FNI", "SNI")
    }
    text = (
        f"Rule: the matching continuum reproduces the discrete equilibrium with rms / U < "
        f"{SHAPE_RMS_OK:g}. FNI vs Cauchy {fmt(best.get(('FNI', 'cauchy')))}, SNI vs second "
        f"gradient {fmt(best.get(('SNI', 'second_gradient')))}. Closest continuum by rms: FNI "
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
                "Discrete equilibria (dots and bonds) over the deformed FE meshes coloured by |u| "
                "(left FNI on Cauchy, right SNI on second gradient); leaders red.",
                gallery="overlay-fig8",
            )
        ],
        tables=[
            Table(
                f"Shape errors at the lattice nodes, relative to U = {fmt(U)} a",
                ["pair", "rms / U", "max / U", "Hausdorff / U", "FE error est. (rms)"],
                rows,
                note="Hausdorff: between the deformed boundary polylines of the same boundary "
                "nodes (SPEC 5). Both lattices share nodes and load, so each is compared with "
                "every continuum; FE error estimate = |rms(L) - rms(L+1)| against the model's "
                "own scene's lattice.",
            )
        ],
        verdict=ok_f and ok_s,
        verdict_text=text,
        parameters=ctx.parameters(sf, ss),
        summary={
            "FNI vs Cauchy rms/U": best.get(("FNI", "cauchy")),
            "SNI vs SG rms/U": best.get(("SNI", "second_gradient")),
        },
    )


# -------------------------------------------------------------- Fig 9-12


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
        fit = M.fit_stretched_exponential(t, E, floor=FIT_FLOOR)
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
            P.Series(scene.name, t, E, fit=(fit.a, fit.b), fit_range=(0.0, float(window.max())))
        )
    r9 = recs["fig9-spontaneous"]
    steps = r9.trajectory_steps
    pick = np.unique(np.linspace(0, len(steps) - 1, 4).round().astype(int))
    pick = [int(np.argmin(np.abs(steps - s))) for s in (0, 5, 20, steps[-1])]
    snaps = P.snapshots_figure(r9.trajectory[pick], steps[pick], ncols=4)
    efig = P.energy_figure(
        series[:2], title="Fig 9-11: DEE decay, stretched-exponential fits", xlog=True
    )
    sev = recs["fig12-spontaneous-severe"]
    E12 = sev.energy
    efig12 = P.energy_figure(
        [P.Series("fig12-spontaneous-severe", np.arange(len(E12), dtype=float), E12)],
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
    decays = all(r[2] < RELAXED for r in rows)
    good_fit = all(fits[n].residual < 0.5 for n in names[:2])
    rise12, at12 = _increase(E12)
    non_mono = rise12 > 1e-9
    a9, b9 = fits["fig9-spontaneous"].a, fits["fig9-spontaneous"].b
    text = (
        f"Rule: every DEE falls below {RELAXED:g} E(0); the stretched exponential fits the "
        f"fig9/fig10 decays with an rms misfit of log(E/E0) below 0.5 (fit window: E/E0 > "
        f"{FIT_FLOOR:g}); the severe start (fig12) shows a rise of the DEE (> 1e-9 E(0)). "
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
            Figure(snaps, "fig9-spontaneous: the lattice during the relaxation (paper Fig 9 a-d)."),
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
        verdict=decays and good_fit and non_mono,
        verdict_text=text,
        parameters=ctx.parameters(*scenes),
        summary={"fig9 a": a9, "fig9 b": b9, "fig12 max rise/E0": rise12},
    )


# ------------------------------------------------------------ Appendix


def _limit(ctx: ReportContext, scene: Any, pl: tuple[int, ...]) -> np.ndarray:
    import dataclasses

    model = dataclasses.replace(scene.model, pseudo_leaders=(pl,))
    rec = ctx.run(scene, model=model, until_equilibrium=True, tol=1e-13, record=("final",))
    x = rec.positions.reshape(-1, rec.positions.shape[-1])
    return x - x.mean(axis=0)


def _virtual_energies(ctx: ReportContext, scene: Any, steps: int) -> np.ndarray:
    """DEE of ``C^0`` and of every virtual configuration of ``steps`` steps (numpy oracle).

    The oracle (:mod:`discrete.oracle`, a plain implementation independent of the
    compiled kernel) calls its hook after ``V_0``, after every frame and after the
    fictitious update; the DEE of the true elements is taken at each call.
    """
    from discrete.oracle import oracle_dee, oracle_run

    lat = scene.model.lattice
    r, a_b = lat.r, lat.a_b
    inner = tuple(slice(r, r + n) for n in lat.shape)

    def compute() -> RunRecord:
        t0 = time.perf_counter()
        out = [oracle_dee(scene.model.x0(), a_b)]
        res = oracle_run(scene.model, steps, hook=lambda x: out.append(oracle_dee(x[inner], a_b)))
        return RunRecord(
            positions=res["positions"],
            t=steps,
            energy=np.asarray(out),
            seconds=time.perf_counter() - t0,
        )

    rec = cached_run(
        scene.model,
        compute,
        use_cache=ctx.config.use_cache,
        root=ctx.cache_dir,
        oracle_virtual_dee=steps,
    )
    return rec.energy


def _rises(e: np.ndarray) -> tuple[float, int, int]:
    """Largest rise relative to ``e[0]``, number of rising virtual steps, number of steps."""
    d = np.diff(e)
    tol = 1e-13 * e[0]
    return float(d.max() / e[0]), int(np.count_nonzero(d > tol)), len(d)


@register_section(200, "Appendix: 1D monotone DEE and pseudo-leader independence")
def appendix(ctx: ReportContext) -> Section:
    chain = ctx.scene("appendix-1d-chain")
    rec = ctx.run(chain, record=("energy",))
    E = rec.energy
    rise = float(np.max(np.diff(E)) / E[0]) if len(E) > 1 else 0.0
    vsteps = 200 if not ctx.config.tiny else 60
    vrise, vcount, vtotal = _rises(_virtual_energies(ctx, chain, vsteps))
    n = chain.model.lattice.shape[0]
    pls1 = sorted({(0,), (n // 3,), (n // 2,), (n - 1,)})
    lim1 = [_limit(ctx, chain, p) for p in pls1]
    dev1 = max(float(np.max(np.abs(v - lim1[0]))) for v in lim1)
    sq = ctx.scene("fig9-spontaneous")
    nx, ny = sq.model.lattice.shape
    pls2 = [(nx // 2, ny // 2), (0, 0), (0, ny // 2)]
    if not ctx.config.tiny:
        pls2.append((nx // 3, ny // 4))
    lim2 = [_limit(ctx, sq, p) for p in pls2]
    v2rise, v2count, v2total = _rises(_virtual_energies(ctx, sq, 20 if ctx.config.tiny else 40))
    dev2 = max(float(np.max(np.linalg.norm(v - lim2[0], axis=1))) for v in lim2)
    mono = rise <= 1e-12 and vrise <= 1e-12
    indep1 = dev1 < INDEPENDENT
    indep2 = dev2 < INDEPENDENT
    t = np.arange(len(E), dtype=float)
    efig = P.energy_figure([P.Series(chain.name, t, E)], title="1D chain: DEE (actual steps)")
    text = (
        f"Rule: the DEE never increases (largest rise <= 1e-12 E(0)); final shapes from "
        f"different pseudo-leaders agree after removing their mean translation within "
        f"{INDEPENDENT:g} a. 1D: largest rise over actual steps {fmt(rise)} E(0)"
        + f", over the {vtotal} virtual steps of the first {vsteps} steps {fmt(vrise)} E(0) "
        f"({vcount} rises; numpy oracle)"
        + f"; 1D limits differ by {fmt(dev1)} a over pseudo-leaders {[p[0] for p in pls1]}; "
        f"2D ({nx}x{ny}, fig9 start) by {fmt(dev2)} a over {pls2}. For contrast, in 2D the "
        f"DEE rises at {v2count} of {v2total} virtual steps (largest {fmt(v2rise)} E(0)), "
        "which is why the paper's 1D proof does not carry over."
    )
    return Section(
        title="",
        claim=(
            "Paper appendix: in 1D the DEE does not increase at any virtual step, and the "
            "asymptotic configuration does not depend on the pseudo-leader (up to a translation). "
            "In 2D the independence is conjectured (the DEE may rise, Fig 12); measured here."
        ),
        figures=[Figure(efig, "1D chain spontaneous evolution: DEE history.")],
        tables=[
            Table(
                "Monotone DEE and pseudo-leader independence",
                ["check", "value", "threshold", "holds"],
                [
                    ["1D max DEE rise / E(0), actual steps", rise, 1e-12, rise <= 1e-12],
                    ["1D max DEE rise / E(0), virtual steps", vrise, 1e-12, vrise <= 1e-12],
                    ["2D max DEE rise / E(0), virtual steps (info)", v2rise, None, None],
                    ["1D limit spread over pseudo-leaders / a", dev1, INDEPENDENT, indep1],
                    ["2D limit spread over pseudo-leaders / a", dev2, INDEPENDENT, indep2],
                ],
                note="Limits: runs to equilibrium (max step displacement <= 1e-13) from the "
                "same start with each pseudo-leader; spread = max over runs and elements of the "
                "distance to the first run's shape, both centred.",
            )
        ],
        verdict=mono and indep1 and indep2,
        verdict_text=text,
        parameters=ctx.parameters(chain, sq),
        summary={"1D spread": dev1, "2D spread": dev2, "1D virtual max rise": vrise},
    )
