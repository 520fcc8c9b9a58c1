"""How much each regression metric moves under perturbations another machine brings.

A committed number with a tolerance must survive another CPU, BLAS kernel,
thread count and chunk size. This module measures, for every case of the
regression set, how far each metric moves when

* the same computation is simply rerun in a fresh process (``rerun``);
* every thread pool (OpenMP, OpenBLAS, numba) is pinned to one thread
  (``threads-1``);
* OpenBLAS is told to use another kernel family (``blas-<coretype>``);
* the chunk sizes of the time loop, the FE assembly and the FE point
  evaluation are changed (``chunks``);
* the scene's real-valued inputs (leader motions, the start's factor and
  amplitude) are multiplied by ``1 + k eps`` with ``k`` drawn from
  {-2, -1, 1, 2} (``ulp-<seed>``), which is what a different rounding
  anywhere upstream looks like.

Each perturbation runs in its own process with an empty FE cache, so every
FE problem is solved again. The largest movement of a metric over all
perturbations is its ``spread``; :func:`tolerance` turns it into the metric's
tolerance. ``centroid-fe check --update`` measures the spreads and writes them,
with the tolerances, into the baseline.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "SAFETY",
    "FLOORS",
    "Perturbation",
    "PERTURBATIONS",
    "tolerance",
    "perturb_scene_document",
    "measure_case",
]

#: tolerance = SAFETY x the measured spread, never below the floor of the metric's kind
SAFETY = 10.0

#: Floors per kind, relative to ``max(|value|, unit)`` (``unit`` is what the
#: metric measures ``U`` in, 1 for the discrete numbers). The fitted parameters
#: of the stretched exponential are conditioned like their optimiser (a
#: Levenberg-Marquardt solve to 1e-14 whose result moves by 1e-8 under two ulps
#: of noise in the energies), hence 1e-6. FE numbers reproduce to about 1e-11
#: of ``U``; their floor keeps a change of 1e-6 ``U`` visible.
FLOORS = {"discrete": 1e-11, "fit": 1e-6, "residual": 1e-10, "fe": 1e-9}

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


@dataclass(frozen=True)
class Perturbation:
    """One way another machine could differ: environment, chunk sizes, input rounding."""

    name: str
    env: dict[str, str] = field(default_factory=dict)
    chunks: bool = False
    ulp_seed: int | None = None


PERTURBATIONS: tuple[Perturbation, ...] = (
    Perturbation("rerun"),
    Perturbation("threads-1", env={v: "1" for v in _THREAD_VARS}),
    Perturbation("blas-prescott", env={"OPENBLAS_CORETYPE": "Prescott"}),
    Perturbation("blas-sandybridge", env={"OPENBLAS_CORETYPE": "SandyBridge"}),
    Perturbation("blas-haswell", env={"OPENBLAS_CORETYPE": "Haswell"}),
    Perturbation("chunks", chunks=True),
    Perturbation("ulp-1", ulp_seed=1),
    Perturbation("ulp-2", ulp_seed=2),
    Perturbation("ulp-3", ulp_seed=3),
)


def metric_kind(name: str, kind: str) -> str:
    """The floor class of a metric: ``fe``, ``fit``, ``residual`` or ``discrete``."""
    leaf = name.rsplit(".", 1)[-1]
    if kind == "fe":
        return "fe"
    if leaf.startswith("fit_"):
        return "fit"
    if leaf == "residual":
        return "residual"
    return "discrete"


def tolerance(name: str, kind: str, value: float, spread: float, unit: float = 1.0) -> float:
    """``max(SAFETY * spread, floor * max(|value|, unit))`` (residuals: an absolute floor)."""
    k = metric_kind(name, kind)
    scale = 1.0 if k == "residual" else max(abs(float(value)), float(unit))
    return max(SAFETY * float(spread), FLOORS[k] * scale)


# ------------------------------------------------------------- perturbations
_PERTURBED_TABLES = ("leaders", "initial")


def perturb_scene_document(doc: dict, seed: int) -> dict:
    """A copy of a scene's TOML document with every real number of its loads and
    start multiplied by ``1 + k eps``, ``k`` in {-2, -1, 1, 2} (integers are kept)."""
    rng = np.random.default_rng(seed)
    eps = np.finfo(float).eps

    def walk(v: Any) -> Any:
        if isinstance(v, bool) or isinstance(v, int):
            return v
        if isinstance(v, float):
            return float(v * (1.0 + rng.choice((-2, -1, 1, 2)) * eps))
        if isinstance(v, list):
            return [walk(x) for x in v]
        if isinstance(v, dict):
            return {
                k: (x if k in ("seed", "at", "until", "release") else walk(x)) for k, x in v.items()
            }
        return v

    out = json.loads(json.dumps(doc))
    for table in _PERTURBED_TABLES:
        if table in out:
            out[table] = walk(out[table])
    return out


def _with_chunks() -> None:
    """Odd chunk sizes in the time loop, the FE assembly and the FE point evaluation."""
    import functools

    import continuum.gradient
    import continuum.solution
    import discrete

    continuum.solution.PROBE_CHUNK = 257
    continuum.gradient._CHUNK = 301
    discrete.simulate = functools.partial(discrete.simulate, chunk=97)


def _worker(spec: dict) -> dict[str, float]:
    """Compute one case under one perturbation (run in a fresh process)."""
    from ._cases import Case, case_metrics

    if spec.get("chunks"):
        _with_chunks()
    case = Case.from_json(spec["case"])
    seed = spec.get("ulp_seed")
    transform: Callable[[dict], dict] | None = None
    if seed is not None:
        transform = lambda d: perturb_scene_document(d, seed)  # noqa: E731
    metrics = case_metrics(case, cache=False, transform=transform)
    return {k: m["value"] for k, m in metrics.items()}


def _run_worker(case: dict, p: Perturbation) -> dict[str, float]:
    env = {k: v for k, v in os.environ.items() if k not in _THREAD_VARS + ("OPENBLAS_CORETYPE",)}
    env.update(p.env)
    spec = {"case": case, "chunks": p.chunks, "ulp_seed": p.ulp_seed}
    with tempfile.TemporaryDirectory(prefix="centroid-fe-noise-") as tmp:
        env["CENTROID_FE_CACHE"] = tmp
        out = subprocess.run(
            [sys.executable, "-m", "comparisons.studies._noise", json.dumps(spec)],
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
    if out.returncode != 0:
        tail = (out.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"perturbation {p.name} of {case['name']} failed: {tail}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def measure_case(
    case: dict,
    reference: dict[str, float],
    perturbations: tuple[Perturbation, ...] = PERTURBATIONS,
    *,
    workers: int = 2,
) -> dict[str, dict]:
    """Largest movement of every metric of ``case`` over ``perturbations``.

    Returns ``{metric: {"spread": float, "worst": perturbation name}}``; a
    metric that comes out NaN or vanishes under a perturbation gets an
    infinite spread (it is not reproducible at all).
    """
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        runs = list(pool.map(lambda p: (p.name, _run_worker(case, p)), perturbations))
    out: dict[str, dict] = {}
    for name, ref in reference.items():
        spread, worst = 0.0, ""
        for pname, values in runs:
            v = values.get(name)
            d = float("inf") if v is None else abs(float(v) - float(ref))
            if not np.isfinite(d):
                d = float("inf")
            if d > spread:
                spread, worst = d, pname
        out[name] = {"spread": spread, "worst": worst}
    return out


if __name__ == "__main__":  # the worker process of _run_worker
    result = _worker(json.loads(sys.argv[1]))
    print(json.dumps(result))
