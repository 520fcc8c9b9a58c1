"""Whole-report wall time, cold and warm: ``centroid-fe report`` in a subprocess.

*Cold*: a fresh, empty cache directory (``$CENTROID_FE_CACHE``), so every
discrete run and FE solve is computed. *Warm*: the same command again with
that cache, so only drawing and PDF writing remain. The compiled kernel's
numba cache (``__pycache__``) is warm in both (it belongs to the install, not
to a report). Each figure is the median over ``repeat`` pairs, each pair
with its own fresh cache.

Run: ``python benchmarks/report_time.py [--tiny] [--repeat 1] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from comparisons.studies.benchmarks import save_json


def _command() -> list[str]:
    exe = Path(sys.executable).with_name("centroid-fe")
    if exe.exists():
        return [str(exe)]
    return [sys.executable, "-c", "from comparisons.cli import entry; entry()"]


def time_report(
    *, tiny: bool = True, repeat: int = 1, workdir: Path | None = None, timeout: float = 3600.0
) -> dict:
    """Time cold and warm ``centroid-fe report`` runs.

    Parameters
    ----------
    tiny : bool
        Pass ``--tiny`` (the CI configuration).
    repeat : int
        Cold/warm pairs; medians are reported.
    workdir : Path, optional
        Where PDFs and caches go (a temporary directory by default, removed after).
    timeout : float
        Seconds allowed per report run.

    Returns
    -------
    dict
        ``cold_seconds``, ``warm_seconds`` (medians), ``runs`` (every pair with
        exit codes), ``speedup`` (cold / warm), ``command``.
    """
    own = workdir is None
    base = Path(tempfile.mkdtemp(prefix="centroid-report-bench-")) if own else Path(workdir)
    base.mkdir(parents=True, exist_ok=True)
    runs = []
    try:
        for i in range(max(1, repeat)):
            cache = base / f"cache{i}"
            shutil.rmtree(cache, ignore_errors=True)
            cache.mkdir()
            env = {**os.environ, "CENTROID_FE_CACHE": str(cache)}
            pair = {}
            for phase in ("cold", "warm"):
                cmd = [*_command(), "report", "--out", str(base / f"report{i}.pdf"), "--quiet"]
                if tiny:
                    cmd.append("--tiny")
                t0 = time.perf_counter()
                proc = subprocess.run(
                    cmd, env=env, capture_output=True, text=True, timeout=timeout, cwd=base
                )
                pair[f"{phase}_seconds"] = time.perf_counter() - t0
                pair[f"{phase}_returncode"] = proc.returncode
                if proc.returncode != 0:
                    pair[f"{phase}_stderr_tail"] = proc.stderr.strip().splitlines()[-3:]
            runs.append(pair)
    finally:
        if own:
            shutil.rmtree(base, ignore_errors=True)
    cold = statistics.median(p["cold_seconds"] for p in runs)
    warm = statistics.median(p["warm_seconds"] for p in runs)
    return {
        "tiny": tiny,
        "repeat": len(runs),
        "command": " ".join(["centroid-fe", "report", "--quiet"] + (["--tiny"] if tiny else [])),
        "cold_seconds": cold,
        "warm_seconds": warm,
        "speedup": cold / warm if warm > 0 else None,
        "ok": all(p["cold_returncode"] == 0 and p["warm_returncode"] == 0 for p in runs),
        "runs": runs,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    res = time_report(tiny=args.tiny, repeat=args.repeat)
    print(
        f"report{' --tiny' if args.tiny else ''}: cold {res['cold_seconds']:.1f} s, "
        f"warm {res['warm_seconds']:.1f} s (ok={res['ok']})"
    )
    if args.json:
        save_json(args.json, res)
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
