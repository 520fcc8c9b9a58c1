"""What a ``centroid-fe bench`` run measures: its sections and their sizes.

:class:`BenchConfig` holds the sizes of one run (``full``, ``quick``, ``tiny``);
:func:`benchmark_module` finds the measurement modules shipped in
``comparisons.studies.benchmarks``, so an installed ``centroid-fe bench`` has
them without a source checkout.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from dataclasses import dataclass
from types import ModuleType

from ..errors import UserError

__all__ = ["SECTIONS", "BenchConfig", "BenchError", "benchmark_module"]

#: The sections of a bench run, in the order they run.
SECTIONS = ("kernel", "fe", "lattice", "claim", "needs", "report")


class BenchError(UserError):
    """A benchmark cannot run as asked (unknown section, missing benchmark script)."""


@dataclass(frozen=True)
class BenchConfig:
    """Sizes of one benchmark run.

    ``full`` is the configuration the published numbers come from, ``quick`` a
    few minutes, ``tiny`` a few seconds (tests: it exercises every code path at
    toy sizes; its times mean nothing).
    """

    name: str
    repeats: int
    kernel_cases: tuple[tuple[int, int, int], ...]
    fe_levels: tuple[int, ...]
    fe_gradient_levels: tuple[int, ...]
    fe_models: tuple[str, ...]
    fe_h3: bool
    lattice_sizes: tuple[int, ...]
    claim_levels: tuple[int, ...]
    claim_scenes: tuple[str, ...]
    needs_large: int
    report_tiny: bool
    cache_tolerance: float | None = None

    @classmethod
    def named(cls, name: str) -> BenchConfig:
        """``"full"``, ``"quick"`` or ``"tiny"``."""
        models = ("cauchy_p1", "cauchy_p2", "homogenized_p2", "second_gradient")
        if name == "full":
            return cls("full", 3, _kernel_cases(None), (0, 1, 2, 3), (0, 1, 2), models, True,
                       (12, 24, 48, 96, 192), (0, 1, 2, 3), ("fig8-fni", "fig8-sni"), 96,
                       False)  # fmt: skip
        if name == "quick":
            return cls("quick", 2, _kernel_cases(50), (0, 1, 2), (0, 1, 2), models, False,
                       (12, 24, 48), (0, 1, 2, 3), ("fig8-fni", "fig8-sni"), 48,
                       True)  # fmt: skip
        if name == "tiny":
            return cls("tiny", 1, ((12, 1, 200), (12, 2, 200)), (0, 1, 2), (0, 1),
                       ("cauchy_p1", "homogenized_p2"), False, (12, 24), (0, 1, 2),
                       ("fig8-fni",), 24, True, 3e-2)  # fmt: skip
        raise BenchError(f"bench configuration {name!r} unknown; pick full, quick or tiny")


def _kernel_cases(max_L: int | None) -> tuple[tuple[int, int, int], ...]:
    cases = benchmark_module("kernel").CASES
    return tuple(tuple(c) for c in cases if max_L is None or c[0] <= max_L)


def benchmark_module(name: str) -> ModuleType:
    """The measurement module ``comparisons.studies.benchmarks.<name>`` (package code)."""
    return importlib.import_module(f"comparisons.studies.benchmarks.{name}")


def parse_only(only: Iterable[str] | str | None) -> tuple[str, ...]:
    """The sections named by ``--only`` (comma separated or a list); all when None."""
    if only is None:
        return SECTIONS
    if isinstance(only, str):
        only = only.split(",")
    picked = tuple(s.strip() for s in only if s.strip())
    bad = [s for s in picked if s not in SECTIONS]
    if bad or not picked:
        raise BenchError(f"--only: unknown sections {bad}; pick from {','.join(SECTIONS)}")
    return picked
