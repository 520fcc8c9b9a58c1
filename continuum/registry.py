"""The registry of continuum models: each solver and what it accepts.

Every model is a solver with one signature::

    solve(problem, material, *, level=..., mesh=None, **keywords) -> Solution

registered under a name with the material and scene options it honours, the
kinds of load it accepts, the solver keywords a comparison may pass, the
finest mesh level worth solving and an estimate of a solve's size.  The three
built-in models register themselves when :mod:`continuum` is imported; a user
model is one :func:`register_model` call away, without editing the package::

    import continuum

    def solve_stiff(problem, material, *, level=2, mesh=None):
        return continuum.solve_cauchy(problem, material, level=level, mesh=mesh)

    continuum.register_model("stiff", solve_stiff, options=("young", "poisson", "plane"))
    continuum.get_model("stiff").solve(problem, material, level=1)
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from .budget import Estimate, lagrange_estimate
from .problem import ContinuumError, EdgeLoad, Material, PatchLoad, PointLoad, Problem
from .solution import Solution

__all__ = [
    "ModelEntry",
    "register_model",
    "get_model",
    "model_names",
    "OPTIONS",
    "LOAD_KINDS",
]

#: material and scene options a model may honour
OPTIONS = ("young", "poisson", "plane", "length", "mindlin", "degree")
#: kinds of prescribed displacement: rigid patch, single point, whole side
LOAD_KINDS = ("patch", "point", "edge")

_KIND = {PatchLoad: "patch", PointLoad: "point", EdgeLoad: "edge"}

Solver = Callable[..., Solution]
Estimator = Callable[..., Estimate]


@dataclass(frozen=True)
class ModelEntry:
    """One registered continuum model.

    Attributes
    ----------
    name : str
    solver : callable
        ``solver(problem, material, *, level, mesh=None, **keywords) -> Solution``.
    options : frozenset of str
        Material and scene options the model honours (from :data:`OPTIONS`);
        the fields of :class:`~continuum.problem.Material` not listed are
        ignored by the solver.
    loads : frozenset of str
        Load kinds it accepts (from :data:`LOAD_KINDS`).
    keywords : frozenset of str
        Solver keywords :meth:`solve` passes on; others are left out, since a
        comparison passes one set of keywords to every model.
    max_level : int or None
        Finest mesh level worth solving (cost grows too fast beyond), or none.
    estimate : callable or None
        ``estimate(problem, level, **keywords) -> Estimate``; ``None`` uses a P1
        Lagrange count on the same mesh, a lower bound for any element.
    summary : str
        One line for listings.
    """

    name: str
    solver: Solver
    options: frozenset[str]
    loads: frozenset[str]
    keywords: frozenset[str] = frozenset()
    max_level: int | None = None
    estimate: Estimator | None = None
    summary: str = ""

    def accepts(self, option: str) -> bool:
        """Whether the model honours a material or scene option."""
        return option in self.options

    def check_loads(self, problem: Problem, *, force_point: bool = False) -> None:
        """Refuse a problem with a load kind the model does not accept (key ``continuum.load``).

        A point load is also accepted when the model takes ``force_point`` and
        it is set (the solver then prescribes it at one node, with a warning).
        """
        for i, load in enumerate(problem.loads):
            kind = _KIND.get(type(load))
            if kind is None:
                raise ContinuumError(f"loads[{i}]: unknown load type {type(load).__name__}")
            if kind in self.loads:
                continue
            if kind == "point" and force_point and "force_point" in self.keywords:
                continue
            raise ContinuumError(
                f"loads[{i}]: the {self.name} model does not accept a {kind} load "
                f"(it takes {sorted(self.loads)})",
                key="continuum.load",
            )

    def size(self, problem: Problem, level: int, **keywords: Any) -> Estimate:
        """DOFs and memory of a solve at ``level`` (see :mod:`continuum.budget`)."""
        kw = self._keywords(keywords)
        if self.estimate is None:
            return lagrange_estimate(problem, level, degree=1)
        return self.estimate(problem, level, **kw)

    def solve(
        self,
        problem: Problem,
        material: Material,
        *,
        level: int = 2,
        mesh: Any = None,
        **keywords: Any,
    ) -> Solution:
        """Check the loads, then call the solver with the keywords it takes."""
        kw = self._keywords(keywords)
        self.check_loads(problem, force_point=bool(kw.get("force_point", False)))
        return self.solver(problem, material, level=level, mesh=mesh, **kw)

    def _keywords(self, keywords: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in keywords.items() if k in self.keywords}


_REGISTRY: dict[str, ModelEntry] = {}


def _names(values: Iterable[str], allowed: tuple[str, ...], what: str) -> frozenset[str]:
    if isinstance(values, str):
        values = (values,)
    out = frozenset(values)
    bad = sorted(out - set(allowed))
    if bad:
        raise ContinuumError(f"{what} {bad} unknown; pick from {list(allowed)}")
    return out


def _check_signature(name: str, solver: Solver) -> None:
    if not callable(solver):
        raise ContinuumError(f"model {name!r}: the solver must be callable (got {solver!r})")
    try:
        params = inspect.signature(solver).parameters
    except (TypeError, ValueError):  # a builtin without a signature: trust it
        return
    kinds = [p.kind for p in params.values()]
    positional = [
        p for p in params.values() if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
    ]
    takes_var = inspect.Parameter.VAR_KEYWORD in kinds
    if len(positional) < 2 and inspect.Parameter.VAR_POSITIONAL not in kinds:
        raise ContinuumError(
            f"model {name!r}: the solver must take (problem, material, *, level, mesh, ...)"
        )
    missing = [k for k in ("level", "mesh") if k not in params and not takes_var]
    if missing:
        raise ContinuumError(
            f"model {name!r}: the solver has no keyword {missing}; give it the signature "
            "solve(problem, material, *, level, mesh=None, ...)"
        )


def register_model(
    name: str,
    solver: Solver,
    *,
    options: Iterable[str] = ("young",),
    loads: Iterable[str] = ("patch", "edge"),
    keywords: Iterable[str] = (),
    max_level: int | None = None,
    estimate: Estimator | None = None,
    summary: str = "",
    replace: bool = False,
) -> ModelEntry:
    """Register a continuum model under ``name``.

    Parameters
    ----------
    name : str
        Identifier (letters, digits, underscores), as a scene's ``models`` list spells it.
    solver : callable
        ``solver(problem, material, *, level, mesh=None, **keywords) -> Solution``.
    options : iterable of str
        Material and scene options it honours, from :data:`OPTIONS`.
    loads : iterable of str
        Load kinds it accepts, from :data:`LOAD_KINDS`.
    keywords : iterable of str
        Solver keywords a caller may pass through :meth:`ModelEntry.solve`.
    max_level : int, optional
        Finest mesh level worth solving.
    estimate : callable, optional
        ``estimate(problem, level, **keywords) -> Estimate``.
    summary : str
    replace : bool
        Replace an existing entry of that name (refused otherwise).

    Returns
    -------
    ModelEntry
    """
    if not (isinstance(name, str) and name.isidentifier()):
        raise ContinuumError(f"model name must be an identifier like 'my_model' (got {name!r})")
    if name in _REGISTRY and not replace:
        raise ContinuumError(
            f"a model named {name!r} is already registered; pick another name or pass replace=True"
        )
    _check_signature(name, solver)
    if max_level is not None and (int(max_level) != max_level or max_level < 1):
        raise ContinuumError(f"model {name!r}: max_level must be an integer >= 1 (or None)")
    entry = ModelEntry(
        name=name,
        solver=solver,
        options=_names(options, OPTIONS, "options"),
        loads=_names(loads, LOAD_KINDS, "load kinds"),
        keywords=frozenset(keywords),
        max_level=None if max_level is None else int(max_level),
        estimate=estimate,
        summary=str(summary),
    )
    if not entry.loads:
        raise ContinuumError(f"model {name!r} must accept at least one load kind")
    _REGISTRY[name] = entry
    return entry


def get_model(name: str) -> ModelEntry:
    """The entry registered under ``name`` (key ``continuum.models`` if unknown)."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ContinuumError(
            f"continuum model {name!r} unknown; pick one of {list(_REGISTRY)}",
            key="continuum.models",
        ) from None


def model_names() -> tuple[str, ...]:
    """Names of the registered models, in registration order."""
    return tuple(_REGISTRY)
