"""The figures of a bench document: one matplotlib figure per section that has data.

Drawing only; :func:`comparisons.studies.write_bench` saves them next to
``bench.json`` and the report's performance section embeds them. matplotlib
is imported when a figure is drawn, not when this module is imported.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._bench_sections import fe_error

__all__ = ["bench_figures"]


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
            err = fe_error(seq)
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


def _values(seq) -> np.ndarray:
    """A list with ``None`` (a size whose solve failed) as floats with NaN (a gap)."""
    return np.array([np.nan if v is None else v for v in seq], dtype=float)


def _identified_rows(ident: dict):
    """``(colour index, r, label, rows)`` of every identified series, geometry by geometry."""
    for geometry, res in ident.items():
        for j, (r, per_fit) in enumerate(res["orders"].items()):
            for key, rows in per_fit.items():
                yield j, r, f"{geometry}: {key}", rows


_MARKS = {"block: patch": "o", "block: patch+offset": "^", "leaders: patch": "D",
          "leaders: patch+offset": "v"}  # fmt: skip


def _plot_lattice(fig, data: dict) -> None:
    ident = data.get("identified") or {}
    ax = fig.add_subplot(1, 2 if ident else 1, 1)
    if not ident:
        sizes = np.asarray(data["sizes"], dtype=float)
        for r, rows in data["orders"].items():
            rate = rows["rate_rms"]
            lab = f"r = {r} (rate {rate:.2f})" if rate is not None else f"r = {r}"
            ax.loglog(sizes, rows["rms"], "o-", label=f"rms, {lab}")
            ax.loglog(sizes, rows["max"], "s--", label=f"max, r = {r}")
    # both geometries from the identified rows: same mesh, same U (the corner displacement)
    drawn = set()
    for j, r, label, rows in _identified_rows(ident):
        if r not in drawn:
            drawn.add(r)
            rate = rows["rate_rms_fixed"]
            tail = f" (rate {rate:.2f})" if rate is not None else ""
            ax.loglog(rows["L"], _values(rows["rms_fixed"]), "s--", color=f"C{j}", mfc="none",
                      label=f"r = {r}, fixed: patch 0.5{tail}")  # fmt: skip
        rate, finer = rows["rate_rms"], rows.get("rate_rms_finer")
        tail = f" (rate {rate:.2f}" if rate is not None else " ("
        tail += f", next level {finer:.2f})" if finer is not None else ")"
        ax.loglog(rows["L"], _values(rows["rms"]), _MARKS.get(label, "x") + "-", color=f"C{j}",
                  label=f"r = {r}, {label} identified{tail}")  # fmt: skip
        ax.loglog(rows["L"], _values(rows["rms_finer"]), ":", color=f"C{j}", lw=0.8)
    if ident:
        ax.plot([], [], "k:", lw=0.8, label="dotted: the same on the next FE level")
        ticks = sorted({L for *_, rows in _identified_rows(ident) for L in rows["L"]})
        ax.set_xticks(ticks, [f"{L:g}" for L in ticks])
        ax.minorticks_off()
    ax.set_xlabel("lattice side L")
    ax.set_ylabel("rms |u_D - u_homogenized| / U" if ident else "|u_D - u_homogenized| / U")
    ax.set_title("lattice vs homogenized continuum", fontsize=9)
    ax.legend(fontsize=5)
    if not ident:
        return
    ax = fig.add_subplot(1, 2, 2)
    ticks = set()
    for j, r, label, rows in _identified_rows(ident):
        mk = _MARKS.get(label, "x")
        for name, values in rows["parameters"].items():
            ls = "-" if name == "patch" else ":"
            ax.plot(rows["L"], values, ls, color=f"C{j}", lw=0.8)
            for L, v, src, iv in zip(rows["L"], values, rows["source"],
                                     rows["interval"][name], strict=True):  # fmt: skip
                ticks.add(L)
                if iv is not None:
                    ax.errorbar([L], [v], yerr=[[v - iv[0]], [iv[1] - v]], color=f"C{j}",
                                lw=0.8, capsize=2)  # fmt: skip
                fill = f"C{j}" if src == "identified" else "none"
                ax.plot([L], [v], mk, color=f"C{j}", mfc=fill, ms=5)
            ax.plot([], [], ls + mk, color=f"C{j}", label=f"r = {r}: {name} ({label} fit)")
    ax.set_xscale("log", base=2)
    ax.set_xticks(sorted(ticks))
    ax.get_xaxis().set_major_formatter("{x:g}")
    ax.set_xlabel("lattice side L (filled: identified, open: carried)")
    ax.set_ylabel("value, in units of a")
    ax.set_title("identified geometry", fontsize=9)
    ax.legend(fontsize=5)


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
