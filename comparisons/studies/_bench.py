"""``centroid-fe bench``: every performance figure in one run, as JSON and plots (SPEC 8).

Sections (each can be picked with ``only``):

``kernel``
    Compiled frame sweep against the plain C sweep (``comparisons.studies.benchmarks.kernel``):
    element updates per second, r = 1, 2, L = 12 / 50 / 200, with and without
    fracture bookkeeping, ``prange`` at L = 200.
``fe``
    Time against error of every continuum model (Cauchy P1/P2, homogenized P2,
    second gradient) on the opposed-corner (``fig8-fni``) and vertex
    (``fig5-static-fni``) problems: :func:`continuum.refinement_study` over a
    refinement sequence (error against the finest level and against the
    Richardson extrapolation, observed rates); the full run also includes
    ``comparisons.studies.benchmarks.fe`` (phase timings, direct/AMG crossover, NGSolve).
``lattice``
    Lattice equilibrium against the homogenized continuum as L grows
    (``comparisons.studies.benchmarks.lattice_size``), observed rate.
``claim``
    The paper's claim (Fig 8): discrete time to a shape against FE time for
    the same shape accuracy (``comparisons.studies.benchmarks.claim_cost``).
``needs``
    "Only what a scene needs", measured: direct equilibrium against time
    stepping, early stop at equilibrium against a fixed step count, the
    cost of recorded histories, FE cache cold against warm, refinement to
    the tolerance against one more level.
``report``
    The whole report's cold and warm wall time (``comparisons.studies.benchmarks.report_time``;
    ``--tiny`` report with ``quick``).

Every time is a median of ``repeats`` runs. Output: ``DIR/bench.json``
(:func:`load_bench` reads it back) and ``DIR/<section>.png`` / ``.pdf``.
Tests never assert times; they check the document's fields.
"""

from __future__ import annotations

import importlib
import logging
import math
import statistics
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import UserError

__all__ = [
    "SECTIONS",
    "BENCH_FILE",
    "BenchConfig",
    "BenchError",
    "run_bench",
    "write_bench",
    "load_bench",
    "plot_bench",
    "benchmark_module",
]

log = logging.getLogger(__name__)

SECTIONS = ("kernel", "fe", "lattice", "claim", "needs", "report")
BENCH_FILE = "bench.json"
FORMAT = 1


class BenchError(UserError):
    """A benchmark cannot run as asked (unknown section, missing benchmark script)."""


@dataclass(frozen=True)
class BenchConfig:
    """Sizes of one benchmark run.

    ``full`` is the issue's configuration, ``quick`` a few minutes, ``tiny`` a
    few seconds (tests: it exercises every code path at toy sizes; its times
    mean nothing).
    """

    name: str
    repeats: int
    kernel_cases: tuple[tuple[int, int, int], ...]
    fe_levels: tuple[int, ...]
    fe_gradient_levels: tuple[int, ...]
    fe_models: tuple[str, ...]
    fe_h3: bool
    lattice_sizes: tuple[int, ...]
    claim_levels: tuple[int, ...]
    claim_scenes: tuple[str, ...]
    needs_large: int
    report_tiny: bool
    cache_tolerance: float | None = None

    @classmethod
    def named(cls, name: str) -> BenchConfig:
        """``"full"``, ``"quick"`` or ``"tiny"``."""
        models = ("cauchy_p1", "cauchy_p2", "homogenized_p2", "second_gradient")
        if name == "full":
            return cls("full", 3, _kernel_cases(None), (0, 1, 2, 3), (0, 1, 2), models, True,
                       (12, 24, 48, 96, 192), (0, 1, 2, 3), ("fig8-fni", "fig8-sni"), 96,
                       False)  # fmt: skip
        if name == "quick":
            return cls("quick", 2, _kernel_cases(50), (0, 1, 2), (0, 1, 2), models, False,
                       (12, 24, 48), (0, 1, 2, 3), ("fig8-fni", "fig8-sni"), 48,
                       True)  # fmt: skip
        if name == "tiny":
            return cls("tiny", 1, ((12, 1, 200), (12, 2, 200)), (0, 1, 2), (0, 1),
                       ("cauchy_p1", "homogenized_p2"), False, (12, 24), (0, 1, 2),
                       ("fig8-fni",), 24, True, 3e-2)  # fmt: skip
        raise BenchError(f"bench configuration {name!r} unknown; pick full, quick or tiny")


def _kernel_cases(max_L: int | None) -> tuple[tuple[int, int, int], ...]:
    cases = benchmark_module("kernel").CASES
    return tuple(tuple(c) for c in cases if max_L is None or c[0] <= max_L)


def benchmark_module(name: str) -> ModuleType:
    """The measurement module ``comparisons.studies.benchmarks.<name>`` (package code)."""
    return importlib.import_module(f"comparisons.studies.benchmarks.{name}")


def _median_time(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    ts, out = [], None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


# ------------------------------------------------------------------ sections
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
        return lambda lv: solve_homogenized(p, degree=2, level=lv, condition=False)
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


def _fe_error(seq: dict) -> list:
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
        for lv, t, e in zip(seq["levels"], seq["seconds"], _fe_error(seq), strict=True):
            if e is not None and e > 0:
                pts.append({"model": name, "level": lv, "seconds": t, "error": e})
    front, best = [], math.inf
    for p in sorted(pts, key=lambda p: (p["seconds"], p["error"])):
        if p["error"] < best:
            front.append(p)
            best = p["error"]
    return front


def _bench_lattice(cfg: BenchConfig) -> dict:
    lb = benchmark_module("lattice_size")
    return lb.run_lattice_size_bench(cfg.lattice_sizes, repeat=cfg.repeats)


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


_RUNNERS: dict[str, Callable[[BenchConfig], dict]] = {
    "kernel": _bench_kernel,
    "fe": _bench_fe,
    "lattice": _bench_lattice,
    "claim": _bench_claim,
    "needs": _bench_needs,
    "report": _bench_report,
}


def _parse_only(only: Iterable[str] | str | None) -> tuple[str, ...]:
    if only is None:
        return SECTIONS
    if isinstance(only, str):
        only = only.split(",")
    picked = tuple(s.strip() for s in only if s.strip())
    bad = [s for s in picked if s not in SECTIONS]
    if bad or not picked:
        raise BenchError(f"--only: unknown sections {bad}; pick from {','.join(SECTIONS)}")
    return picked


def run_bench(
    *,
    config: str | BenchConfig = "full",
    only: Iterable[str] | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Run the benchmark sections and return the ``bench.json`` document.

    Parameters
    ----------
    config : str or BenchConfig
        ``"full"``, ``"quick"``, ``"tiny"`` or an explicit configuration.
    only : str or iterable of str, optional
        Sections to run (comma separated or a list); default all of :data:`SECTIONS`.
    progress : callable ``(done, total)``, optional
        Called after each section.

    Returns
    -------
    dict
        ``format``, ``config``, ``sections`` (names run), ``created``,
        ``provenance``, ``seconds`` (per section and ``total``), ``errors``
        (section -> message for a section that failed), and one entry per
        section run.
    """
    from ..provenance import provenance

    cfg = config if isinstance(config, BenchConfig) else BenchConfig.named(config)
    picked = _parse_only(only)
    doc: dict = {
        "format": FORMAT,
        "config": cfg.name,
        "repeats": cfg.repeats,
        "sections": list(picked),
        "provenance": provenance(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "seconds": {},
        "errors": {},
    }
    t_all = time.perf_counter()
    for i, name in enumerate(picked):
        t0 = time.perf_counter()
        log.info("bench: %s (%s)", name, cfg.name)
        try:
            doc[name] = _RUNNERS[name](cfg)
        except (KeyboardInterrupt, BenchError):
            raise
        except Exception as e:  # noqa: BLE001 - one failed section must not lose the others
            log.exception("bench section %s failed", name)
            doc[name] = None
            doc["errors"][name] = f"{type(e).__name__}: {e}"
        doc["seconds"][name] = time.perf_counter() - t0
        if progress is not None:
            progress(i + 1, len(picked))
    doc["seconds"]["total"] = time.perf_counter() - t_all
    doc["highlights"] = highlights(doc)
    return doc


def highlights(doc: dict) -> dict:
    """The headline numbers of a bench document (what the report quotes)."""
    h: dict = {}
    k = doc.get("kernel")
    if k:
        for row in k["cases"]:
            tag = f"L{row['L']}_r{row['r']}"
            if "plain_ratio" in row:
                h[f"kernel_ratio_{tag}"] = row["plain_ratio"]
            h[f"fracture_overhead_{tag}"] = row["fracture_overhead"]
    fe = doc.get("fe")
    if fe:
        for key, prob in fe["problems"].items():
            fast = [p for p in prob.get("pareto", []) if p["error"] <= 1e-3]
            if fast:
                p = fast[0]
                h[f"fe_{key}_fastest_to_1e-3"] = (
                    f"{p['model']} level {p['level']}: {p['seconds']:.3g} s"
                )
    lat = doc.get("lattice")
    if lat:
        for r, rows in lat["orders"].items():
            h[f"lattice_rate_rms_r{r}"] = rows["rate_rms"]
    need = doc.get("needs")
    if need:
        for name, row in need["direct_vs_stepping"].items():
            h[f"direct_speedup_{name}"] = row["speedup"]
        h["early_stop_speedup"] = need["early_stop"]["speedup"]
        h["fe_cache_speedup"] = need["fe_cache"]["speedup"]
    claim = doc.get("claim")
    if claim:
        for s, entry in claim["scenes"].items():
            for m, row in entry["models"].items():
                if "ratio_vs_direct" in row:
                    h[f"claim_{s}_{m}_fe_over_direct"] = row["ratio_vs_direct"]
                    h[f"claim_{s}_{m}_fe_over_stepping"] = row["ratio_vs_stepping"]
    rep = doc.get("report")
    if rep:
        h["report_cold_seconds"] = rep["cold_seconds"]
        h["report_warm_seconds"] = rep["warm_seconds"]
    return h


# ----------------------------------------------------------------- output
def write_bench(doc: dict, out_dir: str | Path, *, plots: bool = True) -> list[Path]:
    """Write ``DIR/bench.json`` (atomically) and the plots; return the paths written."""
    from ..io import json_writer, write_outputs

    out_dir = Path(out_dir)
    paths = write_outputs(out_dir, {BENCH_FILE: json_writer(doc)})
    if plots:
        paths += plot_bench(doc, out_dir)
    return paths


def load_bench(path: str | Path) -> dict:
    """Read a ``bench.json`` (or the directory holding it) written by :func:`write_bench`.

    Raises
    ------
    BenchError
        Missing file, not JSON, or not a bench document.
    """
    from ..io import read_json_document

    p = Path(path)
    hint = f"centroid-fe bench --out {p if p.is_dir() else p.parent}"
    p, doc = read_json_document(p, BENCH_FILE, BenchError, "bench results", hint)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or "sections" not in doc:
        raise BenchError(f"{p}: not a bench document of format {FORMAT}")
    return doc


# ------------------------------------------------------------------ plots
def plot_bench(doc: dict, out_dir: str | Path) -> list[Path]:
    """Draw one PNG + PDF per section that has data; return the paths."""
    from ..figures import figure_style

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    with figure_style():
        for name, fig in bench_figures(doc):
            for ext in ("png", "pdf"):
                p = out_dir / f"{name}.{ext}"
                fig.savefig(p, dpi=110)
                paths.append(p)
    return paths


def bench_figures(doc: dict) -> list[tuple[str, Any]]:
    """``(section name, matplotlib Figure)`` for every bench section that has data."""
    from ..figures import new_figure

    drawers = {
        "kernel": _plot_kernel,
        "fe": _plot_fe,
        "lattice": _plot_lattice,
        "claim": _plot_claim,
    }
    figs = []
    for name, draw in drawers.items():
        if doc.get(name):
            fig = new_figure((8.0, 4.0))
            draw(fig, doc[name])
            figs.append((name, fig))
    return figs


def _plot_kernel(fig, data: dict) -> None:
    ax = fig.add_subplot(1, 1, 1)
    rows = data["cases"]
    labels = [f"L={r['L']}\nr={r['r']}" for r in rows]
    x = np.arange(len(rows))
    series = [("c_updates_per_s", "C sweep"), ("plain_updates_per_s", "numba"),
              ("fracture_updates_per_s", "numba + fracture check"),
              ("parallel_updates_per_s", "numba prange")]  # fmt: skip
    present = [(k, lab) for k, lab in series if any(k in r for r in rows)]
    w = 0.8 / max(1, len(present))
    for j, (k, lab) in enumerate(present):
        ax.bar(x + (j - (len(present) - 1) / 2) * w, [r.get(k, 0.0) for r in rows], w, label=lab)
    ax.set_xticks(x, labels)
    ax.set_ylabel("element updates / s")
    ax.set_yscale("log")
    ax.set_title("frame-sweep throughput (median)")
    ax.legend(fontsize=7)


def _plot_fe(fig, data: dict) -> None:
    probs = data["problems"]
    for i, (key, prob) in enumerate(probs.items()):
        ax = fig.add_subplot(1, len(probs), i + 1)
        for model, seq in prob["models"].items():
            if "error" in seq:
                continue
            err = _fe_error(seq)
            pts = [(s, e) for s, e in zip(seq["seconds"], err, strict=True) if e and e > 0]
            if pts:
                ax.loglog(*zip(*pts, strict=True), "o-", label=model)
        front = prob.get("pareto") or []
        if front:
            ax.loglog([p["seconds"] for p in front], [p["error"] for p in front], "k--",
                      lw=0.8, drawstyle="steps-post", label="Pareto front")  # fmt: skip
        ax.set_xlabel("seconds (median)")
        ax.set_ylabel("max error at lattice nodes / U")
        ax.set_title(f"{key.replace('_', ' ')} ({prob['scene']})", fontsize=9)
        ax.legend(fontsize=7)


def _plot_lattice(fig, data: dict) -> None:
    ax = fig.add_subplot(1, 1, 1)
    sizes = np.asarray(data["sizes"], dtype=float)
    for r, rows in data["orders"].items():
        rate = rows["rate_rms"]
        lab = f"r = {r} (rate {rate:.2f})" if rate is not None else f"r = {r}"
        ax.loglog(sizes, rows["rms"], "o-", label=f"rms, {lab}")
        ax.loglog(sizes, rows["max"], "s--", label=f"max, r = {r}")
    ax.set_xlabel("lattice side L")
    ax.set_ylabel("|u_D - u_homogenized| / U")
    ax.set_title("lattice equilibrium vs homogenized continuum")
    ax.legend(fontsize=7)


def _plot_claim(fig, data: dict) -> None:
    scenes = data["scenes"]
    for i, (name, entry) in enumerate(scenes.items()):
        ax = fig.add_subplot(1, len(scenes), i + 1)
        d = entry["discrete"]
        for j, (model, m) in enumerate(entry["models"].items()):
            if "error" in m:
                continue
            color = f"C{j}"
            pts = [(s, e) for s, e in zip(m["seconds"], m["error_rms"], strict=True) if e > 0]
            if pts:
                ax.loglog(*zip(*pts, strict=True), "o-", color=color, label=f"FE {model}")
            ax.axhline(m["e_D_rms"], ls=":", lw=1.0, color=color, label=f"e_D vs {model}")
        for key, color in (("direct_seconds", "k"), ("stepping_seconds", "0.5")):
            ax.axvline(d[key], ls="--", lw=1.0, color=color,
                       label=f"discrete {key.split('_')[0]} {d[key] * 1e3:.2g} ms")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("seconds (median)")
        ax.set_ylabel("rms shape error / U")
        ax.set_title(f"{name}: discrete shape vs FE cost", fontsize=9)
        ax.legend(fontsize=6)
