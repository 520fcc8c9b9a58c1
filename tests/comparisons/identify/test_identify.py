"""Identification: known parameters recovered from synthetic fields; bad inputs refused."""

from __future__ import annotations

import json

import numpy as np
import pytest

from comparisons.cli import main
from comparisons.identify import (
    PARAMETERS,
    IdentifyError,
    Objective,
    identify,
    identify_document,
    poisson_2d,
)
from comparisons.scenes import parse_scene

SCENE = """
name = "corners-6"
[lattice]
shape = [6, 6]
[[leaders]]
at = [[0, 0]]
motion = { path = [[0, 0, 0], [10, -0.2, -0.2]] }
[[leaders]]
at = [[5, 5]]
motion = { path = [[0, 0, 0], [10, 0.2, 0.2]] }
[run]
until = "equilibrium"
[continuum]
models = ["homogenized", "cauchy", "second_gradient"]
tolerance = 1e-2
"""


def scene(text: str = SCENE):
    import tomllib

    return parse_scene(tomllib.loads(text))


def synthetic(sc, model, names, values, level):
    """The model's own nodal field at ``values`` on mesh ``level`` (the "lattice")."""
    params = tuple(PARAMETERS[n] for n in names)
    obj = Objective(sc, model, params, cache=None, target=np.zeros((36, 2)))
    u, _ = obj.field(values, level)
    return u


@pytest.mark.parametrize(
    ("model", "names", "truth", "level"),
    [
        ("homogenized", ("patch",), (0.3,), 0),
        ("cauchy", ("poisson",), (-0.2,), 0),
        ("cauchy", ("poisson", "patch"), (0.2, 0.35), 0),
        ("homogenized", ("offset",), (0.2,), 1),
    ],
)
def test_recovers_known_parameters_from_a_finer_mesh(model, names, truth, level):
    """The model's own field one level finer than the fit uses, recovered to 1e-3."""
    sc = scene()
    target = synthetic(sc, model, names, truth, level=level + 1)
    ident = identify(sc, model, names, cache=False, target=target, level=level)
    for name, want in zip(names, truth, strict=True):
        assert abs(ident.parameters[name] - want) < 1e-3, (name, ident.parameters)
    assert ident.rms < 0.1 * ident.rms_default
    assert ident.level == level
    for name in names:  # an interior optimum with a finite interval around it
        lo, hi = ident.interval[name]
        assert lo <= ident.parameters[name] <= hi and not ident.at_bound[name]
        assert ident.uncertainty[name] == pytest.approx((hi - lo) / 2)
    if "poisson" in names:
        assert ident.poisson_2d == pytest.approx(poisson_2d(ident.parameters["poisson"], "strain"))


class Analytic:
    """An objective with a known residual, to test the fit's bookkeeping without FE."""

    def __init__(self, names, residual):
        import dataclasses as dc

        self.params = tuple(PARAMETERS[n] for n in names)
        self.model = "cauchy"
        self.evaluations = 0
        self._r = residual
        self.spec = dc.make_dataclass("S", [("tolerance", float), ("plane", str)])(1e-3, "strain")

    def bounds(self, p):
        return p.inside()

    def defaults(self):
        return tuple(0.0 for _ in self.params)

    def residual(self, x, level):
        self.evaluations += 1
        return np.atleast_1d(np.asarray(self._r(np.asarray(x)), dtype=float))

    def rms(self, x, level):
        return float(np.linalg.norm(self.residual(x, level)))

    def max_error(self, x, level):
        return self.rms(x, level)

    def estimate(self, x, level):
        return 0.0


def test_interior_optimum_with_its_interval():
    from comparisons.identify import fit

    # rms = sqrt(0.01^2 + (p - 0.3)^2): 1.01 rms is reached at |p - 0.3| = 0.01 sqrt(0.0201)
    ident = fit(Analytic(["patch"], lambda x: [0.01, x[0] - 0.3]), level=0)
    assert ident.parameters["patch"] == pytest.approx(0.3, abs=1e-5)
    assert ident.uncertainty["patch"] == pytest.approx(0.01 * np.sqrt(0.0201), rel=0.05)
    assert not ident.at_bound["patch"] and not ident.notes


def test_flat_parameter_and_optimum_at_a_bound_are_reported():
    from comparisons.identify import fit

    flat = fit(Analytic(["patch"], lambda x: [0.01]), level=0)
    assert flat.at_bound["patch"] and flat.uncertainty["patch"] is None
    assert any("not identifiable" in n for n in flat.notes)
    edge = fit(Analytic(["poisson"], lambda x: [0.01, 0.5 * (x[0] - 0.6)]), level=0)
    assert any("sits at its bound" in n for n in edge.notes)


def test_degenerate_pair_is_reported():
    from comparisons.identify import fit

    # only poisson - (patch - 0.5) / 2 matters: patch alone moves rms, but over its whole
    # range a re-optimised poisson cancels it
    def r(x):
        return [0.01, x[0] - 0.5 * (x[1] - 0.5)]

    ident = fit(Analytic(["poisson", "patch"], r), level=0)
    assert any("degenerate" in n for n in ident.notes), ident.notes


def test_document_has_the_promised_fields():
    sc = scene()
    target = synthetic(sc, "homogenized", ("patch",), (0.3,), level=1)
    ident = identify(sc, "homogenized", ("patch",), cache=False, target=target, level=0)
    doc = json.loads(json.dumps(identify_document(ident, sc)))
    for key in (
        "model",
        "fit",
        "parameters",
        "rms",
        "max",
        "rms_default",
        "uncertainty",
        "profiles",
        "tolerance",
        "evaluations",
        "seconds",
        "at_bound",
        "provenance",
    ):
        assert key in doc, key
    assert doc["profiles"]["patch"] and all(len(p) == 2 for p in doc["profiles"]["patch"])


def test_poisson_2d():
    assert poisson_2d(0.25, "strain") == pytest.approx(1 / 3)
    assert poisson_2d(0.25, "stress") == 0.25


@pytest.mark.parametrize(
    ("model", "fit", "needle"),
    [
        ("homogenized", "poisson", "not a parameter of the homogenized model"),
        ("cauchy", "length", "not a parameter of the cauchy model"),
        ("cauchy", "stiffness", "unknown parameter 'stiffness'"),
        ("cauchy", "patch,patch", "named twice"),
    ],
)
def test_bad_parameters_are_one_line_exit_2(tmp_path, capsys, model, fit, needle):
    path = tmp_path / "s.toml"
    path.write_text(SCENE)
    out = tmp_path / "out"
    assert main(["identify", str(path), "--model", model, "--fit", fit, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and str(path) in err[0]
    assert not out.exists()


def test_model_not_in_the_scene_and_non_static_scene(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(SCENE.replace('"homogenized", "cauchy", "second_gradient"', '"cauchy"'))
    assert main(["identify", str(path), "--model", "homogenized", "--fit", "patch"]) == 2
    assert "not one of the scene's models" in capsys.readouterr().err
    moving = SCENE.replace("[run]", "release = 40\n[run]")
    path.write_text(moving)
    with pytest.raises(IdentifyError, match="not a static equilibrium"):
        identify(scene(moving), "cauchy", ["poisson"], cache=False)
