"""The discrete model as explicit, validated data (docs/model.md; the scene keys in docs/scenes.md).

A :class:`Model` says *what* is simulated (lattice, initial configuration,
leaders, pseudo-leaders, fracture); :func:`discrete.simulate` and
:func:`discrete.equilibrium` say *how far*. Scene files are parsed into these
objects once (``comparisons.scenes``); no code downstream looks at raw dicts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._errors import ModelError
from .lattice import Lattice, LatticeError
from .leaders import LeaderGroup
from .spectral import spectral_field

__all__ = ["Initial", "Fracture", "Model", "ModelError", "initial_positions"]

INITIAL_KINDS = ("reference", "scaled", "random", "spectral", "file")


@dataclass(frozen=True)
class Initial:
    """Initial configuration ``C^0`` of the true elements.

    ``reference``: ``X``; ``scaled``: ``c + factor (X - c)`` with ``c`` the grid
    centre; ``random``: ``X + default_rng(seed).uniform(-amplitude, amplitude,
    (*shape, d))``; ``spectral``: ``X`` plus a random field whose Fourier
    amplitudes fall as ``|k|^-exponent`` (see :func:`discrete.spectral.spectral_field`),
    scaled so that ``max |x - X| = amplitude``; ``file``: the given ``positions``
    array (loaded at the edge).
    """

    kind: str = "reference"
    factor: float = 1.0
    amplitude: float = 0.0
    seed: int = 0
    positions: np.ndarray | None = field(default=None, compare=False, repr=False)
    exponent: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in INITIAL_KINDS:
            raise ModelError(
                f"initial kind {self.kind!r} unknown; pick one of {list(INITIAL_KINDS)}",
                key="initial.kind",
            )
        if not np.isfinite(self.factor):
            raise ModelError(
                f"initial factor must be finite (got {self.factor!r})", key="initial.factor"
            )
        if not np.isfinite(self.amplitude) or self.amplitude < 0:
            raise ModelError(
                f"initial amplitude must be finite and >= 0 (got {self.amplitude!r})",
                key="initial.amplitude",
            )
        if not np.isfinite(self.exponent):
            raise ModelError(
                f"initial exponent must be finite (got {self.exponent!r})", key="initial.exponent"
            )
        object.__setattr__(self, "exponent", float(self.exponent))
        if self.kind == "file" and self.positions is None:
            raise ModelError("initial kind 'file' needs a positions array", key="initial.path")


def _finite(x: np.ndarray, kind: str, key: str) -> np.ndarray:
    """Refuse a start that overflowed: C^0 must be finite before the first step."""
    if not np.all(np.isfinite(x)):
        raise ModelError(f"initial {kind} configuration is not finite (overflow)", key=key)
    return x


def initial_positions(lattice: Lattice, initial: Initial) -> np.ndarray:
    """True positions of ``C^0``, ``(*shape, d)`` float64."""
    X = lattice.reference()
    if initial.kind == "reference":
        return X
    if initial.kind == "scaled":
        c = X.reshape(-1, lattice.dim).mean(axis=0)
        with np.errstate(over="ignore"):  # an overflow is reported as a ModelError below
            x = c + initial.factor * (X - c)
        return _finite(x, "scaled (factor too large)", "initial.factor")
    if initial.kind == "random":
        rng = np.random.default_rng(initial.seed)
        shape = (*lattice.shape, lattice.dim)
        try:
            x = X + rng.uniform(-initial.amplitude, initial.amplitude, shape)
        except OverflowError:  # numpy refuses a range wider than the largest float
            x = np.full(shape, np.inf)
        return _finite(x, "random (amplitude too large)", "initial.amplitude")
    if initial.kind == "spectral":
        u = spectral_field(
            lattice.shape, initial.exponent, initial.amplitude, initial.seed, lattice.spacing
        )
        return _finite(X + u, "spectral", "initial.amplitude")
    x = np.asarray(initial.positions, dtype=float)
    if x.shape != X.shape:
        raise ModelError(
            f"initial positions must have shape {X.shape} (got {x.shape})", key="initial.path"
        )
    if not np.all(np.isfinite(x)):
        raise ModelError("initial positions must be finite", key="initial.path")
    return x.copy()


@dataclass(frozen=True)
class Fracture:
    """Bond breaking (docs/model.md, "Fracture").

    Parameters
    ----------
    threshold : float
        ``s_f``: a bond breaks when ``|x_k - x_q| > s_f a_b |q - k|``.
    rho : float or None
        ``rho_f``, distance of the crack fictitious element; ``None`` = ``a_b``.
    defects : tuple of bond pairs ``((k, q), ...)``
        Bonds broken at ``t = 0`` (true elements within the interaction range).
    """

    threshold: float
    rho: float | None = None
    defects: tuple[tuple[tuple[int, ...], tuple[int, ...]], ...] = ()

    def __post_init__(self) -> None:
        if not (self.threshold > 0) or np.isnan(self.threshold):
            raise ModelError(
                f"fracture threshold must be > 0 (got {self.threshold!r})",
                key="fracture.threshold",
            )
        if self.rho is not None and (not np.isfinite(self.rho) or self.rho < 0):
            raise ModelError(
                f"fracture rho must be finite and >= 0 (got {self.rho!r})", key="fracture.rho"
            )
        d = tuple(tuple(tuple(int(c) for c in k) for k in pair) for pair in self.defects)
        object.__setattr__(self, "defects", d)

    @property
    def active(self) -> bool:
        """An infinite threshold means no fracture bookkeeping at all."""
        return bool(np.isfinite(self.threshold))


@dataclass(frozen=True)
class Model:
    """Everything the time stepping needs to know.

    Parameters
    ----------
    lattice : Lattice
    initial : Initial
    leaders : tuple of LeaderGroup
    pseudo_leaders : tuple of true element indices
    fracture : Fracture or None
    """

    lattice: Lattice
    initial: Initial = Initial()
    leaders: tuple[LeaderGroup, ...] = ()
    pseudo_leaders: tuple[tuple[int, ...], ...] = ()
    fracture: Fracture | None = None

    def __post_init__(self) -> None:
        lat = self.lattice
        object.__setattr__(self, "leaders", tuple(self.leaders))
        pl = tuple(tuple(int(c) for c in k) for k in self.pseudo_leaders)
        object.__setattr__(self, "pseudo_leaders", pl)
        seen: dict[int, int] = {}
        for g, group in enumerate(self.leaders):
            key = f"leaders[{g}]"
            if group.motion.dim != lat.dim:
                raise ModelError(
                    f"leaders[{g}]: motion has {group.motion.dim} components, "
                    f"lattice is {lat.dim}D",
                    key=key,
                )
            for k in group.indices:
                try:
                    f = lat.flat(k)
                except LatticeError as e:
                    raise ModelError(f"leaders[{g}]: {e}", key=key) from None
                if f in seen:
                    raise ModelError(
                        f"leaders[{g}]: element {list(k)} is already a leader in "
                        f"leaders[{seen[f]}]",
                        key=key,
                    )
                seen[f] = g
        for k in pl:
            if not lat.is_true(k):
                raise ModelError(
                    f"pseudo-leader {list(k)} is not a true element of {list(lat.shape)}",
                    key="run.pseudo_leader",
                )
            if lat.flat(k) in seen:
                raise ModelError(
                    f"pseudo-leader {list(k)} is also a leader", key="run.pseudo_leader"
                )
        if not seen and not pl:
            raise ModelError("the model needs at least one leader or pseudo-leader to start from")
        if self.fracture is not None:
            slot_set = {tuple(o) for o in lat.offsets.tolist()}
            for b, (k, q) in enumerate(self.fracture.defects):
                key = f"fracture.defects[{b}]"
                if not (lat.is_true(k) and lat.is_true(q)):
                    raise ModelError(
                        f"defects[{b}]: {list(k)}-{list(q)} must join true elements", key=key
                    )
                off = tuple(np.subtract(q, k).tolist()) if len(k) == len(q) else ()
                if len(k) != lat.dim or len(q) != lat.dim or off not in slot_set:
                    raise ModelError(
                        f"defects[{b}]: {list(k)}-{list(q)} is not a bond (Chebyshev distance "
                        f"{lat.bond_distances} between two true elements)",
                        key=key,
                    )

    @property
    def fracture_active(self) -> bool:
        return self.fracture is not None and self.fracture.active

    @property
    def rho(self) -> float:
        if self.fracture is None or self.fracture.rho is None:
            return self.lattice.a_b
        return float(self.fracture.rho)

    def x0(self) -> np.ndarray:
        """True positions of ``C^0``, ``(*shape, d)``."""
        return initial_positions(self.lattice, self.initial)
