"""The discrete half of the paper's convexity claim (Fig 4/5), as measured here.

The paper says the FNI lattice loses boundary convexity around a pulled vertex
and the SNI lattice does not. Under the model rules here (the neighbourhood of range r is
every element within Chebyshev distance r) we measure something else: both
lattices lose convexity near the vertex by about the same amount, while the
continuum half of the claim holds (Cauchy vs second gradient, in
tests/test_compare.py). These tests pin that finding so that a change of the
model that alters it is noticed; the report states it in its Fig 4/5 sections.
"""

from __future__ import annotations

import pytest

from comparisons.engine._metrics import boundary_loop, convexity_defect
from comparisons.scenes import load_scene
from discrete import equilibrium, simulate


def _vertex_defect(name: str, radius: float = 3.0) -> float:
    scene = load_scene(name)
    if scene.run.method == "direct":
        x = equilibrium(scene.model)
    else:
        x = simulate(scene.model, steps=scene.run.steps).positions
    nx, ny = scene.model.lattice.shape
    poly = x.reshape(-1, 2)[boundary_loop((nx, ny))]
    return convexity_defect(poly, centre=x[nx - 1, ny - 1], radius=radius)


@pytest.mark.parametrize("order", ["fni", "sni"])
def test_both_lattices_lose_convexity_near_the_pulled_vertex(order: str) -> None:
    assert _vertex_defect(f"fig5-static-{order}") > 0.2  # units of a; measured 0.261 / 0.271


def test_sni_does_not_keep_the_boundary_convex_contrary_to_the_paper() -> None:
    fni, sni = _vertex_defect("fig5-static-fni"), _vertex_defect("fig5-static-sni")
    assert fni / sni == pytest.approx(0.962, abs=0.01)
    pull = _vertex_defect("fig4-pull-fni") / _vertex_defect("fig4-pull-sni")
    assert 1.0 < pull < 1.5  # measured 1.15: far from "SNI does not lose convexity"
