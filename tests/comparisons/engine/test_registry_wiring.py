"""A user's continuum model, registered without editing the package, compared like a built-in one.

Also: the scene parser reads the registry when it parses, every continuum
error reaches the user as one line naming the scene file and the key to
change, and the refinement loop of the comparison is ``continuum.refine_pair``.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import continuum
from comparisons.engine import ComparisonError, FECache, compare_scene
from comparisons.scenes import SceneError, load_scene
from continuum import registry

SCENE = """
name = "registry-corners"
description = "6x6 opposed corners (test)"
[lattice]
shape = [6, 6]
order = 1
[[leaders]]
at = [[0, 0]]
motion = {{ velocity = [-0.01, -0.01], until = 50 }}
[[leaders]]
at = [[5, 5]]
motion = {{ velocity = [0.01, 0.01], until = 50 }}
[run]
until = "equilibrium"
[continuum]
models = {models}
{extra}
"""

INTERIOR = """
name = "registry-interior"
description = "6x6, an interior node pulled against a held corner (test)"
[lattice]
shape = [6, 6]
order = 1
[[leaders]]
at = [[0, 0]]
motion = "still"
[[leaders]]
at = [[3, 3]]
motion = { velocity = [0.01, 0.0], until = 50 }
[run]
until = "equilibrium"
[continuum]
models = ["cauchy"]
refine = 0
patch = 0
"""


def write(tmp_path, models='["my_cauchy"]', extra="refine = 0", name="scene.toml"):
    path = tmp_path / name
    path.write_text(SCENE.format(models=models, extra=extra))
    return path


def my_cauchy(problem, material, *, level=2, mesh=None, degree=2, condition=True):
    """A user's model: the Cauchy solver under another name."""
    return continuum.solve_cauchy(
        problem, material, level=level, mesh=mesh, degree=degree, condition=condition
    )


def doubled(problem, material, *, level=2, mesh=None, degree=2, condition=True):
    """Another user model: twice the Cauchy displacement (a made-up law, to tell them apart)."""
    sol = continuum.solve_cauchy(
        problem, material, level=level, mesh=mesh, degree=degree, condition=condition
    )
    return dataclasses.replace(sol, u=2.0 * sol.u)


@pytest.fixture
def user_registry(monkeypatch):
    """The registry with ``my_cauchy`` added; the built-in one is back after the test."""
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    continuum.register_model(
        "my_cauchy",
        my_cauchy,
        options=("young", "poisson", "plane", "degree"),
        loads=("patch", "edge"),
        keywords=("degree", "condition"),
        summary="Cauchy under another name (test)",
        replace=True,
    )
    return registry


def test_a_registered_model_is_parsed_and_compared_like_cauchy(tmp_path, user_registry):
    path = write(tmp_path, models='["cauchy", "my_cauchy"]')
    scene = load_scene(path)
    assert scene.continuum.models == ("cauchy", "my_cauchy")
    cmp = compare_scene(scene, cache=False)
    flat, errors = cmp.flat_metrics(), cmp.flat_errors()
    assert flat["my_cauchy.rms"] == flat["cauchy.rms"] > 0
    for key, value in flat.items():
        if key.startswith("cauchy."):
            assert flat["my_" + key] == value, key
            assert errors["my_" + key] == errors[key], key
    fe = cmp.metrics["models"]["my_cauchy"]["fe"]
    assert fe["refine"] == 0 and fe["level"] == 1
    assert fe["ndofs"] == cmp.metrics["models"]["cauchy"]["fe"]["ndofs"]
    np.testing.assert_array_equal(cmp.u_models["my_cauchy"], cmp.u_models["cauchy"])


def test_the_registry_is_read_when_the_scene_is_parsed(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    path = write(tmp_path)
    with pytest.raises(SceneError) as err:
        load_scene(path)
    assert err.value.key == "continuum.models[0]"
    assert "\n" not in str(err.value) and "'cauchy'" in str(err.value)
    continuum.register_model("my_cauchy", my_cauchy, keywords=("degree",))
    assert load_scene(path).continuum.models == ("my_cauchy",)


def test_an_unknown_model_given_to_compare_is_one_line_naming_continuum_models(tmp_path):
    scene = load_scene(write(tmp_path, models='["cauchy"]'))
    with pytest.raises(ComparisonError) as err:
        compare_scene(scene, models=["my_cauchy"], cache=False)
    msg = str(err.value)
    assert err.value.key == "continuum.models"
    assert "\n" not in msg and msg.startswith(f"{tmp_path / 'scene.toml'}: continuum.models: ")
    assert "'my_cauchy' unknown" in msg


def test_a_user_model_is_cached_under_its_source_and_a_new_solver_misses(tmp_path, user_registry):
    cache = FECache(tmp_path / "cache")
    scene = load_scene(write(tmp_path))
    first = compare_scene(scene, cache=cache)
    assert not first.metrics["models"]["my_cauchy"]["fe"]["cached"]
    again = compare_scene(scene, cache=cache)
    assert again.metrics["models"]["my_cauchy"]["fe"]["cached"]
    assert again.flat_metrics() == first.flat_metrics()

    continuum.register_model("my_cauchy", doubled, keywords=("degree",), replace=True)
    other = compare_scene(scene, cache=cache)
    assert not other.metrics["models"]["my_cauchy"]["fe"]["cached"]
    np.testing.assert_allclose(
        other.u_models["my_cauchy"], 2 * first.u_models["my_cauchy"], rtol=1e-12, atol=1e-15
    )


def test_point_loads_follow_what_each_model_accepts(tmp_path, user_registry):
    with pytest.raises(SceneError) as err:
        load_scene(write(tmp_path, extra='refine = 0\nload = "point"'))
    assert err.value.key == "continuum.load" and "['my_cauchy']" in str(err.value)
    # my_cauchy takes no force_point keyword: it cannot prescribe a point at one node
    with pytest.raises(SceneError) as err:
        load_scene(write(tmp_path, extra='refine = 0\nload = "point"\nforce_point = true'))
    assert err.value.key == "continuum.force_point"
    continuum.register_model(
        "my_pointy", my_cauchy, loads=("patch", "point", "edge"), keywords=("degree",)
    )
    spec = load_scene(write(tmp_path, models='["my_pointy"]', extra='load = "point"')).continuum
    assert spec.models == ("my_pointy",) and spec.load == "point"


def test_the_model_s_finest_level_caps_the_refinement_with_the_warning(tmp_path, user_registry):
    continuum.register_model(
        "my_cauchy", my_cauchy, keywords=("degree",), max_level=1, replace=True
    )
    scene = load_scene(write(tmp_path, models='["cauchy", "my_cauchy"]', extra="tolerance = 1e-9"))
    with pytest.warns(UserWarning) as caught:
        cmp = compare_scene(scene, cache=False, max_level=2)
    texts = sorted(str(w.message) for w in caught)
    assert len(texts) == 2 and texts[0].startswith("cauchy: FE error estimate")
    assert texts[1].startswith("my_cauchy: FE error estimate")
    assert "above the tolerance 1e-09" in texts[1] and "level 1" in texts[1]
    mine, cauchy = (cmp.metrics["models"][m]["fe"] for m in ("my_cauchy", "cauchy"))
    assert (mine["level"], mine["converged"], mine["tolerance"]) == (1, False, 1e-9)
    assert cauchy["level"] == 2 and cauchy["converged"] is False
    assert mine["error_estimate"] > 1e-9


def test_a_tolerance_within_reach_converges_without_a_warning(tmp_path):
    scene = load_scene(write(tmp_path, models='["cauchy"]', extra="tolerance = 0.5"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cmp = compare_scene(scene, cache=False)
    fe = cmp.metrics["models"]["cauchy"]["fe"]
    assert fe["converged"] is True and fe["level"] == 1 and fe["refine"] is None
    assert fe["error_estimate"] <= 0.5


def test_continuum_errors_name_the_file_and_the_key_in_one_line(tmp_path):
    path = tmp_path / "interior.toml"
    path.write_text(INTERIOR)
    scene = load_scene(path)
    with pytest.raises(ComparisonError) as err:  # a patch of no area inside the domain
        compare_scene(scene, cache=False)
    msg = str(err.value)
    assert err.value.key == "continuum.patch"
    assert msg.startswith(f"{path}: continuum.patch: cauchy at mesh level 0: ")
    assert "\n" not in msg and "  " not in msg

    corners = load_scene(write(tmp_path, models='["cauchy"]'))
    with pytest.raises(ComparisonError) as err:  # below what two levels can resolve
        compare_scene(corners, tolerance=1e-14, cache=False)
    assert err.value.key == "continuum.tolerance"
    assert str(err.value).startswith(f"{tmp_path / 'scene.toml'}: continuum.tolerance: cauchy: ")
