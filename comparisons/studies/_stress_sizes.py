"""The two sizes of the stress studies and the error they raise.

``"fast"`` is what the test suite runs (seconds); ``"large"`` what
``centroid-fe stress`` runs (1e6 steps, bigger lattices, finer meshes).
"""

from __future__ import annotations

from typing import Any

from ..errors import UserError

__all__ = ["SIZES", "StressError"]

SIZES = ("fast", "large")


class StressError(UserError):
    """A stress study cannot run as asked (unknown case or size)."""


def pick(size: str, fast: Any, large: Any) -> Any:
    """``fast`` or ``large`` according to ``size``; an unknown size is a :class:`StressError`."""
    if size not in SIZES:
        raise StressError(f"stress size {size!r} unknown; pick one of {list(SIZES)}")
    return fast if size == "fast" else large
