"""Regression check of the comparison metrics against a committed baseline.

The baseline (``comparisons/studies/data/baseline_metrics.json``, package data)
holds every metric of a
small regression set of scenes (:data:`REGRESSION_SET`) with a tolerance per
metric, set from how much that metric *moves* when the computation is
repeated the way another machine would repeat it (another BLAS kernel, one
thread instead of two, other chunk sizes, ulp-level rounding of the inputs):
``tol = max(SAFETY x spread, floor)``, see :mod:`comparisons.studies._noise`. The
tolerance is about reproducibility, not accuracy: an FE number with a
discretisation error of 1e-4 U still reproduces to about 1e-11 U, so a change
of 1e-6 U in it is a real change of the code.

:func:`run_check` recomputes every case of the baseline and returns a
:class:`CheckReport` (a table of metric, baseline, now, |diff|, tol, status);
:func:`update_baseline` rewrites the file from the current code, measuring the
spreads anew with ``measure=True`` (``centroid-fe check --update --measure``)
and otherwise keeping the spreads stored for each metric.
"""

from __future__ import annotations

import datetime as _dt
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..engine import ComparisonError
from ._cases import REGRESSION_SET, Case, case_metrics, default_baseline_path

__all__ = ["CheckRow", "CheckReport", "with_tolerances", "run_check", "update_baseline"]

log = logging.getLogger(__name__)


def with_tolerances(metrics: dict[str, dict], spreads: dict[str, dict]) -> dict[str, dict]:
    """Each metric with its measured ``spread`` (``None``: not measured) and its ``tol``."""
    from ._noise import tolerance

    out = {}
    for name, m in metrics.items():
        s = spreads.get(name, {})
        spread = s.get("spread")
        entry = dict(m)
        entry["spread"] = spread
        if s.get("worst"):
            entry["worst"] = s["worst"]
        entry["tol"] = tolerance(name, m["kind"], m["value"], spread or 0.0, m["unit"])
        out[name] = entry
    return out


# ------------------------------------------------------------------- report
@dataclass(frozen=True)
class CheckRow:
    """One line of the check table; ``status`` is ``ok``, ``FAIL``, ``missing`` or ``new``."""

    case: str
    metric: str
    baseline: float | None
    now: float | None
    diff: float | None
    tol: float | None
    status: str


@dataclass
class CheckReport:
    """Outcome of :func:`run_check`."""

    rows: list[CheckRow]
    baseline_path: Path
    subset: str | None = None
    errors: dict[str, str] = field(default_factory=dict)

    @property
    def failed(self) -> list[CheckRow]:
        return [r for r in self.rows if r.status in ("FAIL", "missing")]

    @property
    def ok(self) -> bool:
        """No metric moved beyond its tolerance, none vanished, and every case ran."""
        return not self.failed and not self.errors

    def table(self, *, only_moved: bool = False) -> str:
        """Fixed-width table: case, metric, baseline, now, |diff|, tol, status.

        ``only_moved``: just the rows that changed at all (``|diff| > 0``) or are not ok.
        """

        def num(v: float | None) -> str:
            return "-" if v is None else f"{v:.6g}"

        rows = [r for r in self.rows if not only_moved or r.status != "ok" or r.diff]
        head = ("case", "metric", "baseline", "now", "|diff|", "tol", "status")
        body = [
            (r.case, r.metric, num(r.baseline), num(r.now), num(r.diff), num(r.tol), r.status)
            for r in rows
        ]
        widths = [
            max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(head)
        ]
        lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
        lines.append("  ".join("-" * w for w in widths))
        for b in body:
            lines.append("  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)))
        for case, msg in self.errors.items():
            lines.append(f"{case}: ERROR {msg}")
        n_fail = len(self.failed) + len(self.errors)
        moved = sum(1 for r in self.rows if r.diff)
        lines.append(
            f"{len(self.rows)} metrics, {moved} moved, {n_fail} regression(s)"
            + (f" [subset {self.subset}]" if self.subset else "")
        )
        return "\n".join(lines)


def _read_baseline(path: Path) -> dict:
    try:
        doc = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ComparisonError(
            f"{path}: baseline not found; create it with `centroid-fe check --update`"
        ) from None
    except json.JSONDecodeError as e:
        raise ComparisonError(f"{path}: baseline is not valid JSON: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("cases"), list):
        raise ComparisonError(f"{path}: baseline has no 'cases' list")
    return doc


def _subsets(entry: dict) -> list[str]:
    return list(entry.get("case", entry).get("subsets", []))


def _selected(cases: list[dict], subset: str | None) -> list[dict]:
    if subset is None or subset == "all":
        return cases
    chosen = [c for c in cases if subset in _subsets(c)]
    if not chosen:
        names = sorted({s for c in cases for s in _subsets(c)})
        raise ComparisonError(f"no baseline case is in subset {subset!r}; known: {names + ['all']}")
    return chosen


def _compare_case(name: str, base: dict, now: dict) -> list[CheckRow]:
    rows = []
    for metric in sorted(set(base) | set(now)):
        b, n = base.get(metric), now.get(metric)
        if b is None:
            rows.append(CheckRow(name, metric, None, n["value"], None, n.get("tol"), "new"))
            continue
        if n is None:
            rows.append(CheckRow(name, metric, b["value"], None, None, b["tol"], "missing"))
            continue
        diff = abs(float(n["value"]) - float(b["value"]))
        ok = bool(np.isfinite(diff)) and diff <= float(b["tol"])
        rows.append(
            CheckRow(name, metric, b["value"], n["value"], diff, b["tol"], "ok" if ok else "FAIL")
        )
    return rows


def run_check(
    baseline_path: str | Path | None = None, subset: str | None = None, *, cache: Any = True
) -> CheckReport:
    """Recompute the baseline's cases and compare every metric with its tolerance.

    Parameters
    ----------
    baseline_path : path, optional
        Default :func:`default_baseline_path`.
    subset : str, optional
        Only the cases of this subset (e.g. ``"fast"``); ``None``/``"all"``: every case.
    cache : FECache or bool
        FE cache for the comparisons (the cache key contains the code version,
        so a changed solver is re-solved, never read from a stale file).
    """
    path = Path(baseline_path) if baseline_path is not None else default_baseline_path()
    doc = _read_baseline(path)
    rows: list[CheckRow] = []
    errors: dict[str, str] = {}
    for entry in _selected(doc["cases"], subset):
        case = Case.from_json(entry["case"] if "case" in entry else entry)
        try:
            now = case_metrics(case, cache=cache)
        except Exception as e:  # noqa: BLE001 - a case that no longer runs is a regression
            errors[case.name] = f"{type(e).__name__}: {e}"
            log.exception("regression case %s failed", case.name)
            continue
        rows.extend(_compare_case(case.name, entry.get("metrics", {}), now))
    return CheckReport(rows=rows, baseline_path=path, subset=subset, errors=errors)


def update_baseline(
    baseline_path: str | Path | None = None,
    subset: str | None = None,
    *,
    cases: tuple[Case, ...] = REGRESSION_SET,
    cache: Any = True,
    measure: bool = False,
    workers: int = 2,
) -> Path:
    """Recompute the regression set and rewrite the baseline file atomically.

    With ``subset``, only those cases are recomputed; the others keep their
    stored entries (or stay absent). Cases no longer in ``cases`` are dropped.
    With ``measure``, every recomputed case is also run under each
    perturbation of :data:`comparisons.studies._noise.PERTURBATIONS` and the spreads are
    stored anew; otherwise each metric keeps the spread stored for it (a new
    metric gets none, and the floor of its kind, until the next measurement).
    """
    from ..io import json_writer, write_outputs
    from ..provenance import provenance
    from ._noise import FLOORS, PERTURBATIONS, SAFETY, measure_case

    path = Path(baseline_path) if baseline_path is not None else default_baseline_path()
    old: dict[str, dict] = {}
    if path.is_file():
        try:
            old = {c["case"]["name"]: c for c in _read_baseline(path)["cases"]}
        except (ComparisonError, KeyError, TypeError):
            old = {}
    entries = []
    for case in cases:
        if subset not in (None, "all") and subset not in case.subsets:
            if case.name in old:  # outside the subset: keep what is stored, compute nothing
                entries.append({"case": case.as_json(), "metrics": old[case.name]["metrics"]})
            continue
        log.info("computing regression case %s", case.name)
        metrics = case_metrics(case, cache=cache)
        if measure:
            log.info("measuring the spread of case %s", case.name)
            ref = {k: m["value"] for k, m in metrics.items()}
            spreads = measure_case(case.as_json(), ref, workers=workers)
        else:
            stored = old.get(case.name, {}).get("metrics", {})
            spreads = {
                k: {"spread": v.get("spread"), "worst": v.get("worst")} for k, v in stored.items()
            }
        entries.append({"case": case.as_json(), "metrics": with_tolerances(metrics, spreads)})
    doc = {
        "about": (
            "Regression baseline of the comparison metrics. Generated by `centroid-fe check "
            "--update` (comparisons/studies/_check.py: update_baseline), which runs every case of "
            "comparisons.studies.REGRESSION_SET: the discrete scene (direct equilibrium where "
            "possible) and its FE comparisons with the scene's tolerance. `spread` is the "
            "largest movement of the metric over the perturbations "
            f"{', '.join(p.name for p in PERTURBATIONS)} (comparisons/studies/_noise.py; "
            "measured by `centroid-fe check --update --measure`; `worst` names the perturbation "
            "that moved "
            f"it most). tol = max({SAFETY:g} x spread, floor x max(|value|, unit)) with floors "
            + ", ".join(f"{k} {v:g}" for k, v in FLOORS.items())
            + " (residual: absolute); unit is what the metric measures U in. "
            "`centroid-fe check` recomputes and fails when a metric moves beyond its tol."
        ),
        "generated": {
            "command": "centroid-fe check --update"
            + (" --measure" if measure else "")
            + (f" --subset {subset}" if subset not in (None, "all") else ""),
            "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "provenance": provenance(),
        },
        "cases": entries,
    }
    write_outputs(path.parent, {path.name: json_writer(doc)})
    return path
