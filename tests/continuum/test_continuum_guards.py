"""The one refinement loop (refine_pair), size estimates, guards on refine and tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from continuum import (
    TOLERANCE_FLOOR,
    ContinuumError,
    Estimate,
    Material,
    PatchLoad,
    Problem,
    Rectangle,
    check_budget,
    get_model,
    refine_pair,
    square_mesh,
)
from continuum._assemble import build_basis
from continuum._gradient_mesh import new_basis, refine_towards, singular_points

CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
CORNERS = Problem(
    CELLS, (PatchLoad((0.0, 0.0), 0.5, (-0.1, -0.1)), PatchLoad((11.0, 11.0), 0.5, (0.1, 0.1)))
)
U = 0.1
DIRECTION = np.array([[3.0, 4.0], [0.0, 1.0]])  # two probes; the first moves by 5 per unit


class Sequence:
    """A fake solve: at level L the probe values are ``base + 2**-L * DIRECTION``.

    The estimate of the pair (L, L + 1) is then ``5 * 2**-(L + 1) / U``.
    """

    def __init__(self) -> None:
        self.solved: list[int] = []

    def __call__(self, level: int) -> dict:
        self.solved.append(level)
        return {"level": level, "values": 1.0 + 2.0**-level * DIRECTION}


def values(result: dict) -> np.ndarray:
    return result["values"]


def expected(level: int) -> float:
    """Estimate of the pair whose finer level is ``level``."""
    return 5.0 * 2.0**-level / U


def test_fixed_level_solves_that_level_and_the_next():
    seq = Sequence()
    out = refine_pair(seq, scale=U, values=values, level=2)
    assert seq.solved == [2, 3]
    assert out.fine["level"] == 3 and out.coarse["level"] == 2 and out.level == 3
    assert out.error_estimate == pytest.approx(expected(3), rel=1e-14)
    assert out.converged is None and out.refine == 2 and out.tolerance is None


def test_tolerance_loop_stops_at_the_first_pair_that_meets_it():
    seq = Sequence()
    tol = 0.5 * (expected(4) + expected(5))  # met by the pair (4, 5), not by (3, 4)
    out = refine_pair(seq, scale=U, values=values, tolerance=tol, max_level=8)
    assert seq.solved == [0, 1, 2, 3, 4, 5]
    assert out.level == 5 and out.coarse["level"] == 4 and out.converged is True
    assert [lv for lv, _ in out.history] == [1, 2, 3, 4, 5]
    assert out.error_estimate == pytest.approx(expected(5), rel=1e-14) and out.tolerance == tol


def test_tolerance_loop_stops_at_the_cap_with_a_warning():
    seq = Sequence()
    with pytest.warns(UserWarning, match="not reached by level 3"):
        out = refine_pair(seq, scale=U, values=values, tolerance=1e-6, max_level=3)
    assert seq.solved == [0, 1, 2, 3] and out.level == 3 and out.converged is False


def test_a_refine_beyond_memory_is_refused_before_any_solve():
    seq = Sequence()
    cauchy = get_model("cauchy")
    with pytest.raises(ContinuumError, match=r"DOFs") as err:
        refine_pair(
            seq,
            scale=U,
            values=values,
            level=50,
            size=lambda lv: cauchy.size(CORNERS, lv, degree=2),
            label="cauchy",
        )
    assert err.value.key == "continuum.refine"
    assert "level 51" in str(err.value) and "available" in str(err.value)
    assert seq.solved == []


def test_the_memory_guard_follows_the_available_memory():
    size = lambda lv: get_model("cauchy").size(CORNERS, lv, degree=2)  # noqa: E731
    need = size(3).bytes
    seq = Sequence()
    with pytest.raises(ContinuumError, match="refine = 2") as err:
        refine_pair(seq, scale=U, values=values, level=2, size=size, available=0.5 * need)
    assert err.value.key == "continuum.refine" and seq.solved == []
    out = refine_pair(seq, scale=U, values=values, level=2, size=size, available=2 * need)
    assert out.level == 3 and seq.solved == [2, 3]


def test_the_tolerance_loop_is_capped_by_memory():
    size = lambda lv: get_model("cauchy").size(CORNERS, lv, degree=2)  # noqa: E731
    seq = Sequence()
    with pytest.warns(UserWarning, match="memory allows"):
        out = refine_pair(
            seq,
            scale=U,
            values=values,
            tolerance=1e-6,
            max_level=6,
            size=size,
            available=1.01 * size(2).bytes,
        )
    assert seq.solved == [0, 1, 2] and out.converged is False
    with pytest.raises(ContinuumError, match="coarsest pair") as err:
        refine_pair(
            seq, scale=U, values=values, tolerance=1e-6, size=size, available=0.5 * size(1).bytes
        )
    assert err.value.key == "continuum.tolerance"


@pytest.mark.parametrize("tolerance", [0.1 * TOLERANCE_FLOOR, 1e-300, 0.0, -1.0, float("nan")])
def test_a_tolerance_double_precision_cannot_reach_is_refused(tolerance):
    seq = Sequence()
    with pytest.raises(ContinuumError, match="tolerance") as err:
        refine_pair(seq, scale=U, values=values, tolerance=tolerance)
    assert err.value.key == "continuum.tolerance" and seq.solved == []


def test_bad_arguments():
    seq = Sequence()
    with pytest.raises(ContinuumError, match="not both"):
        refine_pair(seq, scale=U, values=values, tolerance=1e-3, level=1)
    with pytest.raises(ContinuumError, match="not both"):
        refine_pair(seq, scale=U, values=values)
    with pytest.raises(ContinuumError) as err:
        refine_pair(seq, scale=U, values=values, level=-1)
    assert err.value.key == "continuum.refine"
    with pytest.raises(ContinuumError, match="scale"):
        refine_pair(seq, scale=0.0, values=values, level=1)
    assert seq.solved == []


def test_check_budget_refuses_what_does_not_fit():
    check_budget(Estimate(10.0, 1e3), what="small", available=1e6)
    with pytest.raises(ContinuumError, match="more than the 1 MB available") as err:
        check_budget(Estimate(1e9, 1e12), what="big", available=1e6, key="continuum.refine")
    assert err.value.key == "continuum.refine"
    with pytest.raises(ContinuumError):
        check_budget(Estimate(float("inf"), float("inf")), what="huge")


@pytest.mark.parametrize("degree", [1, 2])
@pytest.mark.parametrize("level", [0, 1, 2])
def test_lagrange_dof_estimate_is_exact(degree, level):
    basis = build_basis(square_mesh(CORNERS, level=level), degree)
    for name in ("cauchy", "homogenized"):
        assert get_model(name).size(CORNERS, level, degree=degree).ndofs == basis.N


@pytest.mark.parametrize("level", [0, 1])
def test_argyris_dof_estimate_is_close(level):
    mesh = refine_towards(square_mesh(CORNERS, level=level), singular_points(CORNERS), 6, 2.0)
    n = new_basis(mesh, intorder=1).N
    est = get_model("second_gradient").size(CORNERS, level).ndofs
    assert abs(est - n) <= 0.05 * n
    assert get_model("second_gradient").size(CORNERS, 0, corner_refinement=0).ndofs < 0.5 * n


def test_estimates_of_absurd_levels_are_finite_or_inf_without_allocating():
    est = get_model("cauchy").size(CORNERS, 50)
    assert est.ndofs > 1e30
    assert get_model("cauchy").size(CORNERS, 5000).bytes == float("inf")


@pytest.mark.parametrize("name", ["cauchy", "homogenized", "second_gradient"])
def test_each_solver_refuses_a_level_beyond_memory_before_meshing(name, monkeypatch):
    import continuum.mesh

    def no_grid(*args, **kwargs):
        raise AssertionError("the refusal must come before the mesh is built")

    entry = get_model(name)
    entry.size(CORNERS, 0)  # warm the estimate's own level-0 mesh
    monkeypatch.setattr(continuum.mesh, "grid_lines", no_grid)
    with pytest.raises(ContinuumError, match=f"{name} at .*level 50 needs about") as err:
        entry.solve(CORNERS, Material(), level=50)
    assert err.value.key == "continuum.refine"
