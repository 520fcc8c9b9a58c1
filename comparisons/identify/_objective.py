"""The identification objective: ``rms / U`` of ``u_D - u_C`` as a function of continuum parameters.

An :class:`Objective` holds one scene's discrete equilibrium (or any target field
given at the lattice nodes), one continuum model, and the parameters being
fitted. ``objective(values, level)`` solves the model with the scene's
``[continuum]`` table changed by those values on mesh ``level`` (through the FE
cache, so revisiting a point costs nothing) and returns ``rms / U``.

Fittable parameters (in the scene's units):

========== ======================== ==============================================
name       models                   meaning and bounds
========== ======================== ==============================================
poisson    cauchy, second_gradient  Poisson ratio; (-1, 0.5)
length     second_gradient          the gradient length l, in a; >= 0.01
patch      all                      half-width of the leader patches, in a; >= 0
offset     all                      boundary moved outwards by offset a; > -0.5
                                    (cells domain), >= 0 (nodes domain)
========== ======================== ==============================================
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..engine import ComparisonError, continuum_setup, fe_values, run_discrete
from ..errors import UserError

__all__ = ["PARAMETERS", "Parameter", "IdentifyError", "Objective", "parameters_for"]


class IdentifyError(UserError):
    """An identification that cannot be set up (one line, exit 2)."""


@dataclass(frozen=True)
class Parameter:
    """A fittable continuum parameter: its scene key, the models it applies to, its bounds."""

    name: str
    models: tuple[str, ...]
    lower: float
    upper: float
    #: inclusive lower bound (``patch >= 0``) or open (``poisson > -1``)
    lower_closed: bool = False
    #: the grid's span when the parameter has no finite upper bound
    grid_upper: float | None = None

    def inside(self, lower: float | None = None) -> tuple[float, float]:
        """The closed interval the optimiser may use (open bounds pulled in by 1e-3)."""
        lo = self.lower if lower is None else lower
        lo = lo if self.lower_closed else lo + 1e-3
        hi = self.upper if np.isfinite(self.upper) else float(self.grid_upper)
        hi = hi if not np.isfinite(self.upper) else hi - 1e-3
        return float(lo), float(hi)


PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter("poisson", ("cauchy", "second_gradient"), -1.0, 0.5),
        Parameter("length", ("second_gradient",), 0.01, np.inf, True, 3.0),
        Parameter("patch", ("cauchy", "second_gradient", "homogenized"), 0.0, np.inf, True, 1.0),
        Parameter("offset", ("cauchy", "second_gradient", "homogenized"), -0.5, np.inf, False, 1.0),
    )
}


def parameters_for(model: str, names: Sequence[str], where: str) -> tuple[Parameter, ...]:
    """The parameters ``names`` for ``model``, refusing unknown ones with one line."""
    if not names:
        raise IdentifyError(f"{where}: --fit: name at least one parameter")
    out = []
    for name in names:
        if name not in PARAMETERS:
            raise IdentifyError(
                f"{where}: --fit: unknown parameter {name!r}; fittable: {', '.join(PARAMETERS)}"
            )
        p = PARAMETERS[name]
        if model not in p.models:
            fits = [n for n, q in PARAMETERS.items() if model in q.models]
            raise IdentifyError(
                f"{where}: --fit: {name!r} is not a parameter of the {model} model "
                f"(it has {', '.join(fits)})"
            )
        if name in [q.name for q in out]:
            raise IdentifyError(f"{where}: --fit: {name!r} named twice")
        out.append(p)
    return tuple(out)


@dataclass
class Objective:
    """``rms / U`` of the target field against ``model`` at given parameter values.

    Parameters
    ----------
    scene : Scene
        With a ``[continuum]`` table; its discrete equilibrium is the target
        unless ``target`` is given.
    model : str
    params : tuple of Parameter
    cache : FECache or None
    target : (n, 2) array, optional
        Displacement at the lattice nodes to fit instead of the discrete one.
    """

    scene: Any
    model: str
    params: tuple[Parameter, ...]
    cache: Any = None
    target: np.ndarray | None = None
    evaluations: int = 0
    solves: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        lat = self.scene.model.lattice
        self.points = lat.reference().reshape(-1, 2)
        self.a = float(lat.spacing)
        if self.target is None:
            state = run_discrete(self.scene)
            if state.method != "direct":
                raise IdentifyError(
                    f"{self.scene.source or self.scene.name}: run: not a static equilibrium "
                    "(identification fits the direct equilibrium: every leader held, no "
                    "fracture, no pseudo-leader)"
                )
            self.target = np.asarray(state.positions, dtype=float).reshape(-1, 2) - self.points
            self.time = None
        else:
            self.target = np.asarray(self.target, dtype=float).reshape(-1, 2)
            self.time = None
        self.spec = self.scene.continuum

    def bounds(self, p: Parameter) -> tuple[float, float]:
        """The interval the fit may use for ``p`` (``offset >= 0`` on the nodes domain)."""
        if p.name == "offset" and self.spec.domain == "nodes":
            return dataclasses.replace(p, lower=0.0, lower_closed=True).inside()
        return p.inside()

    # -- parameters -> continuum table
    def spec_at(self, values: Sequence[float]) -> Any:
        changes = {p.name: float(v) for p, v in zip(self.params, values, strict=True)}
        return dataclasses.replace(self.spec, **changes)

    def defaults(self) -> tuple[float, ...]:
        return tuple(float(getattr(self.spec, p.name)) for p in self.params)

    def setup(self, values: Sequence[float]) -> Any:
        try:
            return continuum_setup(self.scene.model, self.spec_at(values), time=self.time)
        except ComparisonError as e:
            raise IdentifyError(f"{self.scene.name}: {e}") from None

    # -- evaluation
    def field(self, values: Sequence[float], level: int) -> tuple[np.ndarray, float]:
        """The model's displacement at the lattice nodes and ``U``."""
        setup = self.setup(values)
        spec = self.spec_at(values)
        fe = fe_values(
            self.model,
            setup,
            self.points,
            level=int(level),
            degree=int(spec.degree),
            force_point=bool(spec.force_point),
            cache=self.cache,
        )
        self.evaluations += 1
        key = (tuple(round(float(v), 12) for v in values), int(level))
        self.solves[key] = fe.cached
        return np.asarray(fe.values, dtype=float)[: len(self.points)], setup.scale

    def residual(self, values: Sequence[float], level: int) -> np.ndarray:
        """``(u_D - u_C) / (U sqrt(n))`` flattened: its 2-norm is ``rms / U``."""
        u, U = self.field(values, level)
        return ((self.target - u) / (U * np.sqrt(len(self.points)))).ravel()

    def rms(self, values: Sequence[float], level: int) -> float:
        return float(np.linalg.norm(self.residual(values, level)))

    def max_error(self, values: Sequence[float], level: int) -> float:
        u, U = self.field(values, level)
        return float(np.max(np.linalg.norm(self.target - u, axis=1)) / U)

    def estimate(self, values: Sequence[float], level: int) -> float:
        """FE error estimate at ``level``: max node difference to ``level + 1``, over ``U``."""
        u0, U = self.field(values, level)
        u1, _ = self.field(values, level + 1)
        return float(np.max(np.linalg.norm(u1 - u0, axis=1)) / U)
