"""The regression set of ``centroid-fe check``: its cases and how a case's metrics are computed.

Kept apart from the check itself (:mod:`comparisons.studies._check`) so that the
reproducibility measurement (:mod:`comparisons.studies._noise`), which recomputes
cases in worker processes, and the check can both use it without importing
each other.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Case", "REGRESSION_SET", "default_baseline_path", "case_metrics"]


@dataclass(frozen=True)
class Case:
    """One entry of the regression set.

    Attributes
    ----------
    name : str
        Case name in the baseline.
    scene : str
        Shipped scene name (or path).
    subsets : tuple of str
        Named subsets the case belongs to (``"fast"`` runs in CI).
    overrides : dict
        Merged into the scene's TOML tables before parsing (e.g. a smaller
        lattice), so a case can shrink a shipped scene.
    models : tuple of str or None
        Continuum models to compare (``None``: the scene's own).
    """

    name: str
    scene: str
    subsets: tuple[str, ...] = ()
    overrides: dict = field(default_factory=dict)
    models: tuple[str, ...] | None = None

    def as_json(self) -> dict:
        return {
            "name": self.name,
            "scene": self.scene,
            "subsets": list(self.subsets),
            "overrides": self.overrides,
            "models": None if self.models is None else list(self.models),
        }

    @classmethod
    def from_json(cls, d: dict) -> Case:
        models = d.get("models")
        return cls(
            name=d["name"],
            scene=d["scene"],
            subsets=tuple(d.get("subsets", ())),
            overrides=dict(d.get("overrides", {})),
            models=None if models is None else tuple(models),
        )


#: The regression set: small, fast scenes covering FNI/SNI, both continuum
#: comparisons, a spacing other than 1 and a discrete-only 1D evolution. Extend
#: it here, then run ``centroid-fe check --update --measure``.
REGRESSION_SET: tuple[Case, ...] = (
    Case("fig5-static-fni", "fig5-static-fni", ("fast",)),
    Case("fig8-fni", "fig8-fni", ("fast",)),
    Case("appendix-1d-chain", "appendix-1d-chain", ("fast",)),
    Case("fig9-spontaneous", "fig9-spontaneous", ("fast",)),
    Case("fig14-crack-stable", "fig14-crack-stable", ("fast",)),
    Case("fig16-notch", "fig16-notch", ("fast",)),
    # spacing 2 (a_b with it): the units that convert U into a and a^2 must use a
    Case(
        "fig5-static-fni-a2",
        "fig5-static-fni",
        ("fast",),
        overrides={"lattice": {"spacing": 2.0, "boundary_distance": 2.0}},
    ),
    # the Argyris comparisons take about a minute each when not cached (subset "argyris":
    # `centroid-fe check --update --measure --subset argyris` re-measures only them)
    Case("fig5-static-sni", "fig5-static-sni", ("argyris",)),
    Case("fig8-sni", "fig8-sni", ("argyris",)),
)


def default_baseline_path() -> Path:
    """The committed baseline, shipped with the package (``comparisons/studies/data``)."""
    return Path(__file__).resolve().parent / "data" / "baseline_metrics.json"


# ------------------------------------------------------------------ metrics
def _load_case_scene(case: Case, transform=None):
    from ..scenes import load_scene, parse_scene

    scene = load_scene(case.scene)
    if not case.overrides and transform is None:
        return scene
    doc = json.loads(json.dumps(scene.raw))  # deep copy of plain TOML data
    for table, values in case.overrides.items():
        if isinstance(values, dict):
            doc.setdefault(table, {}).update(values)
        else:
            doc[table] = values
    if transform is not None:
        doc = transform(doc)
    return parse_scene(doc, source=scene.source)


def _units(name: str, U: float, a: float, half_perimeter: float) -> float:
    """How much a boundary displacement of ``U`` moves the metric: its tolerance's unit.

    Shape errors are relative to ``U`` already (1); a convexity defect is in
    units of ``a`` (``U / a``); an area is in units of ``a^2`` and moves by about
    the half perimeter (a length) times ``U``, so by ``U half / a^2``.
    """
    leaf = name.split(".", 1)[1] if "." in name else name
    if leaf.startswith("convexity_defect"):
        return U / a
    if leaf == "area":
        return U * half_perimeter / a**2
    return 1.0


def case_metrics(case: Case, *, cache: Any = True, transform=None) -> dict[str, dict]:
    """Compute every metric of a case.

    Parameters
    ----------
    transform : callable, optional
        Applied to the scene's TOML document before parsing (the ulp
        perturbations of :mod:`comparisons.studies._noise`).

    Returns
    -------
    dict
        ``{metric: {"value", "kind", "unit", ["fe_error"]}}``, metric names as
        :meth:`comparisons.engine._compare.Comparison.flat_metrics` (``"cauchy.rms"``,
        ``"discrete.convexity_defect_near.11,11"``, ...); ``unit`` is what the
        metric measures ``U`` in (1 for the discrete numbers).
    """
    from ..engine import compare_scene, discrete_metrics, flatten

    scene = _load_case_scene(case, transform)
    out: dict[str, dict] = {}
    if scene.continuum is None:
        values = flatten(discrete_metrics(scene))
        errors: dict[str, float] = {}
        U = a = half = 1.0
    else:
        cmp = compare_scene(scene, models=case.models, cache=cache)
        values = cmp.flat_metrics()
        errors = cmp.flat_errors()
        U, a = cmp.setup.scale, cmp.metrics["a"]
        lat = scene.model.lattice
        half = a * (lat.shape[0] + lat.shape[1])
    for name, v in values.items():
        if name in errors:
            unit = _units(name, U, a, half)
            out[name] = {"value": v, "kind": "fe", "unit": unit, "fe_error": float(errors[name])}
        else:
            out[name] = {"value": v, "kind": "discrete", "unit": 1.0}
    return out
