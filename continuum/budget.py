"""What a solve at a refinement level will cost, known before anything is allocated.

Each level halves every mesh size, so the DOF count grows fourfold per level:
a ``refine`` of 50 asks for about ``4**50`` unknowns.  The estimates here count
the vertices, edges and triangles of the level-``L`` mesh from the level-0
grid lines (a few dozen numbers), turn them into DOFs for the element, and
into bytes with a measured cost per DOF; :func:`check_budget` compares that
with the memory the machine has free.

The bytes per DOF were measured as the peak resident memory of whole solves
(assembly, boundary conditions, linear solver) on the opposed-corner problem
of a 12 x 12 lattice: P2 Cauchy and homogenized solves need 1.7-2.2 kB per DOF
from 0.9 to 3.6 million DOFs (AMG), 3.4-3.7 kB at 0.2 million (direct); the
Argyris solve (sparse LU) 12.7 kB at 58 thousand DOFs.  The constants below
sit under those numbers, so a refusal means the solve would not fit.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass

from .mesh import grid_lines
from .problem import ContinuumError, Problem

__all__ = [
    "Estimate",
    "mesh_counts",
    "lagrange_estimate",
    "argyris_estimate",
    "available_memory",
    "check_budget",
    "LAGRANGE_BYTES_PER_DOF",
    "ARGYRIS_BYTES_PER_DOF",
]

#: bytes of peak memory per DOF of a Lagrange solve (lower than measured, see above)
LAGRANGE_BYTES_PER_DOF = 1500.0
#: bytes of peak memory per DOF of an Argyris solve (lower than measured)
ARGYRIS_BYTES_PER_DOF = 8000.0


@dataclass(frozen=True)
class Estimate:
    """Size of one solve: DOFs and peak memory in bytes."""

    ndofs: float
    bytes: float

    def describe(self) -> str:
        return f"about {self.ndofs:.3g} DOFs and {_human(self.bytes)}"


def _human(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} PB"  # pragma: no cover - the loop returns


def mesh_counts(problem: Problem, level: int) -> tuple[float, float, float]:
    """Vertices, edges and triangles of :func:`~continuum.mesh.square_mesh` at ``level``.

    Computed from the level-0 grid lines, so a huge ``level`` costs nothing.
    Floats, because ``4**level`` overflows nothing that way.
    """
    if int(level) != level or level < 0:
        raise ContinuumError(
            f"level must be an integer >= 0 (got {level!r})", key="continuum.refine"
        )
    x, y = grid_lines(problem, level=0)
    k = 2.0 ** min(int(level), 1000)  # beyond that the counts are inf anyway
    nx = (len(x) - 1) * k + 1
    ny = (len(y) - 1) * k + 1
    nv = nx * ny
    nt = 2.0 * (nx - 1) * (ny - 1)
    ne = nv + nt - 1.0  # Euler: V - E + F = 1 for a triangulated rectangle
    return nv, ne, nt


def lagrange_estimate(problem: Problem, level: int, *, degree: int = 2) -> Estimate:
    """Vector P1 / P2 Lagrange solve on the level-``level`` mesh."""
    nv, ne, _ = mesh_counts(problem, level)
    ndofs = 2.0 * (nv + (ne if int(degree) == 2 else 0.0))
    return Estimate(ndofs, ndofs * LAGRANGE_BYTES_PER_DOF)


def argyris_estimate(
    problem: Problem, level: int, *, corner_refinement: int = 6, corner_radius: float = 2.0
) -> Estimate:
    """Vector Argyris solve: 12 DOFs per vertex and 2 per edge.

    The local refinement towards singular points adds about as many
    triangles at every level (it refines a fixed number of element layers);
    that number is counted once on the level-0 mesh.
    """
    nv, ne, nt = mesh_counts(problem, level)
    if corner_refinement > 0:
        try:
            extra_v, extra_t = _refinement_extra(problem, int(corner_refinement), corner_radius)
        except TypeError:  # an unhashable problem (lists for tuples): count without the cache
            extra_v, extra_t = _refinement_extra.__wrapped__(
                problem, int(corner_refinement), corner_radius
            )
        nv, nt = nv + extra_v, nt + extra_t
        ne = nv + nt - 1.0
    ndofs = 12.0 * nv + 2.0 * ne
    return Estimate(ndofs, ndofs * ARGYRIS_BYTES_PER_DOF)


@functools.lru_cache(maxsize=32)
def _refinement_extra(problem: Problem, depth: int, radius: float) -> tuple[float, float]:
    """Vertices and triangles the corner refinement adds to the level-0 mesh."""
    from ._gradient_mesh import refine_towards, singular_points
    from .mesh import square_mesh

    base = square_mesh(problem, level=0)
    refined = refine_towards(base, singular_points(problem), depth, radius=radius)
    return (
        float(refined.p.shape[1] - base.p.shape[1]),
        float(refined.t.shape[1] - base.t.shape[1]),
    )


def available_memory() -> float | None:
    """Bytes of memory available to a new allocation, or ``None`` when unknown.

    ``MemAvailable`` of ``/proc/meminfo`` (Linux), else the physical memory.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PHYS_PAGES")) * float(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_budget(
    estimate: Estimate,
    *,
    what: str,
    key: str | None = "continuum.refine",
    available: float | None = None,
) -> None:
    """Refuse a solve whose estimate exceeds the available memory.

    Parameters
    ----------
    estimate : Estimate
    what : str
        The solve, for the message (``"cauchy at mesh level 50"``).
    key : str, optional
        Key of the raised error.
    available : float, optional
        Bytes available; default :func:`available_memory`.

    Raises
    ------
    ContinuumError
        Naming the estimate and what is available.
    """
    avail = available_memory() if available is None else float(available)
    if math.isfinite(estimate.bytes) and (avail is None or estimate.bytes <= avail):
        return
    have = "unknown" if avail is None else _human(avail)
    raise ContinuumError(
        f"{what} needs {estimate.describe()}, more than the {have} available; "
        "ask for a coarser level",
        key=key,
    )
