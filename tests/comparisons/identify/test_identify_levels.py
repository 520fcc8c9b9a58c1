"""How the fit spends its evaluations: coarse levels first, bounds stepped onto, re-fit when finer.

The objectives here are analytic (no FE), with a residual that may depend on the
mesh level, so each test can count what the fit evaluated where.
"""

from __future__ import annotations

import dataclasses as dc
from collections import Counter

import numpy as np
import pytest

from comparisons.identify import PARAMETERS
from comparisons.identify import _fit as F


class Levelled:
    """An objective ``residual(x, level)`` with a per-level evaluation count."""

    def __init__(self, names, residual, estimate=lambda x, level: 0.0, tolerance=1e-3):
        self.params = tuple(PARAMETERS[n] for n in names)
        self.model = "cauchy"
        self.evaluations = 0
        self.calls: Counter = Counter()
        self._r, self._e = residual, estimate
        self.spec = dc.make_dataclass("S", [("tolerance", float), ("plane", str)])(
            tolerance, "strain"
        )

    def bounds(self, p):
        return p.inside()

    def defaults(self):
        return tuple(0.5 for _ in self.params)

    def residual(self, x, level):
        self.evaluations += 1
        self.calls[level] += 1
        return np.atleast_1d(np.asarray(self._r(np.asarray(x), level), dtype=float))

    def rms(self, x, level):
        return float(np.linalg.norm(self.residual(x, level)))

    def max_error(self, x, level):
        return self.rms(x, level)

    def estimate(self, x, level):
        return float(self._e(x, level))


def test_the_local_fit_walks_on_the_coarse_levels_first():
    # the optimum moves a little with the level (as an FE optimum does); far from it the
    # residual saturates, so Gauss-Newton needs several steps to get there
    def residual(x, lv):
        return [0.01, np.arctan(30.0 * (x[0] - 0.3 - 0.002 * lv))]

    obj = Levelled(["patch"], residual)
    ident = F.fit(obj, level=2)
    assert ident.parameters["patch"] == pytest.approx(0.304, abs=1e-5)  # level 2's optimum
    assert obj.calls[1] > 0  # the coarser level did the walking ...
    # ... so the finest level only polishes: its evaluations are few
    fine = Levelled(["patch"], residual)
    old = F.GRID_LEVEL
    try:  # the same fit with no coarser level below the fit's: every step on level 2
        F.GRID_LEVEL = 2
        F.fit(fine, level=2)
    finally:
        F.GRID_LEVEL = old
    local_fine = fine.calls[2] - 9  # minus the grid (9 points on level 2 here)
    assert obj.calls[2] < local_fine, (obj.calls, fine.calls)


def test_an_optimum_at_a_bound_is_stepped_onto_exactly():
    # rms falls towards patch = 0 and length = 0.01 (both lower bounds) like the SNI fit
    obj = Levelled(["length", "patch"], lambda x, lv: [0.04, 0.1 * x[0], 0.2 * x[1]])
    ident = F.fit(obj, level=0)
    assert ident.parameters["patch"] == 0.0 and ident.parameters["length"] == 0.01
    assert ident.at_bound == {"length": True, "patch": True}
    assert any("sits at its bound" in n for n in ident.notes)


def test_the_fit_is_repeated_on_the_finer_mesh_its_optimum_asks_for():
    # rms at the grid's best is large (level 0 suffices), at the optimum small, so the
    # tightened tolerance asks for level 2, where the optimum sits elsewhere
    def residual(x, lv):
        return [1e-3, 5.0 * (x[0] - (0.30 if lv < 2 else 0.32))]

    obj = Levelled(["patch"], residual, estimate=lambda x, lv: 10.0 ** (-2 - lv), tolerance=1e-2)
    ident = F.fit(obj)
    assert ident.level == 2
    assert ident.parameters["patch"] == pytest.approx(0.32, abs=1e-5)
    assert ident.rms == pytest.approx(1e-3, rel=1e-3)


def test_a_profile_point_starts_from_the_line_through_the_last_two():
    bounds = [(0.0, 1.0), (-1.0, 0.5)]
    assert F._predicted((0.2, 0.1), None, 0, 0.3, bounds) == (0.2, 0.1)
    x = F._predicted((0.3, 0.1), (0.2, 0.0), 0, 0.5, bounds)
    assert x == pytest.approx((0.5, 0.3))
    assert F._predicted((0.3, 0.4), (0.2, 0.0), 0, 0.6, bounds) == pytest.approx((0.6, 0.5))
