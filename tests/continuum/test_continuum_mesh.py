"""Conforming graded tensor meshes (continuum/mesh.py)."""

from __future__ import annotations

import numpy as np
import pytest

from continuum import (
    ContinuumError,
    EdgeLoad,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
    grid_lines,
    patch_elements,
    patch_nodes,
    square_mesh,
)

CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
NODES = Rectangle(0.0, 11.0, 0.0, 11.0)


def corners(domain: Rectangle, w: float = 0.5) -> Problem:
    return Problem(
        domain, (PatchLoad((0.0, 0.0), w, (-1.0, -1.0)), PatchLoad((11.0, 11.0), w, (1.0, 1.0)))
    )


@pytest.mark.parametrize("domain", [CELLS, NODES])
@pytest.mark.parametrize("w", [0.5, 0.3, 1.7])
def test_patches_are_exact_unions_of_triangles(domain, w):
    problem = corners(domain, w)
    mesh = square_mesh(problem, level=1)
    x, y = grid_lines(problem, level=1)
    for load in problem.loads:
        cx, cy = load.centre
        for v, lines, lo, hi in ((cx, x, domain.x0, domain.x1), (cy, y, domain.y0, domain.y1)):
            for edge in (max(v - w, lo), min(v + w, hi)):
                assert np.min(np.abs(lines - edge)) == 0.0  # exact grid line
        els = patch_elements(mesh, load, domain)
        x0, x1 = max(cx - w, domain.x0), min(cx + w, domain.x1)
        y0, y1 = max(cy - w, domain.y0), min(cy + w, domain.y1)
        area = np.sum(np.abs(np.linalg.det(_jac(mesh)[els]))) / 2
        assert area == pytest.approx((x1 - x0) * (y1 - y0), rel=1e-12)
        nodes = patch_nodes(mesh, load, domain)
        assert len(nodes) > 0
        assert np.array_equal(nodes, patch_nodes(mesh, load))  # domain defaults to the mesh box


def _jac(mesh) -> np.ndarray:
    p = mesh.p[:, mesh.t]
    return np.stack((p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=-1).transpose(1, 0, 2)


def test_point_loads_are_nodes_and_boundaries_named():
    problem = Problem(CELLS, (PointLoad((3.3, 7.1), (1.0, 0.0)), EdgeLoad("left")))
    mesh = square_mesh(problem, level=0)
    assert np.min(np.hypot(mesh.p[0] - 3.3, mesh.p[1] - 7.1)) < 1e-14
    for side, coord, value in (
        ("left", 0, -0.5),
        ("right", 0, 11.5),
        ("bottom", 1, -0.5),
        ("top", 1, 11.5),
    ):
        f = mesh.boundaries[side]
        assert len(f) > 0
        assert np.all(mesh.p[coord, mesh.facets[:, f]] == value)
    assert sum(len(f) for f in mesh.boundaries.values()) == len(mesh.boundary_facets())


def test_each_level_halves_every_interval_and_meshes_are_nested():
    problem = corners(CELLS)
    x0, _ = grid_lines(problem, level=0)
    x1, _ = grid_lines(problem, level=1)
    x2, _ = grid_lines(problem, level=2)
    assert np.allclose(np.diff(x1).reshape(-1, 2), np.diff(x0)[:, None] / 2)
    assert np.allclose(np.diff(x2).reshape(-1, 4), np.diff(x0)[:, None] / 4)
    assert np.all(np.isin(x0, x2))


def test_grading_refines_towards_patch_sides_and_is_symmetric():
    problem = corners(CELLS)
    x, y = grid_lines(problem, level=0)
    assert np.array_equal(x, y)
    assert np.allclose(x, 11.0 - x[::-1])  # point symmetry of the opposed-corner scene
    h = np.diff(x)
    mid = np.argmin(np.abs(0.5 * (x[:-1] + x[1:]) - 5.5))
    assert h[mid] > 4 * h.min()  # much coarser in the middle than at the patch sides
    i = np.flatnonzero(x == 0.5)[0]  # the patch side at x = 0.5
    assert h[i] < h[i + 1] < h[i + 2]  # grows away from it
    flat, _ = grid_lines(problem, level=0, grading=False)
    assert len(flat) < len(x)
    assert np.diff(flat).max() <= CELLS.size / 8 + 1e-12


def test_bad_input_is_rejected():
    with pytest.raises(ContinuumError, match="level"):
        square_mesh(corners(CELLS), level=-1)
    with pytest.raises(ContinuumError, match="h0"):
        square_mesh(corners(CELLS), h0=0.0)
    with pytest.raises(ContinuumError, match="does not overlap"):
        square_mesh(Problem(CELLS, (PatchLoad((20.0, 20.0), 0.5, (1.0, 0.0)),)))
    with pytest.raises(ContinuumError, match="outside"):
        square_mesh(Problem(CELLS, (PointLoad((20.0, 2.0), (1.0, 0.0)),)))
