"""Continuum problem statement on the rectangle, independent of the lattice.

The comparison layer translates a scene's leaders into these objects; the
solvers only ever see a :class:`Problem` and a :class:`Material`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Rectangle",
    "PatchLoad",
    "EdgeLoad",
    "PointLoad",
    "Material",
    "Problem",
    "ContinuumError",
]

PLANES = ("strain", "stress")


SIDES = ("left", "right", "bottom", "top")


class ContinuumError(ValueError):
    """A continuum problem or material is ill posed.

    Parameters
    ----------
    message : str
        What is wrong and what would be right.
    key : str, optional
        The setting the error is about, spelled as in a scene's ``[continuum]``
        table (``"continuum.patch"``, ``"continuum.refine"``, ...), so a caller
        can point at the line to change without parsing the message.
    """

    def __init__(self, message: str, *, key: str | None = None) -> None:
        super().__init__(message)
        self.key = key


@dataclass(frozen=True)
class Rectangle:
    """Axis-aligned domain ``[x0, x1] x [y0, y1]``."""

    x0: float
    x1: float
    y0: float
    y1: float

    def __post_init__(self) -> None:
        vals = (self.x0, self.x1, self.y0, self.y1)
        if not all(np.isfinite(vals)) or not (self.x1 > self.x0 and self.y1 > self.y0):
            raise ContinuumError(f"rectangle needs x0 < x1 and y0 < y1 (got {vals})")

    def grown(self, delta: float) -> Rectangle:
        """The rectangle moved outwards by ``delta`` on every side (inwards if negative).

        This is how an effective boundary is placed: a comparison that puts the
        free edge ``offset * a`` beyond the cell faces builds its domain as
        ``cells.grown(offset * a)``.

        Raises
        ------
        ContinuumError
            (key ``continuum.offset``) when ``delta`` is not finite or shrinks a
            side to nothing.
        """
        delta = float(delta)
        half = 0.5 * min(self.x1 - self.x0, self.y1 - self.y0)
        if not (np.isfinite(delta) and delta > -half):
            raise ContinuumError(
                f"moving the domain edges by {delta!r} leaves no domain (the shorter side is "
                f"{2 * half:g}); use an offset above {-half:g} in the domain's length unit",
                key="continuum.offset",
            )
        return Rectangle(self.x0 - delta, self.x1 + delta, self.y0 - delta, self.y1 + delta)

    @property
    def size(self) -> float:
        return max(self.x1 - self.x0, self.y1 - self.y0)

    @property
    def centre(self) -> np.ndarray:
        return np.array([(self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2])


@dataclass(frozen=True)
class PatchLoad:
    """Rigid displacement prescribed on ``centre + [-half_width, half_width]^2`` ∩ domain.

    ``reach`` names domain sides the patch extends to: towards those sides
    the patch ends at the domain edge instead of at ``centre ± half_width``,
    so the material between a boundary node and the edge moves with it.
    With ``half_width = 0`` and ``reach = ("left", "bottom")`` a patch is the
    rectangle between its centre and the bottom-left corner of the domain; on
    one side only it is a segment, without reach a point.  Such degenerate
    patches are accepted by the strain-gradient model and refused by the
    Cauchy and homogenized models (a point or line displacement has no mesh
    limit in second-order elasticity).
    """

    centre: tuple[float, float]
    half_width: float
    displacement: tuple[float, float]
    reach: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not (np.isfinite(self.half_width) and self.half_width >= 0):
            raise ContinuumError(
                f"patch half_width must be finite and >= 0 (got {self.half_width!r})",
                key="continuum.patch",
            )
        object.__setattr__(self, "reach", tuple(self.reach))
        bad = [s for s in self.reach if s not in SIDES]
        if bad:
            raise ContinuumError(f"patch reach {bad} unknown; pick from {list(SIDES)}")


@dataclass(frozen=True)
class EdgeLoad:
    """Displacement prescribed on a whole side (``left/right/bottom/top``).

    ``clamped=True`` for the second-gradient model also fixes ``du/dn = 0``.
    """

    side: str
    displacement: tuple[float, float] = (0.0, 0.0)
    clamped: bool = True

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ContinuumError(f"edge side {self.side!r} unknown; pick left/right/bottom/top")


@dataclass(frozen=True)
class PointLoad:
    """Displacement prescribed at one point (well posed for the second-gradient model only)."""

    point: tuple[float, float]
    displacement: tuple[float, float]


@dataclass(frozen=True)
class Material:
    """Isotropic material.

    ``young``, ``poisson`` (Cauchy and the local part of the gradient model),
    ``plane`` = strain | stress, ``length`` = ``l`` of the one-length Mindlin
    model (absolute units), ``mindlin`` = optional five constants
    ``(a1, a2, a3, a4, a5)`` of Mindlin's form II replacing the one-length form.
    """

    young: float = 1.0
    poisson: float = 0.0
    plane: str = "strain"
    length: float = 1.0
    mindlin: tuple[float, float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if not (self.young > 0 and np.isfinite(self.young)):
            raise ContinuumError(f"young must be > 0 (got {self.young!r})", key="continuum.young")
        if not (-1.0 < self.poisson < 0.5):
            raise ContinuumError(
                f"poisson must be in (-1, 0.5) (got {self.poisson!r})", key="continuum.poisson"
            )
        if self.plane not in PLANES:
            raise ContinuumError(
                f"plane {self.plane!r} unknown; pick one of {list(PLANES)}", key="continuum.plane"
            )
        if not (self.length >= 0 and np.isfinite(self.length)):
            raise ContinuumError(
                f"length must be >= 0 (got {self.length!r})", key="continuum.length"
            )

    def lame(self) -> tuple[float, float]:
        """Lamé pair ``(lambda, mu)`` for the chosen plane hypothesis."""
        E, nu = self.young, self.poisson
        mu = E / (2 * (1 + nu))
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        if self.plane == "stress":
            lam = 2 * lam * mu / (lam + 2 * mu)
        return lam, mu


@dataclass(frozen=True)
class Problem:
    """Domain plus prescribed displacements; every other boundary part is free."""

    domain: Rectangle
    loads: tuple[PatchLoad | EdgeLoad | PointLoad, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "loads", tuple(self.loads))
        if not self.loads:
            raise ContinuumError("a problem needs at least one prescribed displacement")

    @property
    def scale(self) -> float:
        """``U``: the largest prescribed displacement magnitude."""
        return max(float(np.hypot(*ld.displacement)) for ld in self.loads)
