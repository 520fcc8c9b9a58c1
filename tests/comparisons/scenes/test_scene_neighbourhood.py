"""The lattice's neighbourhood variants and the spectral start, read from scene files."""

from __future__ import annotations

import json
import textwrap
import tomllib

import numpy as np
import pytest

import discrete
from comparisons.cli import main
from comparisons.scenes import SceneError, SceneWarning, load_scene, parse_scene

MINI = """
[lattice]
shape = [8, 8]
order = 2
{extra}
[[leaders]]
at = [[7, 7]]
motion = {{ velocity = [0.05, 0.05], until = 10 }}
[run]
steps = 20
"""


def _scene(extra: str = "", initial: str = ""):
    return parse_scene(tomllib.loads(textwrap.dedent(MINI.format(extra=extra)) + initial))


def test_ring_and_weights_reach_the_lattice():
    ring = _scene('neighbourhood = "ring"').model.lattice
    assert (ring.neighbourhood, ring.weights, ring.n_slots) == ("ring", None, 16)
    ball = _scene("weights = [1, -0.1]").model.lattice
    assert (ball.neighbourhood, ball.weights, ball.n_slots) == ("ball", (1.0, -0.1), 24)
    plain = _scene().model.lattice
    assert (plain.neighbourhood, plain.weights) == ("ball", None)
    # the weights change the centroid, hence the motion
    a = discrete.simulate(_scene("weights = [1, -0.1]").model, steps=20).positions
    b = discrete.simulate(_scene().model, steps=20).positions
    assert np.abs(a - b).max() > 1e-3


@pytest.mark.parametrize(
    ("extra", "why"),
    [
        ("weights = [-1, 0.5]", "sum <= 0"),
        ("weights = [1, -0.2]", "unstable"),  # beyond the stable bound -3/22 for r = 2
        ('neighbourhood = "ring"\nweights = [1, 1]', "ring"),
        ("weights = [1, 0.5, 0.25]", "wrong length"),
        ("weights = [1]", "wrong length"),
        ('weights = [1, "x"]', "not a number"),
        ("weights = 1.0", "not an array"),
    ],
)
def test_bad_weights_name_lattice_weights(extra, why):
    with pytest.raises(SceneError) as info:
        _scene(extra)
    assert info.value.key.startswith("lattice.weights"), (why, str(info.value))
    assert "\n" not in str(info.value)


def test_bad_neighbourhood_names_its_key():
    with pytest.raises(SceneError, match=r"lattice\.neighbourhood: 'rng' unknown; did you mean"):
        _scene('neighbourhood = "rng"')
    one_d = MINI.format(extra='neighbourhood = "ring"').replace("[8, 8]", "[9]")
    one_d = one_d.replace("[[7, 7]]", "[[8]]").replace("[0.05, 0.05]", "[0.05]")
    with pytest.raises(SceneError) as info:
        parse_scene(tomllib.loads(one_d))
    assert info.value.key == "lattice.neighbourhood" and "sublattices" in str(info.value)


def test_spectral_start():
    text = '[initial]\nkind = "spectral"\namplitude = 0.1\nexponent = 1.5\nseed = 3\n'
    ini = _scene(initial=text).model.initial
    assert (ini.kind, ini.amplitude, ini.exponent, ini.seed) == ("spectral", 0.1, 1.5, 3)
    sc = _scene(initial=text)
    u = sc.model.x0() - sc.model.lattice.reference()
    assert np.sqrt((u * u).sum(axis=-1)).max() == pytest.approx(0.1, rel=1e-12)
    white = _scene(initial='[initial]\nkind = "spectral"\namplitude = 0.1\n').model.initial
    assert white.exponent == 0.0
    with pytest.raises(SceneError, match=r"initial\.amplitude: missing; kind = 'spectral'"):
        _scene(initial='[initial]\nkind = "spectral"\n')
    with pytest.raises(SceneError, match=r"initial\.exponent: must be finite"):
        _scene(initial='[initial]\nkind = "spectral"\namplitude = 0.1\nexponent = inf\n')
    with pytest.warns(SceneWarning, match=r"initial\.exponent: ignored"):
        _scene(initial='[initial]\nkind = "random"\namplitude = 0.1\nexponent = 2\n')


def test_spectral_on_a_single_element_names_the_kind():
    text = MINI.format(extra="").replace("[8, 8]", "[1, 1]").replace("[[7, 7]]", "[[0, 0]]")
    text += '[initial]\nkind = "spectral"\namplitude = 0.1\n'
    with pytest.raises(SceneError) as info:
        parse_scene(tomllib.loads(text))
    assert info.value.key == "initial.kind"


VARIANTS = {
    "fig4-pull-sni": ("fig4-pull-sni-ring", "fig4-pull-sni-neg"),
    "fig5-static-sni": ("fig5-static-sni-ring", "fig5-static-sni-neg"),
    "fig8-sni": ("fig8-sni-ring", "fig8-sni-neg"),
}


@pytest.mark.parametrize("base", sorted(VARIANTS))
def test_shipped_variants_differ_from_their_sni_scene_only_in_the_lattice(base):
    sni = load_scene(base)
    ring, neg = (load_scene(n) for n in VARIANTS[base])
    assert ring.model.lattice.neighbourhood == "ring" and ring.model.lattice.weights is None
    assert neg.model.lattice.weights == (1.0, -0.1)
    for v in (ring, neg):
        lat = v.model.lattice
        assert (lat.shape, lat.order) == (sni.model.lattice.shape, sni.model.lattice.order)
        assert v.model.leaders == sni.model.leaders
        assert v.run == sni.run and v.continuum == sni.continuum
        assert v.description.splitlines()[0] != sni.description.splitlines()[0]


def test_run_summary_echoes_the_neighbourhood(tmp_path):
    out = tmp_path / "ring"
    assert main(["run", "fig4-pull-sni-ring", "--out", str(out), "--steps", "5", "--quiet"]) == 0
    lattice = json.loads((out / "summary.json").read_text())["scene"]["toml"]["lattice"]
    assert lattice["neighbourhood"] == "ring"
    out = tmp_path / "neg"
    assert main(["run", "fig4-pull-sni-neg", "--out", str(out), "--steps", "5", "--quiet"]) == 0
    lattice = json.loads((out / "summary.json").read_text())["scene"]["toml"]["lattice"]
    assert lattice["weights"] == [1.0, -0.1]
