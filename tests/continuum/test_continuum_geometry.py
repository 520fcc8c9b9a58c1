"""Effective-boundary geometry: moved domain edges, patch reach, degenerate patches,
and meshes that conform to patches of any width at any offset."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from continuum import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
    grid_lines,
    patch_box,
    patch_elements,
    solve_cauchy,
    solve_gradient,
    solve_homogenized,
    square_mesh,
)
from continuum.mesh import DEFAULT_DIVISIONS

A = 1.0
N = 6
CELLS = Rectangle(-0.5, N - 0.5, -0.5, N - 0.5)
U = 0.1


def corner_patches(domain: Rectangle, half: float, reach: bool = True) -> Problem:
    """Leaders at the bottom-left and top-right nodes, each reaching its two sides."""
    rl = ("left", "bottom") if reach else ()
    rr = ("right", "top") if reach else ()
    return Problem(
        domain,
        (
            PatchLoad((0.0, 0.0), half, (-U, -U), reach=rl),
            PatchLoad((N - 1.0, N - 1.0), half, (U, U), reach=rr),
        ),
    )


def test_grown_moves_every_side_and_refuses_a_collapse():
    g = CELLS.grown(0.25)
    assert (g.x0, g.x1, g.y0, g.y1) == (-0.75, N - 0.25, -0.75, N - 0.25)
    s = CELLS.grown(-0.4)
    assert (s.x0, s.x1) == pytest.approx((-0.1, N - 0.9))
    for bad in (-N / 2, -10.0, float("nan")):
        with pytest.raises(ContinuumError, match="leaves no domain") as err:
            CELLS.grown(bad)
        assert err.value.key == "continuum.offset"


def test_zero_patch_keeps_the_quarter_cell_outside_a_corner_node():
    load = PatchLoad((0.0, 0.0), 0.0, (-U, -U), reach=("left", "bottom"))
    assert patch_box(load, CELLS) == (-0.5, 0.0, -0.5, 0.0)
    # with the edge moved out, the patch still runs from the node to the corner
    assert patch_box(load, CELLS.grown(0.3)) == pytest.approx((-0.8, 0.0, -0.8, 0.0))
    # without reach, the plain square clipped to the domain (as before)
    assert patch_box(PatchLoad((0.0, 0.0), 0.2, (U, 0.0)), CELLS) == (-0.2, 0.2, -0.2, 0.2)
    assert patch_box(PatchLoad((0.0, 0.0), 0.5, (U, 0.0)), CELLS) == (-0.5, 0.5, -0.5, 0.5)


@pytest.mark.parametrize(
    "load, shape",
    [
        (PatchLoad((2.0, 2.0), 0.0, (U, 0.0)), "a point"),
        (PatchLoad((0.0, 2.0), 0.0, (U, 0.0), reach=("left",)), "a segment"),
        (PatchLoad((0.0, 0.0), 0.0, (U, 0.0), reach=("bottom",)), "a segment"),
    ],
)
@pytest.mark.parametrize("solver", ["cauchy", "homogenized"])
def test_degenerate_patches_are_refused_by_second_order_models(load, shape, solver, monkeypatch):
    import continuum.cauchy
    import continuum.homogenized

    problem = Problem(CELLS, (load, EdgeLoad("right")))

    def no_mesh(*args, **kwargs):
        raise AssertionError("the refusal must come before any mesh is built")

    for module in (continuum.cauchy, continuum.homogenized):
        monkeypatch.setattr(module, "square_mesh", no_mesh)
    solve = solve_cauchy if solver == "cauchy" else solve_homogenized
    with pytest.raises(ContinuumError, match=shape) as err:
        solve(problem, Material(), level=0)
    assert err.value.key == "continuum.patch"


def test_patch_outside_the_domain_names_the_key():
    with pytest.raises(ContinuumError, match="does not overlap") as err:
        patch_box(PatchLoad((20.0, 20.0), 0.5, (U, 0.0)), CELLS)
    assert err.value.key == "continuum.patch"


@pytest.mark.parametrize("solve", [solve_cauchy, solve_homogenized])
def test_zero_corner_patches_solve_and_hold_the_quarter_cells(solve):
    problem = corner_patches(CELLS, 0.0)
    sol = solve(problem, Material(), level=0)
    quarter = np.array([[-0.5, -0.5], [-0.25, -0.1], [0.0, 0.0], [-0.5, 0.0]])
    assert np.allclose(sol.evaluate(quarter), -U, atol=1e-12)
    assert np.allclose(sol.evaluate(N - 1.0 - quarter), U, atol=1e-12)
    inside = sol.evaluate(np.array([[0.3, 0.3]]))
    assert np.all(np.abs(inside) < U - 1e-3)  # free material just past the node


def test_reach_changes_the_field_only_when_the_patch_stops_short_of_the_edge():
    # patch 0.5 on the cells domain already reaches the edges: reach changes nothing
    a = solve_homogenized(corner_patches(CELLS, 0.5, reach=False), level=0)
    b = solve_homogenized(corner_patches(CELLS, 0.5, reach=True), level=0)
    assert np.array_equal(a.u, b.u)
    c = solve_homogenized(corner_patches(CELLS, 0.2, reach=False), level=0)
    d = solve_homogenized(corner_patches(CELLS, 0.2, reach=True), level=0)
    corner = np.array([[-0.5, -0.5]])
    assert np.allclose(d.evaluate(corner), -U, atol=1e-12)
    assert not np.allclose(c.evaluate(corner), -U, atol=1e-4)


def test_second_gradient_accepts_point_and_segment_patches():
    problem = Problem(
        CELLS,
        (
            PatchLoad((0.0, 0.0), 0.0, (-U, 0.0)),  # a clamped point
            PatchLoad((N - 1.0, 2.0), 0.0, (U, 0.0), reach=("right",)),  # a clamped segment
        ),
    )
    sol = solve_gradient(problem, Material(), mesh=square_mesh(problem, h0=3.0))
    pts = np.array([[0.0, 0.0], [N - 1.0, 2.0], [N - 0.75, 2.0], [N - 0.5, 2.0]])
    got = sol.evaluate(pts)
    assert np.allclose(got[0], (-U, 0.0), atol=1e-10)
    assert np.allclose(got[1:], (U, 0.0), atol=1e-10)


def _geometries():
    rng = np.random.default_rng(11)
    reaches = [(), ("left", "bottom"), ("left",), ("bottom",)]
    for half, offset in itertools.product([0.0, 0.07, 0.3, 0.5, 0.73], [-0.45, 0.0, 0.31]):
        reach = reaches[int(rng.integers(len(reaches)))]
        if half == 0.0:
            reach = ("left", "bottom")  # keep an area
        yield half, float(offset + rng.uniform(-0.01, 0.01)), reach


@pytest.mark.parametrize("half, offset, reach", list(_geometries()))
@pytest.mark.parametrize("grading", [True, False])
def test_meshes_conform_to_patches_of_any_width_at_any_offset(half, offset, reach, grading):
    domain = CELLS.grown(offset * A)
    loads = (
        PatchLoad((0.0, 0.0), half * A, (-U, -U), reach=reach),
        PatchLoad((2.0, 3.0), max(half, 0.1) * A, (U, 0.0)),  # an interior leader
        PointLoad((N - 1.0, 0.0), (0.0, U)),
    )
    problem = Problem(domain, loads)
    h0 = domain.size / DEFAULT_DIVISIONS
    for level in (0, 1):
        x, y = grid_lines(problem, level=level, grading=grading)
        assert np.all(np.diff(x) > 0) and np.all(np.diff(y) > 0)
        assert np.diff(x).max() <= h0 / 2**level * (1 + 1e-9)
        assert (x[0], x[-1], y[0], y[-1]) == (domain.x0, domain.x1, domain.y0, domain.y1)
        for load in loads[:2]:
            bx0, bx1, by0, by1 = patch_box(load, domain)
            assert {bx0, bx1} <= set(x.tolist()) and {by0, by1} <= set(y.tolist())
        assert N - 1.0 in x and 0.0 in y  # the point load is a node
    mesh = square_mesh(problem, level=1, grading=grading)
    for load in loads[:2]:
        bx0, bx1, by0, by1 = patch_box(load, domain)
        tri = mesh.p[:, mesh.t[:, patch_elements(mesh, load, domain)]]
        area = 0.5 * np.abs(
            (tri[0, 1] - tri[0, 0]) * (tri[1, 2] - tri[1, 0])
            - (tri[0, 2] - tri[0, 0]) * (tri[1, 1] - tri[1, 0])
        )
        assert area.sum() == pytest.approx((bx1 - bx0) * (by1 - by0), rel=1e-12)


def test_errors_name_the_setting_they_are_about():
    cases = [
        (lambda: Material(poisson=0.7), "continuum.poisson"),
        (lambda: Material(young=0.0), "continuum.young"),
        (lambda: Material(plane="shell"), "continuum.plane"),
        (lambda: Material(length=-1.0), "continuum.length"),
        (lambda: PatchLoad((0.0, 0.0), -0.1, (U, 0.0)), "continuum.patch"),
        (lambda: PatchLoad((0.0, 0.0), float("inf"), (U, 0.0)), "continuum.patch"),
    ]
    for make, key in cases:
        with pytest.raises(ContinuumError) as err:
            make()
        assert err.value.key == key
    with pytest.raises(ContinuumError, match="reach"):
        PatchLoad((0.0, 0.0), 0.1, (U, 0.0), reach=("outside",))
    assert ContinuumError("no key").key is None
