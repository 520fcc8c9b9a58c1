"""The model registry: built-in entries, user models, one solver signature."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import continuum
import continuum.registry as registry
from continuum import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
    get_model,
    model_names,
    register_model,
    solve_cauchy,
    solve_gradient,
    solve_homogenized,
    square_mesh,
)

CELLS = Rectangle(-0.5, 11.5, -0.5, 11.5)
CORNERS = Problem(
    CELLS, (PatchLoad((0.0, 0.0), 0.5, (-0.1, -0.1)), PatchLoad((11.0, 11.0), 0.5, (0.1, 0.1)))
)


@pytest.fixture
def scratch_registry(monkeypatch):
    """A copy of the registry, so a test's registrations do not leak."""
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))


def test_builtin_models_register_themselves_with_what_they_accept():
    assert model_names() == ("cauchy", "second_gradient", "homogenized")
    cauchy, grad, hom = (get_model(n) for n in model_names())
    assert cauchy.solver is solve_cauchy
    assert grad.solver is solve_gradient
    assert hom.solver is solve_homogenized
    assert cauchy.options == {"young", "poisson", "plane", "degree"}
    assert grad.options == {"young", "poisson", "plane", "length", "mindlin"}
    assert hom.options == {"young", "degree"}
    assert not hom.accepts("poisson") and not hom.accepts("length")
    assert "point" in grad.loads and "point" not in cauchy.loads and "point" not in hom.loads
    assert grad.max_level == 2 and cauchy.max_level is None


def test_every_builtin_solver_has_the_one_signature():
    for name in model_names():
        params = inspect.signature(get_model(name).solver).parameters
        first, second = list(params)[:2]
        assert (first, second) == ("problem", "material"), name
        assert params["level"].kind is inspect.Parameter.KEYWORD_ONLY, name
        assert params["mesh"].kind is inspect.Parameter.KEYWORD_ONLY, name
        assert params["mesh"].default is None, name


def test_unknown_model_names_the_key_and_the_choices():
    with pytest.raises(ContinuumError, match="pick one of") as err:
        get_model("cosserat")
    assert err.value.key == "continuum.models"


def test_duplicate_name_is_refused_unless_replaced(scratch_registry):
    with pytest.raises(ContinuumError, match="already registered"):
        register_model("cauchy", solve_cauchy, options=("young",))
    entry = register_model("cauchy", solve_cauchy, options=("young",), replace=True)
    assert get_model("cauchy") is entry and entry.options == {"young"}


def test_bad_registrations_are_refused(scratch_registry):
    with pytest.raises(ContinuumError, match="identifier"):
        register_model("my model", solve_cauchy)
    with pytest.raises(ContinuumError, match="options"):
        register_model("m1", solve_cauchy, options=("stiffness",))
    with pytest.raises(ContinuumError, match="load kinds"):
        register_model("m2", solve_cauchy, loads=("line",))

    def no_mesh(problem, material, *, level=0):
        raise AssertionError("never called")

    with pytest.raises(ContinuumError, match="mesh"):
        register_model("m3", no_mesh)

    def one_argument(problem, *, level=0, mesh=None):
        raise AssertionError("never called")

    with pytest.raises(ContinuumError, match="problem, material"):
        register_model("m4", one_argument)
    assert not {"m1", "m2", "m3", "m4"} & set(model_names())


def test_a_user_model_is_solved_through_the_registry(scratch_registry):
    calls = []

    def solve_stiff_cauchy(problem, material, *, level=2, mesh=None, degree=2):
        calls.append((level, degree))
        return solve_cauchy(problem, material, level=level, mesh=mesh, degree=degree)

    register_model(
        "stiff_cauchy",
        solve_stiff_cauchy,
        options=("young", "poisson", "plane", "degree"),
        keywords=("degree",),
        summary="Cauchy under another name",
    )
    assert "stiff_cauchy" in continuum.model_names()
    mat = Material(poisson=0.2)
    mesh = square_mesh(CORNERS, level=0, h0=6.0)
    # keywords the model does not take are left out, as a comparison passes one set to all
    mine = get_model("stiff_cauchy").solve(
        CORNERS, mat, level=0, mesh=mesh, degree=1, condition=False
    )
    ref = solve_cauchy(CORNERS, mat, mesh=mesh, degree=1)
    assert calls == [(0, 1)]
    assert np.array_equal(mine.u, ref.u)
    # the size estimate falls back to a P1 count on the same mesh
    assert get_model("stiff_cauchy").size(CORNERS, 0).ndofs == 2 * square_mesh(CORNERS).p.shape[1]


def test_load_kinds_are_checked_before_solving():
    points = Problem(CELLS, (PointLoad((0.0, 0.0), (0.1, 0.0)), EdgeLoad("right")))
    for name in ("cauchy", "homogenized"):
        with pytest.raises(ContinuumError, match="point load") as err:
            get_model(name).check_loads(points)
        assert err.value.key == "continuum.load"
        get_model(name).check_loads(points, force_point=True)  # the solver then warns
    get_model("second_gradient").check_loads(points)


def test_solve_homogenized_takes_a_material_and_scales_with_young():
    mesh = square_mesh(CORNERS, level=0, h0=6.0)
    bare = solve_homogenized(CORNERS, mesh=mesh)
    unit = solve_homogenized(CORNERS, Material(), mesh=mesh)
    # poisson and length do not enter the homogenized model
    other = solve_homogenized(CORNERS, Material(poisson=0.3, length=5.0), mesh=mesh)
    stiff = solve_homogenized(CORNERS, Material(young=3.0), mesh=mesh)
    assert np.array_equal(bare.u, unit.u) and bare.energy == unit.energy
    assert np.array_equal(other.u, unit.u)
    assert np.allclose(stiff.u, unit.u, atol=1e-12)
    assert stiff.energy == pytest.approx(3.0 * unit.energy, rel=1e-12)
