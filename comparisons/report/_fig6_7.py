"""Report sections of paper Fig 6 and 7: a released vertex, and the rate of the imposed action.

* Fig 6: a vertex pulled, then released; the body returns to its reference
  shape, not instantly (snapshots on common axes, the DEE history);
* Fig 7: the same leader displacement imposed fast and slowly gives different
  configurations.
"""

from __future__ import annotations

import numpy as np

from ..figures import Series, energy_figure, lattices_figure, snapshots_figure
from ._context import Figure, ReportContext, Section, Table, fmt, register_section
from ._rules import DIFFERENT, NOT_INSTANT_STEPS, RELAXED, rate_rule, release_rule
from ._shapes import leader_positions, leader_ranks

__all__ = ["fig6_release", "fig7_rate"]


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
    rule = release_rule(ratio, shape_dev, t_1pc, scene.model.lattice.a)
    steps = rec.trajectory_steps
    want = [0, release, release + 30, int(steps[-1])]
    pick = [int(np.argmin(np.abs(steps - w))) for w in want]
    vidx = leader_ranks(scene)[0]
    held = [steps[k] <= release for k in pick]
    lead = [rec.trajectory[k][vidx][None] if h else None for k, h in zip(pick, held, strict=True)]
    free = [None if h else rec.trajectory[k][vidx][None] for k, h in zip(pick, held, strict=True)]
    snaps = snapshots_figure(
        rec.trajectory[pick], steps[pick], ncols=4, reference=X, leaders=lead, free_leaders=free
    )
    efig = energy_figure(
        [Series("DEE", t.astype(float), E, markers={"release": release})], normalise=False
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
                "Snapshots on common axes: start, release, 30 steps later, end (leader red while "
                "prescribed, a red ring once released; reference grid grey).",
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
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(scene),
        summary={"E(end)/E(release)": ratio, "steps to 1 %": t_1pc},
    )


@register_section(70, "Fig 7: same displacement, fast vs slow (rate dependence)")
def fig7_rate(ctx: ReportContext) -> Section:
    sa, sb = ctx.scene("fig7a-fast"), ctx.scene("fig7b-slow")
    ra, rb = ctx.run(sa), ctx.run(sb)
    xa, xb = ra.positions, rb.positions
    la, lb = leader_positions(sa, xa)[0], leader_positions(sb, xb)[0]
    diff = np.linalg.norm(xa - xb, axis=-1)
    dmax = float(diff.max())
    ea = ra.energy[-1] if ra.energy is not None else None
    eb = rb.energy[-1] if rb.energy is not None else None
    fast, slow = f"fast: speed 1, {ra.t} steps", f"slow: speed 0.001, {rb.t} steps"
    fig = lattices_figure(
        {fast: xa, slow: xb},
        reference=sa.model.x0(),
        leaders={fast: leader_positions(sa, xa), slow: leader_positions(sb, xb)},
    )
    rule = rate_rule(dmax)
    return Section(
        title="",
        claim=(
            "Paper Fig 7: the same leader displacement imposed fast (speed 1 for 10 steps) or "
            "slowly (speed 0.001 for 10000 steps) gives clearly different configurations: the "
            "model is nonlinear in (depends on the rate of) the imposed action."
        ),
        figures=[
            Figure(
                fig,
                "Final configurations of the fast and the slow run (reference grey, leaders red).",
            )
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
        verdict=rule.holds,
        verdict_text=(
            f"Rule: with the leaders at the same place ({fmt(float(np.linalg.norm(la - lb)))} a "
            f"apart), some element differs by more than {DIFFERENT:g} a. Measured max difference "
            f"{fmt(dmax)} a -> {'holds' if rule.holds else 'fails'}."
        ),
        parameters=ctx.parameters(sa, sb),
        summary={"max |x_fast - x_slow| / a": dmax},
    )
