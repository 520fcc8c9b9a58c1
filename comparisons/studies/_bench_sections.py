"""The measurements behind each section of ``centroid-fe bench``.

One function per section, ``config -> dict`` (JSON-ready), registered in
:data:`RUNNERS`. ``kernel``, ``lattice``, ``claim`` and ``report`` call the
measurement modules of ``comparisons.studies.benchmarks``; ``fe`` runs
:func:`continuum.refinement_study` for every continuum model on two problems
and keeps the Pareto front of time against error; ``needs`` measures what
skipping unneeded work saves. Every time is a median of ``repeats`` runs.
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ._bench_config import BenchConfig, BenchError, benchmark_module

__all__ = ["pareto_front"]


def _median_time(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    ts, out = [], None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def _bench_kernel(cfg: BenchConfig) -> dict:
    kb = benchmark_module("kernel")
    res = kb.run_kernel_bench(list(cfg.kernel_cases), repeats=cfg.repeats)
    for row in res["cases"]:
        row["fracture_overhead"] = row["fracture_seconds"] / row["plain_seconds"]
    ratios = [row["plain_ratio"] for row in res["cases"] if "plain_ratio" in row]
    res["min_ratio"] = min(ratios) if ratios else None
    return res


def _fe_problems() -> dict:
    from ..engine import continuum_setup
    from ..scenes import load_scene

    out = {}
    for key, scene_name in (("opposed_corners", "fig8-fni"), ("vertex", "fig5-static-fni")):
        scene = load_scene(scene_name)
        setup = continuum_setup(scene.model, scene.continuum)
        probes = scene.model.lattice.reference().reshape(-1, 2)
        out[key] = (scene_name, setup, probes)
    return out


def _fe_solver(model: str, setup) -> Callable[[int], Any]:
    from continuum import solve_cauchy, solve_homogenized

    p, m = setup.problem, setup.material
    if model == "cauchy_p1":
        return lambda lv: solve_cauchy(p, m, degree=1, level=lv, condition=False)
    if model == "cauchy_p2":
        return lambda lv: solve_cauchy(p, m, degree=2, level=lv, condition=False)
    if model == "homogenized_p2":
        return lambda lv: solve_homogenized(p, m, degree=2, level=lv, condition=False)
    if model == "second_gradient":
        from continuum.gradient import solve_gradient

        return lambda lv: solve_gradient(p, m, level=lv)
    raise BenchError(f"FE model {model!r} unknown")


def _bench_fe(cfg: BenchConfig) -> dict:
    from continuum import refinement_study

    out: dict = {"problems": {}}
    for key, (scene_name, setup, probes) in _fe_problems().items():
        per = {}
        for model in cfg.fe_models:
            levels = cfg.fe_gradient_levels if model == "second_gradient" else cfg.fe_levels
            if model == "cauchy_p1":  # P1 one level finer: comparable DOFs to P2
                levels = tuple(lv + 1 for lv in levels)
            try:
                solve = _fe_solver(model, setup)
                per[model] = refinement_study(
                    solve, probes, levels, scale=setup.scale, repeat=cfg.repeats
                )
            except ImportError as e:
                per[model] = {"error": f"not available: {e}"}
        out["problems"][key] = {
            "scene": scene_name,
            "U": setup.scale,
            "models": per,
            "pareto": pareto_front(per),
        }
    if cfg.fe_h3:
        fb = benchmark_module("fe")
        out["h3"] = fb.run_fe_bench(levels=cfg.fe_levels, repeat=cfg.repeats)
    return out


def fe_error(seq: dict) -> list:
    """Error of each level: against the Richardson extrapolation if there is one."""
    return seq.get("error_richardson") or seq["error_finest"]


def pareto_front(models: dict) -> list[dict]:
    """Non-dominated (seconds, error) points over every model's refinement sequence.

    Parameters
    ----------
    models : dict
        Model name -> :func:`continuum.refinement_study` output.

    Returns
    -------
    list of dict
        ``model``, ``level``, ``seconds``, ``error`` by increasing time; each
        point is more accurate than every faster one. The finest level of a
        sequence (error 0 against itself) is left out.
    """
    pts = []
    for name, seq in models.items():
        if "error" in seq:
            continue
        for lv, t, e in zip(seq["levels"], seq["seconds"], fe_error(seq), strict=True):
            if e is not None and e > 0:
                pts.append({"model": name, "level": lv, "seconds": t, "error": e})
    front, best = [], math.inf
    for p in sorted(pts, key=lambda p: (p["seconds"], p["error"])):
        if p["error"] < best:
            front.append(p)
            best = p["error"]
    return front


#: the lattice section's identified geometry per configuration: per geometry
#: (one patch per leader, one square per corner block) the sides each fitted
#: set is fitted at, the coarsest FE level of the fits, how far a row's rms may
#: still move to the next level (a size whose carried geometry moves more is
#: fitted on the next level; a row that moves more is measured there), and the
#: ranges. The meshes scale with the domain, not with the lattice step, so at
#: L = 96 rms moves by about 12 % from level 2 to 3: that size is fitted on
#: level 3 (checked on 4). The full run fits the geometry whose identified value
#: converges across L (one square per block, its edge fitted) for the FNI
#: lattice at every side up to 96; the SNI range, the per-leader patches and a
#: fitted boundary offset are options of the lattice-size script.
LATTICE_IDENTIFY = {
    "full": ({"block": {"patch": (12, 24, 48, 96)}}, 2, 0.05, (1,)),
    "quick": ({"block": {"patch": (12,)}}, 2, 0.05, (1,)),
    "tiny": ({"block": {"patch": (12,)}}, 0, None, (1, 2)),
}  # fmt: skip
#: largest side of the identified geometry
LATTICE_IDENTIFY_MAX = 96


def _bench_lattice(cfg: BenchConfig) -> dict:
    lb = benchmark_module("lattice_size")
    plan, level, rms_move, orders = LATTICE_IDENTIFY.get(cfg.name, LATTICE_IDENTIFY["tiny"])
    identify = {}
    for geometry, fits in plan.items():
        sides = {k: [s for s in v if s in cfg.lattice_sizes] for k, v in fits.items()}
        if any(sides.values()):
            identify[geometry] = {k: v for k, v in sides.items() if v}
    return lb.run_lattice_size_bench(
        cfg.lattice_sizes,
        repeat=cfg.repeats,
        identify=identify or None,
        identify_max=LATTICE_IDENTIFY_MAX,
        identify_level=level,
        identify_rms_move=rms_move,
        identify_orders=orders,
    )


def _bench_claim(cfg: BenchConfig) -> dict:
    cb = benchmark_module("claim_cost")
    scenes = {s: cb.SCENES[s] for s in cfg.claim_scenes}
    return cb.run_claim_cost_bench(scenes, levels=cfg.claim_levels, repeat=cfg.repeats)


def _bench_report(cfg: BenchConfig) -> dict:
    rb = benchmark_module("report_time")
    return rb.time_report(tiny=cfg.report_tiny, repeat=1 if cfg.name != "full" else 2)


def _direct_vs_stepping(model, repeats: int) -> dict:
    import discrete

    discrete.simulate(model, steps=2)  # compile / cache load outside the timing
    t_step, res = _median_time(
        lambda: discrete.simulate(model, until_equilibrium=True, tol=1e-12, max_steps=10**6),
        repeats,
    )
    t_direct, x = _median_time(lambda: discrete.equilibrium(model), repeats)
    return {
        "elements": int(model.lattice.n_true),
        "steps_to_equilibrium": int(res.t),
        "stepping_seconds": t_step,
        "direct_seconds": t_direct,
        "speedup": t_step / t_direct,
        "max_difference": float(np.abs(res.positions - x).max()),
    }


def _bench_needs(cfg: BenchConfig) -> dict:
    import discrete

    from ..scenes import load_scene

    out: dict = {}
    scene = load_scene("fig8-fni")
    lb = benchmark_module("lattice_size")
    big = lb.lattice_model(cfg.needs_large, 1)
    out["direct_vs_stepping"] = {
        "fig8-fni": _direct_vs_stepping(scene.model, cfg.repeats),
        f"corners-{cfg.needs_large}": _direct_vs_stepping(big, cfg.repeats),
    }
    # early stop: the same scene with its cap of max_steps versus stopping at equilibrium
    cap = int(scene.run.max_steps)  # what a run without the early stop would do
    t_fixed, _ = _median_time(lambda: discrete.simulate(scene.model, steps=cap), cfg.repeats)
    t_early = out["direct_vs_stepping"]["fig8-fni"]["stepping_seconds"]
    out["early_stop"] = {
        "fixed_steps": cap,
        "fixed_seconds": t_fixed,
        "early_steps": out["direct_vs_stepping"]["fig8-fni"]["steps_to_equilibrium"],
        "early_seconds": t_early,
        "speedup": t_fixed / t_early,
    }
    # history: what recording costs (final only is the default)
    n = 20_000
    hist = {}
    for name, rec in (
        ("final", ("final",)),
        ("energy", ("final", "energy")),
        ("trajectory", ("final", "trajectory")),
    ):
        discrete.simulate(scene.model, steps=10, record=rec)  # warm-up outside the timing
        hist[f"{name}_seconds"], _ = _median_time(
            lambda rec=rec: discrete.simulate(scene.model, steps=n, record=rec),
            max(3, cfg.repeats),
        )
    hist["steps"] = n
    hist["energy_overhead"] = hist["energy_seconds"] / hist["final_seconds"]
    hist["trajectory_overhead"] = hist["trajectory_seconds"] / hist["final_seconds"]
    out["history"] = hist
    out["fe_cache"] = _fe_cache_speedup(cfg)
    return out


def _fe_cache_speedup(cfg: BenchConfig) -> dict:
    from ..engine import FECache, compare_scene, solve_model
    from ..scenes import load_scene

    scene = load_scene("fig8-fni")
    with tempfile.TemporaryDirectory(prefix="centroid-bench-cache-") as tmp:
        cache = FECache(tmp)
        t0 = time.perf_counter()
        cold = compare_scene(scene, cache=cache, tolerance=cfg.cache_tolerance)
        t_cold = time.perf_counter() - t0
        warm_ts = []
        for _ in range(max(1, cfg.repeats)):
            t0 = time.perf_counter()
            warm = compare_scene(scene, cache=cache, tolerance=cfg.cache_tolerance)
            warm_ts.append(time.perf_counter() - t0)
    t_warm = statistics.median(warm_ts)
    models = {}
    for name, m in cold.metrics["models"].items():
        fe = m["fe"]
        # refinement stops at the tolerance: what one more level would have cost
        t_more, _ = _median_time(
            lambda name=name, lv=fe["level"]: solve_model(
                name, cold.setup.problem, cold.setup.material, level=lv + 1
            ),
            1,
        )
        models[name] = {
            "next_level_seconds": t_more,
            "level": fe["level"],
            "tolerance": fe["tolerance"],
            "error_estimate": fe["error_estimate"],
            "converged": fe["converged"],
            "cold_seconds": fe["seconds"],
            "warm_cached": warm.metrics["models"][name]["fe"]["cached"],
        }
    same = all(np.array_equal(cold.u_models[k], warm.u_models[k]) for k in cold.u_models)
    return {
        "scene": "fig8-fni",
        "cold_seconds": t_cold,
        "warm_seconds": t_warm,
        "speedup": t_cold / t_warm,
        "identical": bool(same),
        "refinement": models,
    }


RUNNERS: dict[str, Callable[[BenchConfig], dict]] = {
    "kernel": _bench_kernel,
    "fe": _bench_fe,
    "lattice": _bench_lattice,
    "claim": _bench_claim,
    "needs": _bench_needs,
    "report": _bench_report,
}
