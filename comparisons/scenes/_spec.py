"""What a parsed scene is: the frozen dataclasses and the keys each table accepts.

Nothing here reads TOML or imports the discrete model at run time: the
constants are what the readers (:mod:`._model`, :mod:`._run`) accept and what
the scene-format documentation lists, so both are checked against one source.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import SceneError, SceneWarning
from ._catalogue import _first_line

if TYPE_CHECKING:  # pragma: no cover - typing only
    from discrete.model import Model

__all__ = [
    "SceneError",
    "SceneWarning",
    "RunSpec",
    "ContinuumSpec",
    "Scene",
    "RECORDS",
    "SCENE_KEYS",
]

RECORDS = ("final", "energy", "trajectory", "broken")
METHODS = ("step", "direct")
DOMAINS = ("cells", "nodes")
LOADS = ("patch", "point")
PLANES = ("strain", "stress")
INITIAL_KINDS = ("reference", "scaled", "random", "spectral", "file")
NEIGHBOURHOODS = ("ball", "ring")
_NAME_RE = re.compile(r"^[^./\\\x00-\x1f][^/\\\x00-\x1f]*$")

_TOP_KEYS = ("name", "description", "lattice", "initial", "leaders", "fracture", "run", "continuum")
_LATTICE_KEYS = ("shape", "order", "spacing", "boundary_distance", "neighbourhood", "weights")
_INITIAL_KEYS = ("kind", "factor", "amplitude", "exponent", "seed", "path")
#: The kinds each initial key is used by (anything else warns that it is ignored).
_INITIAL_ONLY = {
    "factor": ("scaled",),
    "amplitude": ("random", "spectral"),
    "exponent": ("spectral",),
    "seed": ("random", "spectral"),
    "path": ("file",),
}
_LEADER_KEYS = ("at", "edge", "frame", "motion", "release")
_MOTION_KEYS = ("velocity", "until", "path")
_FRACTURE_KEYS = ("threshold", "rho", "defects", "notch")
_RUN_KEYS = ("steps", "until", "tol", "max_steps", "pseudo_leader", "record", "every", "method")
_CONTINUUM_KEYS = (
    "models",
    "domain",
    "load",
    "patch",
    "offset",
    "young",
    "poisson",
    "plane",
    "length",
    "tolerance",
    "refine",
    "degree",
    "mindlin",
    "force_point",
)


#: Every key the parser accepts, per TOML table (``""`` is the top level; the
#: motion table is ``leaders.motion``).
SCENE_KEYS: dict[str, tuple[str, ...]] = {
    "": _TOP_KEYS,
    "lattice": _LATTICE_KEYS,
    "initial": _INITIAL_KEYS,
    "leaders": _LEADER_KEYS,
    "leaders.motion": _MOTION_KEYS,
    "fracture": _FRACTURE_KEYS,
    "run": _RUN_KEYS,
    "continuum": _CONTINUUM_KEYS,
}


# --------------------------------------------------------------- dataclasses
@dataclass(frozen=True)
class RunSpec:
    """How far to run a scene (the ``[run]`` table).

    Parameters
    ----------
    steps : int or None
        Run exactly this many time steps; exclusive with ``until``.
    until : str or None
        ``"equilibrium"``: step until the largest per-step displacement is
        ``<= tol`` (after every motion ended and every release acted), at most
        ``max_steps`` steps.
    tol : float
        Equilibrium tolerance, length units per step for loads of a spacing or
        more; smaller loads scale it down (:func:`discrete.simulate`).
    max_steps : int
        Step limit of an ``until`` run.
    record : tuple of str
        Subset of :data:`RECORDS`; ``"final"`` is always included.
    every : int
        Trajectory stride in steps.
    method : str
        ``"step"`` (time stepping) or ``"direct"`` (the equilibrium as one
        sparse linear solve; requires ``until = "equilibrium"``).
    """

    steps: int | None = None
    until: str | None = None
    tol: float = 1e-10
    max_steps: int = 100_000
    record: tuple[str, ...] = ("final",)
    every: int = 1
    method: str = "step"

    def __post_init__(self) -> None:
        if (self.steps is None) == (self.until is None):
            raise SceneError("<RunSpec>", "steps", "give exactly one of steps and until")
        if self.steps is not None and (isinstance(self.steps, bool) or self.steps < 1):
            raise SceneError("<RunSpec>", "steps", f"must be an integer >= 1 (got {self.steps!r})")
        if self.until not in (None, "equilibrium"):
            raise SceneError("<RunSpec>", "until", f"must be 'equilibrium' (got {self.until!r})")
        if self.method not in METHODS:
            raise SceneError("<RunSpec>", "method", f"pick one of {list(METHODS)}")
        if self.method == "direct" and self.until is None:
            raise SceneError("<RunSpec>", "method", "'direct' needs until = 'equilibrium'")
        rec = tuple(self.record)
        if "final" not in rec:
            rec = ("final", *rec)
        object.__setattr__(self, "record", rec)
        bad = [r for r in rec if r not in RECORDS]
        if bad:
            raise SceneError("<RunSpec>", "record", f"unknown entries {bad}; pick from {RECORDS}")

    @property
    def until_equilibrium(self) -> bool:
        return self.until == "equilibrium"

    def simulate_options(
        self, *, steps: int | None = None, record: tuple[str, ...] | None = None
    ) -> dict[str, Any]:
        """Keyword arguments of :func:`discrete.simulate` for this run.

        ``steps`` replaces the run length (an ``until`` run then becomes a fixed
        number of steps); ``record`` replaces the recorded quantities.
        """
        rec = tuple(self.record if record is None else record)
        kw: dict[str, Any] = {"record": rec, "every": self.every}
        if steps is not None or self.steps is not None:
            kw["steps"] = int(self.steps if steps is None else steps)
        else:
            kw.update(until_equilibrium=True, tol=self.tol, max_steps=self.max_steps)
        return kw


@dataclass(frozen=True)
class ContinuumSpec:
    """The finite-element counterparts of a scene (the ``[continuum]`` table).

    ``patch``, ``offset`` and ``length`` are in units of the lattice spacing ``a``
    (``offset`` moves the continuum's boundary outwards on every side);
    ``tolerance`` is the target FE discretisation error relative to ``U``
    (``None`` when a fixed refinement level ``refine`` is asked for instead).
    """

    models: tuple[str, ...]
    domain: str = "cells"
    load: str = "patch"
    patch: float = 0.5
    offset: float = 0.0
    young: float = 1.0
    poisson: float = 0.0
    plane: str = "strain"
    length: float = 1.0
    tolerance: float | None = 1e-3
    refine: int | None = None
    degree: int = 2
    mindlin: tuple[float, float, float, float, float] | None = None
    force_point: bool = False


@dataclass(frozen=True)
class Scene:
    """A parsed scene.

    Attributes
    ----------
    name : str
        Scene name (used e.g. as the default output directory name).
    description : str
        Free text; its first line is the one-line summary.
    model : discrete.Model
    run : RunSpec
    continuum : ContinuumSpec or None
    source : Path or None
        The file it was read from.
    raw : dict
        The TOML document as read, for echoing in summaries only.
    """

    name: str
    description: str
    model: Model
    run: RunSpec
    continuum: ContinuumSpec | None = None
    source: Path | None = None
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def summary_line(self) -> str:
        return _first_line(self.description)
