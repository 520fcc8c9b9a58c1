"""What a report section is made of and what it gets: the section types, the registry,
the configuration and the context (scene loading, cached runs and comparisons).

A section is built by a function ``SectionBuilder = Callable[[ReportContext],
Section]`` registered with an order key and a title (see :mod:`comparisons.report`).
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..engine import RunRecord, cache_root, cached_run
from ..errors import UserError
from ._figcache import Recipe
from ._prefetch import compare_job

__all__ = [
    "ReportError",
    "ReportConfig",
    "ReportContext",
    "Figure",
    "Recipe",
    "Table",
    "Section",
    "SectionBuilder",
    "register_section",
    "build_late",
    "registered_sections",
    "section_titles",
    "load_extensions",
    "EXTENSION_MODULES",
    "NEAR_RADIUS",
    "fmt",
    "holds",
    "MISSING",
    "NEVER",
]

#: Modules imported before a build so that they can register more sections.
EXTENSION_MODULES: tuple[str, ...] = (
    "comparisons.report._fig4_5",
    "comparisons.report._fig6_7",
    "comparisons.report._fig8",
    "comparisons.report._identified",
    "comparisons.report._fig9_12",
    "comparisons.report._fracture",
    "comparisons.report._appendix",
    "comparisons.report._studies",
    "comparisons.report._performance",
)

#: Radius (units of ``a``) around a loaded vertex within which its convexity defect counts.
NEAR_RADIUS = 3.0


class ReportError(UserError):
    """The report cannot be written (bad output path, nothing to report, ...)."""


# ------------------------------------------------------------- page content


@dataclass
class Figure:
    """A figure of a section: a matplotlib figure or a :class:`Recipe` of one, its caption,
    an optional gallery name.

    A section should hand over a recipe (``Figure(Recipe(builder, *inputs), caption)``):
    the report then builds the figure only when its SVG is not in the cache.
    :attr:`fig` is the built figure either way (a recipe is built on first use).
    """

    source: Any
    caption: str
    gallery: str | None = None

    @property
    def fig(self) -> Any:
        return self.source.figure() if isinstance(self.source, Recipe) else self.source


@dataclass
class Table:
    """A small table: ``rows`` of cells (numbers are formatted).

    ``units``, optional, gives the unit of each column for the appendix of every
    metric and ``report-metrics.csv``: ``"a"`` (the lattice step), ``"U"`` (the
    largest prescribed displacement), ``"steps"``, ``"E(0)"``, ... and ``""`` for
    a dimensionless number or a count; a column without an entry (or ``None``)
    has no stated unit and the appendix prints a dash rather than guess.
    """

    title: str
    columns: list[str]
    rows: list[list[Any]]
    note: str = ""
    units: list[str | None] | None = None


@dataclass
class Section:
    """One catalogue row of the report.

    Attributes
    ----------
    title : str
    claim : str
        What the paper claims (and what the section must show).
    figures : list of Figure
    tables : list of Table
    verdict : bool or None
        Whether the claim holds by the numbers (None: no verdict / failed).
    verdict_text : str
        The rule and the numbers it was applied to.
    parameters : str
        The scene parameters (and any change the report made to them).
    summary : dict
        A few headline numbers for the summary table, ``{name: value}``.
    error : str or None
        Set when the builder failed.
    """

    title: str
    claim: str = ""
    figures: list[Figure] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    verdict: bool | None = None
    verdict_text: str = ""
    parameters: str = ""
    summary: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    seconds: float = 0.0


SectionBuilder = Callable[["ReportContext"], Section]

_REGISTRY: list[tuple[float, str, SectionBuilder]] = []


def register_section(order: float, title: str) -> Callable[[SectionBuilder], SectionBuilder]:
    """Decorator adding a section builder to the report at position ``order``.

    Registering the same title again replaces the earlier builder (re-imports).
    """

    def deco(builder: SectionBuilder) -> SectionBuilder:
        _REGISTRY[:] = [r for r in _REGISTRY if r[1] != title]
        _REGISTRY.append((float(order), title, builder))
        _REGISTRY.sort(key=lambda r: r[0])
        return builder

    return deco


def build_late(builder: Any) -> Any:
    """Mark a section builder to be built after the others (its place in the report stays).

    For a section whose work the helper process does ahead (:mod:`._prefetch`):
    built last, it finds more of that work done instead of waiting for it.
    """
    builder.build_late = True
    return builder


def load_extensions() -> list[str]:
    """Import :data:`EXTENSION_MODULES` that exist; returns the names imported."""
    import importlib
    import importlib.util

    done = []
    for name in EXTENSION_MODULES:
        if importlib.util.find_spec(name) is None:
            continue
        importlib.import_module(name)
        done.append(name)
    return done


def registered_sections() -> list[tuple[float, str, SectionBuilder]]:
    """``(order, title, builder)`` of every section, extensions included, in order."""
    load_extensions()
    return list(_REGISTRY)


def section_titles() -> list[str]:
    """Titles of every section of the report, in order."""
    return [title for _, title, _ in registered_sections()]


# ------------------------------------------------------------------ context


@dataclass(frozen=True)
class ReportConfig:
    """How the report is built.

    Parameters
    ----------
    tiny : bool
        The small fast configuration for CI: the same scenes and discrete runs,
        FE models on the fixed coarsest mesh (level 0, and level 1 for the error
        estimate) instead of the target tolerance, fewer pseudo-leaders and
        oracle steps in the appendix study (fracture sections read it too).
    use_cache : bool
        Reuse cached discrete runs and FE results (``--no-cache`` recomputes).
    cache_dir : Path or None
        Root of the caches (default ``$CENTROID_FE_CACHE`` or ``.cache/centroid-fe``).
    progress : bool or None
        Progress bar; ``None`` = on a terminal only.
    only : tuple of str or None
        Build only the sections whose title contains one of these strings.
    workers : int or None
        Processes rendering the figures not found in the cache (None: one per
        core; 1: render in this process).
    """

    tiny: bool = False
    use_cache: bool = True
    cache_dir: Path | None = None
    progress: bool | None = None
    only: tuple[str, ...] | None = None
    workers: int | None = None

    @property
    def fe_refine(self) -> int | None:
        """FE refinement level forced by the configuration (None: the scene's choice)."""
        return 0 if self.tiny else None


class ReportContext:
    """What a section builder gets: configuration, scene loading, cached runs, progress."""

    def __init__(self, config: ReportConfig, *, status: Callable[[str], None] | None = None):
        self.config = config
        self.cache_dir = Path(config.cache_dir) if config.cache_dir else cache_root()
        self._status = status or (lambda msg: None)
        self._scenes: dict[str, Any] = {}
        self._compare: dict[str, Any] = {}
        self.timings: dict[str, float] = {}
        #: FE work done ahead in a helper process (see :mod:`._prefetch`), or None
        self.prefetch: Any = None

    # -- scenes
    def scene(self, name: str) -> Any:
        """A shipped scene by name (or a path), adapted to the configuration."""
        if name not in self._scenes:
            from ..scenes import load_scene

            scene = load_scene(name)
            if self.config.fe_refine is not None and scene.continuum is not None:
                cont = dataclasses.replace(
                    scene.continuum, refine=self.config.fe_refine, tolerance=None
                )
                scene = dataclasses.replace(scene, continuum=cont)
            self._scenes[name] = scene
        return self._scenes[name]

    def parameters(self, *scenes: Any) -> str:
        """Printable parameters of scenes (the TOML content, flattened)."""
        return "\n".join(_scene_parameters(s, tiny=self.config.tiny) for s in scenes)

    def status(self, msg: str) -> None:
        """Tell the progress display what is being computed."""
        self._status(msg)

    # -- discrete runs
    def run(
        self,
        scene: Any,
        *,
        model: Any = None,
        steps: int | None = None,
        until_equilibrium: bool | None = None,
        tol: float | None = None,
        max_steps: int | None = None,
        record: Sequence[str] | None = None,
        every: int | None = None,
    ) -> RunRecord:
        """Run a scene (or a variant ``model``) as its ``[run]`` table says, cached.

        Keyword arguments override the scene's run settings.
        """
        import discrete

        rs = scene.run
        model = scene.model if model is None else model
        if until_equilibrium is None:
            until_equilibrium = steps is None and rs.until == "equilibrium"
        if steps is None and not until_equilibrium:
            steps = rs.steps
        kw = {
            "steps": None if until_equilibrium else int(steps),
            "until_equilibrium": bool(until_equilibrium),
            "tol": float(rs.tol if tol is None else tol),
            "max_steps": int(rs.max_steps if max_steps is None else max_steps),
            "record": tuple(sorted(set(rs.record if record is None else record) | {"final"})),
            "every": int(rs.every if every is None else every),
        }
        if rs.method == "direct" and record is None and steps is None:
            kw = {"method": "direct"}

        def compute() -> RunRecord:
            t0 = time.perf_counter()
            if kw.get("method") == "direct":
                x = discrete.equilibrium(model)
                return RunRecord(positions=np.asarray(x), t=0, seconds=time.perf_counter() - t0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                res = discrete.simulate(model, **kw)
            return RunRecord.from_result(res, time.perf_counter() - t0)

        self.status(f"{scene.name}: discrete run")
        t0 = time.perf_counter()
        rec = cached_run(model, compute, use_cache=self.config.use_cache, root=self.cache_dir, **kw)
        self.timings[f"run {scene.name}"] = time.perf_counter() - t0
        return rec

    # -- comparisons
    def compare(self, scene: Any) -> Any:
        """``compare_scene(scene)`` once per scene (FE results cached)."""
        if scene.name not in self._compare:
            from ..engine import _compare as _compare

            self.status(f"{scene.name}: discrete equilibrium + FE models")
            t0 = time.perf_counter()
            if self.prefetch is not None:
                self.prefetch.wait(scene.name)
            kw: dict[str, Any] = {}
            if not self.config.use_cache:
                kw["cache"] = False
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                self._compare[scene.name] = _compare.compare_scene(scene, **kw)
            if self.prefetch is not None:
                self.prefetch.done(compare_job(scene))
            self.timings[f"compare {scene.name}"] = time.perf_counter() - t0
        return self._compare[scene.name]


def _flatten(prefix: str, value: Any) -> list[str]:
    if isinstance(value, dict):
        out = []
        for k, v in value.items():
            out += _flatten(f"{prefix}.{k}" if prefix else str(k), v)
        return out
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        out = []
        for n, v in enumerate(value):
            out += _flatten(f"{prefix}[{n}]", v)
        return out
    text = repr(value) if isinstance(value, str) else str(value)
    if len(text) > 70:
        text = text[:67] + "..."
    return [f"{prefix} = {text}"]


def _scene_parameters(scene: Any, *, tiny: bool = False) -> str:
    raw = {k: v for k, v in scene.raw.items() if k != "description"}
    lines = [f"[{scene.name}]"]
    lines += ["  " + s for s in _flatten("", raw) if not s.startswith("name =")]
    if tiny and scene.continuum is not None:
        lines.append(f"  (tiny report: FE on the fixed refinement level {scene.continuum.refine})")
    return "\n".join(lines)


# ------------------------------------------------------------------ helpers


#: What :func:`fmt` prints for a missing value (None or NaN) unless told otherwise.
MISSING = "\u2014"

#: ``fmt(step, missing=NEVER)``: an event (a split, a break) that did not happen.
NEVER = "not reached"


def fmt(value: Any, digits: int = 3, *, missing: str = MISSING) -> str:
    """Compact number formatting for tables and prose.

    A missing value (None or NaN) prints as ``missing`` (an em dash by default,
    :data:`NEVER` for an event that did not happen), never as ``None`` or ``nan``;
    infinities as ``∞``.
    """
    if value is None:
        return missing
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        if not np.isfinite(v):
            return missing if np.isnan(v) else ("\u221e" if v > 0 else "\u2212\u221e")
        if v == 0:
            return "0"
        if 1e-3 <= abs(v) < 1e4:
            return f"{v:.{digits}g}"
        return f"{v:.{max(digits - 1, 1)}e}"
    return str(value)


def holds(flag: bool | None) -> str:
    """Verdict word for tables."""
    return {True: "holds", False: "does NOT hold", None: "no verdict"}[flag]
