"""Report sections of paper Fig 6 and 7: a released vertex, and the rate of the imposed action.

* Fig 6: a vertex pulled, then released; the body returns to its reference
  shape, not instantly (snapshots on common axes, the DEE history);
* Fig 7: the same leader displacement imposed fast and slowly gives different
  shapes once the rigid motion is removed (rate dependence of an affine step).
"""

from __future__ import annotations

import numpy as np

from ..engine import rigid_fit, rigid_residual
from ..figures import Series, energy_figure, lattices_figure, snapshots_figure
from ._context import Figure, Recipe, ReportContext, Section, Table, fmt, register_section
from ._rules import NOT_INSTANT_STEPS, RATE_DEPENDENT, RELAXED, rate_rule, release_rule
from ._shapes import final_displacement, leader_positions, leader_ranks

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
    snaps = Recipe(
        snapshots_figure,
        rec.trajectory[pick],
        steps[pick],
        ncols=4,
        reference=X,
        leaders=lead,
        free_leaders=free,
    )
    efig = Recipe(
        energy_figure,
        [Series("DEE", t.astype(float), E, markers={"release": release})],
        normalise=False,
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
    U = final_displacement(sa)
    X = sa.model.x0()
    gap = rigid_residual(xa, xb)  # fast onto slow, rigid motion removed
    shape_max, shape_rms = float(gap.max()), float(np.sqrt(np.mean(gap**2)))
    own = [float(rigid_residual(X, x).max()) for x in (xa, xb)]  # each run vs a rigid reference
    moved = [float(np.median(np.linalg.norm((x - X).reshape(-1, 2), axis=1))) for x in (xa, xb)]
    rule = rate_rule(shape_max, U)
    far = np.argwhere(gap.reshape(sa.model.lattice.shape) > rule["threshold"])
    n_far = len(far)
    reach = int(np.abs(far - np.array(leader_ranks(sa)[0])).max()) if n_far else 0
    ea = ra.energy[-1] if ra.energy is not None else None
    eb = rb.energy[-1] if rb.energy is not None else None
    fast, slow = f"fast: speed 1, {ra.t} steps", f"slow: speed 0.001, {rb.t} steps"
    fig = Recipe(
        lattices_figure,
        {fast: xa, slow: xb},
        reference=X,
        leaders={fast: leader_positions(sa, xa), slow: leader_positions(sb, xb)},
    )
    R, c = rigid_fit(xa, xb)
    aligned = xa @ R.T + c
    afig = Recipe(
        lattices_figure,
        {"slow": xb, "fast, rigidly moved onto slow": aligned},
        colors={"slow": "#D55E00", "fast, rigidly moved onto slow": "#0072B2"},
        leaders={
            "slow": leader_positions(sb, xb),
            "fast, rigidly moved onto slow": leader_positions(sa, aligned),
        },
        title="Shape difference: rigid motion removed",
    )
    text = (
        f"Rule (stated before measuring): the two final configurations differ in shape when, "
        f"after the best rigid motion of the fast one onto the slow one (rotation and "
        f"translation fitted by least squares over all {gap.size} elements) is removed, some "
        f"element is farther than {RATE_DEPENDENT:g} U = {fmt(rule['threshold'])} a from its "
        f"counterpart (U = {fmt(U)} a, the leader displacement; {RATE_DEPENDENT:g} U is half "
        f"a lattice step, plainly visible, far above the round-off of a rigid copy). "
        f"Measured: largest distance {fmt(shape_max)} a = {fmt(rule['relative'])} U, rms "
        f"{fmt(shape_rms)} a = {fmt(shape_rms / U)} U; {n_far} of {gap.size} elements lie "
        f"beyond the threshold, all within {reach} bonds (Chebyshev distance) of the leader -> "
        f"{'holds' if rule.holds else 'fails'}. "
        f"The slow run is carried almost rigidly (median element displacement "
        f"{fmt(moved[1])} a, largest departure from a rigidly moved reference {fmt(own[1])} a), "
        f"as the quasi-static limit is with nothing else held; in the fast run the leader "
        f"runs ahead of a body that hardly moves (median displacement {fmt(moved[0])} a, "
        f"departure {fmt(own[0])} a). Without fracture every step is affine in the positions, "
        f"so the effect is not a nonlinearity of the step: the imposed motion reaches the far "
        f"elements only through the propagation, and the result depends on the rate."
    )
    return Section(
        title="",
        claim=(
            'Paper Fig 7 (caption): "Nonlinearity of the system: in a, a speed s = 1 length '
            "units per time step is imposed to the leader for an interval I of 10 time steps; "
            "in b, the s = 0.001 and I = 10000. The two resulting configurations are "
            'different." Here the same effect is called rate dependence: the step itself is '
            "affine."
        ),
        figures=[
            Figure(
                fig,
                "Final configurations of the fast and the slow run (reference grey, leaders red).",
            ),
            Figure(
                afig,
                "What the rule measures: the fast configuration moved by the rotation and "
                "translation that best fit it onto the slow one; what still differs is shape.",
            ),
        ],
        tables=[
            Table(
                "Fast vs slow",
                [
                    "run",
                    "steps",
                    "leader position",
                    "DEE at end",
                    "median |u| / a",
                    "departure from rigid / a",
                ],
                [
                    [sa.name, ra.t, f"({la[0]:.4f}, {la[1]:.4f})", ea, moved[0], own[0]],
                    [sb.name, rb.t, f"({lb[0]:.4f}, {lb[1]:.4f})", eb, moved[1], own[1]],
                ],
                note=(
                    f"Leaders {fmt(float(np.linalg.norm(la - lb)))} a apart. Shape difference "
                    f"(rigid motion removed): max {fmt(shape_max)} a, rms {fmt(shape_rms)} a. "
                    "Departure from rigid: the largest distance of an element from the best "
                    "rigidly moved reference grid."
                ),
            )
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(sa, sb),
        summary={
            "shape difference / U": rule["relative"],
            "rms shape difference / U": shape_rms / U,
        },
    )
