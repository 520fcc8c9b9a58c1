"""Limits a scene must respect before any work starts: memory, step counts, TOML depth.

A scene can ask for more than the machine has: a lattice of ``10^10`` elements,
an interaction range whose neighbourhood alone fills the memory, a trajectory
of thousands of frames, a mesh refined fifty times. Allocating first and
failing later ends in a traceback (or in the operating system killing the
process), so the parser estimates what a scene will allocate, in plain Python
integers that cannot overflow, and refuses it with the estimate when it is
more than the memory available now.

The estimates count the big arrays the stepping and the FE solves allocate,
not every temporary: they are lower bounds of the real footprint, so a refusal
is always justified, and a scene that passes may still be tight.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

__all__: list[str] = []

#: Largest step count, release step or time a scene may name: ``2**53``, beyond
#: which consecutive integers are no longer exact doubles, far inside the int64
#: step counters of the kernel (so ``t + steps`` cannot overflow).
MAX_STEP = 2**53
#: Deepest nesting of arrays and tables a scene may use (the deepest entry of
#: the format, a coordinate of a leader's path point, is 5 levels down).
MAX_DEPTH = 32
#: Smallest FE tolerance relative to U: double precision resolves about 1e-16
#: of a displacement and the solvers' residuals stop near 1e-13, so a smaller
#: target can never be met and only refines until the memory is gone.
MIN_TOLERANCE = 1e-12
#: Base intervals across a side of the FE domain at level 0 (the mesh adds
#: patch edges and graded layers on top, so the estimate stays a lower bound).
_FE_BASE_DIVISIONS = 8

_MEMINFO = Path("/proc/meminfo")


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation now, ``None`` if unknown.

    ``MemAvailable`` of ``/proc/meminfo`` (Linux: free memory plus what the
    page cache can give back), else the free physical pages of ``os.sysconf``.
    """
    try:
        for line in _MEMINFO.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def size_text(n: int | float) -> str:
    """``1536`` -> ``"1.5 KiB"``; beyond the exbibytes in powers of ten."""
    units = ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")
    x = float(n)
    u = units[0]
    for u in units:
        if x < 1024 or u == units[-1]:
            break
        x /= 1024
    if u == "bytes":
        return f"{x:.0f} bytes"
    return f"{x:.2g} {u}" if x >= 1e4 else f"{x:.1f} {u}"


def n_slots(dim: int, order: int, neighbourhood: str) -> int:
    """Neighbour slots per element: the Chebyshev ball (or ring) of radius ``order``."""
    ball = (2 * order + 1) ** dim - 1
    return ball - ((2 * order - 1) ** dim - 1) if neighbourhood == "ring" else ball


def lattice_bytes(shape: tuple[int, ...], order: int) -> dict[str, int]:
    """What the lattice and its neighbourhood tables cost, per part, in bytes.

    ``padded``: every true and fictitious element (the state, its copy and the
    padding maps, about ``4 d + 3`` eight-byte words each); ``true``: reference
    and current positions and the index maps of the true elements; ``slots``:
    the offset tables of the neighbourhood (its whole box of side ``2r + 1`` is
    enumerated once).
    """
    d = len(shape)
    padded = math.prod(n + 2 * order for n in shape)
    box = (2 * order + 1) ** d
    return {
        "padded": padded * 8 * (4 * d + 3),
        "true": math.prod(shape) * 8 * (4 * d + 2),
        "slots": box * 8 * (2 * d + 4),
    }


def bond_bytes(shape: tuple[int, ...], order: int, neighbourhood: str) -> int:
    """Per-bond tables (bond ids, intact flags, end points), built for fracture or the DEE."""
    return math.prod(shape) * n_slots(len(shape), order, neighbourhood) * 29


def history_bytes(
    n_true: int, dim: int, steps: int, *, energy: bool, trajectory: bool, every: int
) -> dict[str, int]:
    """The recorded histories: one DEE per step, one position frame every ``every`` steps.

    Frames are gathered chunk by chunk and joined at the end, so the trajectory
    is held twice at its peak.
    """
    frames = steps // every + 2  # step 0, every k-th step, and the last one
    return {
        "energy": 8 * (steps + 1) if energy else 0,
        "trajectory": 2 * frames * n_true * dim * 8 if trajectory else 0,
    }


def fe_dofs(model: str, degree: int, level: int) -> int:
    """Fewest unknowns of an FE solve at ``level`` (two displacement components).

    At least ``8 * 2**level`` intervals per side; Lagrange P1/P2 (Cauchy,
    homogenized) has ``(p n + 1)^2`` nodes per component, the Argyris element
    of the second-gradient model 6 unknowns per vertex and one per edge.
    """
    n = _FE_BASE_DIVISIONS * 2**level
    if model == "second_gradient":
        return 2 * (6 * (n + 1) ** 2 + 3 * n * n)
    return 2 * (degree * n + 1) ** 2


def fe_bytes(model: str, degree: int, level: int) -> int:
    """A lower bound of an FE solve's memory: its sparse matrix (12 bytes per non-zero).

    Non-zeros per row: about 14 for P1, 38 for P2, 108 for Argyris (the
    unknowns of the triangles around a node); the factorisation only adds.
    """
    per_row = 108 if model == "second_gradient" else (14 if degree == 1 else 38)
    return fe_dofs(model, degree, level) * per_row * 12


def too_deep(doc: dict, limit: int = MAX_DEPTH) -> str | None:
    """Key path of the first value nested deeper than ``limit``, ``None`` if none is.

    Walks the document with an explicit stack, so a hostile depth cannot
    exhaust Python's recursion on the way. The key named is where the nesting
    starts: it stops growing inside an array or three tables down.
    """
    stack: list[tuple[object, str, int, bool]] = [(doc, "", 0, True)]
    while stack:
        v, key, depth, grows = stack.pop()
        if depth > limit:
            return key or "scene"
        if isinstance(v, dict):
            for k, c in v.items():
                sub = (f"{key}.{k}" if key else str(k)) if grows else key
                if isinstance(c, dict | list):
                    stack.append((c, sub, depth + 1, grows and sub.count(".") < 2))
        elif isinstance(v, list):
            stack.extend((c, key, depth + 1, False) for c in v if isinstance(c, dict | list))
    return None
