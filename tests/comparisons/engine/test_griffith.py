"""Griffith quantities (paper 3.3) on the paper's numbers and constructed cases."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from comparisons.engine._griffith import (
    GriffithError,
    bond_count,
    deformed_area,
    discrete_stress_squared,
    griffith_beta,
    griffith_table,
    paper_breaking_energy,
)
from discrete.lattice import Lattice


def test_paper_numbers_give_its_beta():
    # eq. (3): sigma^2 = 12.5 / 382 ~ 0.03; eq. (6) with E^D ~ 5 and l^2 = 9 -> beta ~ 25.7.
    # The paper rounds E^D to "~5"; with 5 exactly the formula gives 25.47 (E^D = 4.93 gives 25.7).
    s2 = discrete_stress_squared(12.5, 382.0)
    assert s2 == pytest.approx(0.0327, abs=5e-5)
    beta = griffith_beta(s2, 382.0, 5.0, 3)
    assert beta == pytest.approx((12.5 - 5.0) / (12.5 / 382 * 9))
    assert beta == pytest.approx(25.7, rel=0.015)
    assert griffith_beta(s2, 382.0, 4.93, 3) == pytest.approx(25.7, abs=0.01)


def test_paper_breaking_energy_is_the_dee_of_a_bond_at_its_threshold():
    # an orthogonal bond at s_f: (s_f - 1)^2; a diagonal at s_f sqrt2: (s_f sqrt2 - sqrt2)^2 / 2
    s_f = 2.62
    assert paper_breaking_energy(s_f, 1) == pytest.approx((s_f - 1) ** 2)
    assert paper_breaking_energy(s_f, 1) == pytest.approx((s_f * 2**0.5 - 2**0.5) ** 2 / 2)
    assert paper_breaking_energy(s_f, 6) == pytest.approx(6 * 1.62**2)
    assert paper_breaking_energy(1.5, 4, boundary_distance=2.0, alpha=3.0) == pytest.approx(
        3 * 4 * (2 * 0.5) ** 2
    )


def test_beta_needs_a_broken_bond_and_a_stress():
    with pytest.raises(GriffithError):
        griffith_beta(0.03, 382, 5, 0)
    with pytest.raises(GriffithError):
        griffith_beta(0.0, 382, 5, 3)
    with pytest.raises(GriffithError):
        discrete_stress_squared(1.0, 0.0)


def test_deformed_area_of_a_stretched_grid():
    lat = Lattice((5, 4))
    x = lat.reference().copy()
    assert deformed_area(lat.shape, x) == pytest.approx(4 * 3)
    x[..., 0] *= 1.5
    assert deformed_area(lat.shape, x) == pytest.approx(6 * 3)


def test_bond_count_fni_and_sni():
    # FNI n x m: horizontals (n-1) m + verticals n (m-1) + 2 (n-1)(m-1) diagonals
    lat = Lattice((12, 12))
    assert bond_count(lat) == 2 * 11 * 12 + 2 * 11 * 11 == 506
    sni = Lattice((6, 5), order=2)
    assert bond_count(sni, 1) == 5 * 5 + 6 * 4 + 2 * 5 * 4
    assert bond_count(sni, 2) == len(sni.bond_slots[0])


def test_griffith_table_from_constructed_runs():
    lat = Lattice((4, 3))
    x_un = lat.reference().copy()
    x_un[..., 0] *= 1.2  # area 3.6 x 2
    x_cr = x_un.copy()
    broken = np.array(
        [
            [[1, 0], [2, 0]],  # defect
            [[1, 1], [2, 1]],  # broken by the load, held 0.09
            [[1, 0], [2, 1]],  # broken by the load, held 0.11
        ]
    )
    res = SimpleNamespace(
        broken=broken, broken_step=np.array([0, 30, 31]), broken_energy=np.array([0.0, 0.09, 0.11])
    )
    g = griffith_table(
        lat, x_un, x_cr, res, 1.3, energy_crack=0.5, energy_unbroken=0.9, energy_notched=0.8
    )
    assert g.area_unbroken == pytest.approx(7.2)
    assert g.sigma2 == pytest.approx(0.9 / 7.2)
    assert g.l == 2 and g.n_defects == 1
    assert g.breaking_paper == pytest.approx(2 * 0.3**2)
    assert g.breaking_sum == pytest.approx(0.2)
    assert g.beta == pytest.approx((0.9 - 0.5) / (0.125 * 4))
    assert g.balance_sum == pytest.approx(0.7 / 0.9)
    assert g.balance_notched == pytest.approx(0.7 / 0.8)
    assert g.removed_fraction == pytest.approx(1 / bond_count(lat))
    names = [r[0] for r in g.rows()]
    assert "beta" in names and "E_b sum" in names and len(names) == len(set(names))
