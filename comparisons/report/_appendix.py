"""Report section of the paper's appendix: monotone DEE in 1D, pseudo-leader independence.

The 1D chain's DEE over actual and virtual steps (the virtual ones from the
numpy oracle :mod:`discrete.oracle`, independent of the compiled kernel), and
the limits reached from one start with different pseudo-leaders, in 1D and 2D.
The verdict is :func:`comparisons.report._rules.appendix_rule`.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..engine import RunRecord, cached_run
from ..figures import Series, energy_figure
from ._context import Figure, Recipe, ReportContext, Section, Table, fmt, register_section
from ._rules import INDEPENDENT, MONOTONE, appendix_rule

__all__ = ["appendix"]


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
    rule = appendix_rule(rise, vrise, dev1, dev2)
    indep1, indep2 = rule["independent_1d"], rule["independent_2d"]
    t = np.arange(len(E), dtype=float)
    efig = Recipe(energy_figure, [Series(chain.name, t, E)], title="1D chain: DEE (actual steps)")
    text = (
        f"Rule: the DEE never increases (largest rise <= {MONOTONE:g} E(0)); final shapes from "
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
                    ["1D max DEE rise / E(0), actual steps", rise, MONOTONE, rise <= MONOTONE],
                    ["1D max DEE rise / E(0), virtual steps", vrise, MONOTONE, vrise <= MONOTONE],
                    ["2D max DEE rise / E(0), virtual steps (info)", v2rise, None, None],
                    ["1D limit spread over pseudo-leaders / a", dev1, INDEPENDENT, indep1],
                    ["2D limit spread over pseudo-leaders / a", dev2, INDEPENDENT, indep2],
                ],
                note="Limits: runs to equilibrium (max step displacement <= 1e-13) from the "
                "same start with each pseudo-leader; spread = max over runs and elements of the "
                "distance to the first run's shape, both centred.",
            )
        ],
        verdict=rule.holds,
        verdict_text=text,
        parameters=ctx.parameters(chain, sq),
        summary={"1D spread": dev1, "2D spread": dev2, "1D virtual max rise": vrise},
    )
