"""``identify`` from a scene, its JSON document and its profile figure."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..engine import FECache
from ..io import bytes_writer, json_writer, write_outputs
from ..provenance import provenance
from ._fit import Identification, fit
from ._objective import IdentifyError, Objective, parameters_for

__all__ = ["identify", "identify_document", "profile_figure", "write_identification"]

IDENTIFY_FILE = "identify.json"
PROFILE_FILE = "profiles.png"


def identify(
    scene: Any,
    model: str,
    names: Sequence[str],
    *,
    cache: FECache | bool | None = True,
    tolerance: float | None = None,
    target: np.ndarray | None = None,
    level: int | None = None,
) -> Identification:
    """Fit ``names`` of ``model`` to ``scene``'s discrete equilibrium (or to ``target``).

    Raises :class:`IdentifyError` (one line) for a parameter the model does not
    have, a model the scene's ``[continuum]`` table does not name, or a scene
    that is not a static equilibrium.
    """
    where = str(scene.source or scene.name)
    if scene.continuum is None:
        raise IdentifyError(f"{where}: continuum: the scene has no [continuum] table")
    if model not in scene.continuum.models:
        raise IdentifyError(
            f"{where}: continuum.models: {model!r} is not one of the scene's models "
            f"({', '.join(scene.continuum.models)})"
        )
    params = parameters_for(model, list(names), where)
    if cache is True:
        cache = FECache()
    elif cache is False:
        cache = None
    obj = Objective(scene=scene, model=model, params=params, cache=cache, target=target)
    return fit(obj, tolerance=tolerance, level=level)


def identify_document(ident: Identification, scene: Any) -> dict:
    """The ``identify.json`` document."""
    return {
        "scene": scene.name,
        "model": ident.model,
        "fit": list(ident.fit),
        "parameters": ident.parameters,
        "defaults": ident.defaults,
        "rms": ident.rms,
        "max": ident.max,
        "rms_default": ident.rms_default,
        "poisson_2d": ident.poisson_2d,
        "uncertainty": ident.uncertainty,
        "interval": {k: list(v) for k, v in ident.interval.items()},
        "at_bound": ident.at_bound,
        "profiles": {k: [list(p) for p in v] for k, v in ident.profiles.items()},
        "notes": ident.notes,
        "level": ident.level,
        "tolerance": ident.tolerance,
        "error_estimate": ident.error_estimate,
        "grid": [{"values": list(x), "rms": r} for x, r in ident.grid],
        "evaluations": ident.evaluations,
        "seconds": ident.seconds,
        "provenance": provenance(scene.raw),
    }


def profile_figure(ident: Identification, title: str = ""):
    """One panel per fitted parameter: the re-optimised profile, the 1.01 rms line, the interval."""
    from ..figures import figure_style, new_figure

    n = len(ident.profiles)
    with figure_style():
        fig = new_figure((3.4 * n, 2.8))
        fig.set_layout_engine("constrained")
        for k, (name, pts) in enumerate(ident.profiles.items()):
            ax = fig.add_subplot(1, n, k + 1)
            xs, ys = np.array(pts).T
            ax.plot(xs, ys, "o-", ms=3, color="C0", label="profile")
            ax.axhline(1.01 * ident.rms, color="0.5", lw=0.8, ls="--", label="1.01 rms")
            lo, hi = ident.interval[name]
            ax.axvspan(lo, hi, color="C0", alpha=0.12, lw=0)
            ax.axvline(ident.parameters[name], color="C3", lw=0.8)
            ax.set_xlabel(name)
            ax.set_ylabel("rms / U" if k == 0 else "")
            ax.legend(fontsize=7, loc="upper center")
        fig.suptitle(title or ident.model, fontsize=9)
    return fig


def write_identification(ident: Identification, scene: Any, out_dir: str | Path) -> list[Path]:
    """Write ``identify.json`` and ``profiles.png`` into ``out_dir``, all or nothing."""
    import io

    doc = identify_document(ident, scene)
    buf = io.BytesIO()
    profile_figure(ident, f"{scene.name}: {ident.model}").savefig(buf, format="png", dpi=120)
    files = {IDENTIFY_FILE: json_writer(doc), PROFILE_FILE: bytes_writer(buf.getvalue())}
    return write_outputs(out_dir, files)
