"""Scene parser: every key round-trips into dataclasses; shipped scenes load and run."""

from __future__ import annotations

import dataclasses
import math
import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest

import discrete
from comparisons.engine._run import run_scene, with_steps
from comparisons.scenes import (
    SCENES_DIR,
    ContinuumSpec,
    RunSpec,
    Scene,
    SceneError,
    SceneWarning,
    load_scene,
    parse_scene,
    scene_path,
    shipped_scenes,
)
from discrete.leaders import Path as PathMotion
from discrete.leaders import Still, Velocity

FULL = """
name = "everything"
description = '''
First line.
More text.'''

[lattice]
shape = [6, 5]
order = 2
spacing = 0.5
boundary_distance = 0.6

[initial]
kind = "random"
amplitude = 0.05
seed = 7

[[leaders]]
at = [[5, 3], [-2, 1]]
motion = { velocity = [0.01, -0.02], until = 30 }
release = 40

[[leaders]]
frame = "bottom"
motion = "still"

[[leaders]]
edge = ["top"]
motion = { path = [[10, 0.5, 0.0], [20, 1.0, 0.25]] }

[fracture]
threshold = 1.5
rho = 0.8
defects = [[[0, 1], [1, 1]], [[0, 2], [2, 4]]]

[run]
steps = 60
pseudo_leader = [[2, 2], [3, 2]]
record = ["energy", "trajectory", "broken"]
every = 5

[continuum]
models = ["second_gradient", "cauchy", "homogenized"]
domain = "nodes"
load = "point"
force_point = true
patch = 0.25
young = 2.0
poisson = 0.2
plane = "stress"
length = 1.5
refine = 3
degree = 1
mindlin = [1.0, 2.0, 3.0, 4.0, 5.0]
"""


def _scene(text: str, tmp_path: Path | None = None, name: str = "s.toml") -> Scene:
    if tmp_path is None:
        return parse_scene(tomllib.loads(textwrap.dedent(text)))
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return load_scene(p)


MINI = """
[lattice]
shape = [4, 3]
[[leaders]]
at = [[3, 2]]
motion = { velocity = [0.1, 0.0], until = 5 }
[run]
steps = 10
"""


def test_every_key_round_trips():
    sc = parse_scene(tomllib.loads(FULL), source="/x/everything.toml")
    assert sc.name == "everything"
    assert sc.summary_line == "First line."
    lat = sc.model.lattice
    assert (lat.shape, lat.order, lat.spacing, lat.a_b) == ((6, 5), 2, 0.5, 0.6)
    ini = sc.model.initial
    assert (ini.kind, ini.amplitude, ini.seed) == ("random", 0.05, 7)
    g0, g1, g2 = sc.model.leaders
    assert g0.indices == ((5, 3), (-2, 1)) and g0.release == 40
    assert g0.motion == Velocity(velocity=(0.01, -0.02), until=30.0)
    assert isinstance(g1.motion, Still) and g1.motion.dim == 2
    assert sorted(g1.indices) == sorted(map(tuple, lat.frame("bottom").tolist()))
    assert g2.indices == tuple(map(tuple, lat.edge("top").tolist()))
    assert g2.motion == PathMotion(points=((10.0, 0.5, 0.0), (20.0, 1.0, 0.25)))
    fr = sc.model.fracture
    assert (fr.threshold, fr.rho) == (1.5, 0.8)
    assert fr.defects == (((0, 1), (1, 1)), ((0, 2), (2, 4)))
    assert sc.model.pseudo_leaders == ((2, 2), (3, 2))
    assert sc.run == RunSpec(
        steps=60, until=None, record=("final", "energy", "trajectory", "broken"), every=5
    )
    assert sc.continuum == ContinuumSpec(
        models=("second_gradient", "cauchy", "homogenized"),
        domain="nodes",
        load="point",
        patch=0.25,
        young=2.0,
        poisson=0.2,
        plane="stress",
        length=1.5,
        tolerance=None,
        refine=3,
        degree=1,
        mindlin=(1.0, 2.0, 3.0, 4.0, 5.0),
        force_point=True,
    )
    assert sc.raw["lattice"]["shape"] == [6, 5]
    assert sc.source == Path("/x/everything.toml")


def test_defaults():
    sc = _scene(MINI)
    lat = sc.model.lattice
    assert (lat.order, lat.spacing, lat.a_b) == (1, 1.0, 1.0)
    assert sc.model.initial.kind == "reference"
    assert sc.model.fracture is None and sc.model.pseudo_leaders == ()
    assert sc.run == RunSpec(steps=10)
    assert sc.run.record == ("final",) and sc.run.method == "step"
    assert sc.continuum is None
    assert sc.name == "scene" and sc.description == ""
    # boundary_distance defaults to the spacing, not to 1
    sc2 = _scene(MINI.replace("shape = [4, 3]", "shape = [4, 3]\nspacing = 2.0"))
    assert sc2.model.lattice.a_b == 2.0


def test_name_defaults_to_file_stem(tmp_path):
    assert _scene(MINI, tmp_path, "my-scene.toml").name == "my-scene"


def test_until_equilibrium_and_direct():
    sc = _scene(MINI.replace("steps = 10", 'until = "equilibrium"\ntol = 1e-8\nmax_steps = 500'))
    assert sc.run.until_equilibrium and sc.run.steps is None
    assert (sc.run.tol, sc.run.max_steps, sc.run.method) == (1e-8, 500, "step")
    sc = _scene(MINI.replace("steps = 10", 'until = "equilibrium"\nmethod = "direct"'))
    assert sc.run.method == "direct"


def test_scaled_and_file_initial(tmp_path):
    sc = _scene(MINI + '[initial]\nkind = "scaled"\nfactor = 1.1\n')
    assert (sc.model.initial.kind, sc.model.initial.factor) == ("scaled", 1.1)
    x = np.random.default_rng(3).normal(size=(4, 3, 2))
    sub = tmp_path / "data"
    sub.mkdir()
    np.savez(sub / "c0.npz", positions=x)
    np.save(sub / "c0.npy", x + 1)
    # the path is relative to the scene file, not to the working directory
    sc = _scene(MINI + '[initial]\nkind = "file"\npath = "data/c0.npz"\n', tmp_path)
    np.testing.assert_array_equal(sc.model.x0(), x)
    sc = _scene(MINI + '[initial]\nkind = "file"\npath = "data/c0.npy"\n', tmp_path, "b.toml")
    np.testing.assert_array_equal(sc.model.x0(), x + 1)


def test_single_pseudo_leader_and_1d():
    sc = _scene(
        """
        [lattice]
        shape = [9]
        [[leaders]]
        frame = "left"
        motion = "still"
        [[leaders]]
        at = [[9]]
        motion = { path = [[0, 0], [5, 1.0]] }
        [run]
        steps = 3
        pseudo_leader = [4]
        """
    )
    assert sc.model.pseudo_leaders == ((4,),)
    assert sc.model.leaders[0].indices == ((-1,),)
    assert sc.model.leaders[1].indices == ((9,),)  # fictitious, right of element 8
    assert sc.model.leaders[1].motion.dim == 1


def test_frames_sharing_a_corner_are_one_group():
    sc = _scene(
        MINI.replace("[run]", '[[leaders]]\nframe = ["left", "bottom"]\nmotion = "still"\n[run]')
    )
    idx = sc.model.leaders[1].indices
    assert len(idx) == len(set(idx)) == 5 + 6 - 1  # left (j=-1..3), bottom (i=-1..4), corner once
    assert (-1, -1) in idx


def test_no_threshold_means_no_breaking_but_defects_apply():
    sc = _scene(MINI + "[fracture]\nthreshold = inf\n")
    assert math.isinf(sc.model.fracture.threshold) and not sc.model.fracture_active
    sc = _scene(MINI + "[fracture]\ndefects = [[[0, 0], [1, 0]]]\n")  # threshold absent
    assert math.isinf(sc.model.fracture.threshold)
    res = run_scene(sc)
    assert res.broken.tolist() == [[[0, 0], [1, 0]]] and res.broken_step.tolist() == [0]
    free = run_scene(_scene(MINI))
    assert np.abs(res.positions - free.positions).max() > 1e-6  # the cut changes the shape


def test_notch_helper():
    text = MINI.replace("shape = [4, 3]", "shape = [12, 12]").replace("[3, 2]", "[11, 11]")
    text += '[fracture]\nthreshold = 2.6\nnotch = { side = "bottom", at = 5.5, depth = 2 }\n'
    from comparisons.scenes._model import _notch_function

    notch = _notch_function()
    if notch is None:
        with pytest.raises(SceneError, match="fracture.notch: not available"):
            _scene(text)
        return
    sc = _scene(text)
    want = notch(sc.model.lattice, side="bottom", at=5.5, depth=2)
    assert sc.model.fracture.defects == tuple(want)
    assert len(want) == 6  # the paper's 6-bond defect
    with pytest.raises(
        SceneError, match=r"fracture\.notch\.dpeth: unknown key; did you mean 'depth'"
    ):
        _scene(text.replace("depth", "dpeth"))


@pytest.mark.parametrize(
    ("extra", "key"),
    [
        ('[initial]\nkind = "reference"\nfactor = 1.1\n', "initial.factor"),
        ('[initial]\nkind = "scaled"\nfactor = 1.1\namplitude = 0.2\n', "initial.amplitude"),
    ],
)
def test_keys_without_effect_warn(extra, key):
    with pytest.warns(SceneWarning, match=rf"<scene>: {key}: ignored"):
        sc = _scene(MINI + extra)
    assert sc.model.initial.amplitude == 0.0


def test_run_keys_without_effect_warn():
    with pytest.warns(SceneWarning, match=r"run\.tol: ignored"):
        sc = _scene(MINI.replace("steps = 10", "steps = 10\ntol = 1e-6"))
    assert sc.run.steps == 10
    with pytest.warns(SceneWarning, match=r"run\.every: ignored"):
        _scene(MINI.replace("steps = 10", "steps = 10\nevery = 3"))


def test_lenient_forms():
    # one index written flat, and a name with spaces (still a valid directory name)
    sc = _scene('name = "opposed corners"\n' + MINI.replace("[[3, 2]]", "[3, 2]"))
    assert sc.model.leaders[0].indices == ((3, 2),) and sc.name == "opposed corners"


def test_scene_error_format():
    e = SceneError("a/b.toml", "leaders[1].motion.velocity", "must be\n  finite")
    assert str(e) == "a/b.toml: leaders[1].motion.velocity: must be finite"
    assert (e.file, e.key, e.exit_code) == ("a/b.toml", "leaders[1].motion.velocity", 2)


@pytest.mark.parametrize(
    ("patch", "key"),
    [
        (("order = 1", "order = 1.0"), "lattice.order"),
        (("steps = 10", "steps = 10\nrecord = ['final', 'final']"), "run.record[1]"),
        (("until = 5", "until = nan"), "leaders[0].motion.until"),
        (("[0.1, 0.0]", "[0.1, 0.0, 0.0]"), "leaders[0].motion.velocity"),
        (("[[3, 2]]", "[[3, 2], [3, 2]]"), "leaders[0].at[1]"),
    ],
)
def test_messages_name_the_key(patch, key):
    text = MINI.replace("shape = [4, 3]", "shape = [4, 3]\norder = 1").replace(*patch)
    with pytest.raises(SceneError) as info:
        _scene(text)
    assert info.value.key == key


@pytest.mark.parametrize(
    ("key", "want"),
    [("fracture.defects[0]", "fracture.defects[0]"), ("leaders[0]", "leaders[0]"), (None, "scene")],
)
def test_model_errors_are_wrapped_with_their_key(monkeypatch, key, want):
    # a discrete-side check the parser does not repeat still becomes a SceneError,
    # under the key the model error carries (never guessed from its message)
    from comparisons.scenes import _load

    def boom(**kw):
        raise discrete.ModelError("defects[0]: something the model rejects", key=key)

    monkeypatch.setattr(_load, "Model", boom)
    with pytest.raises(SceneError) as info:
        _scene(MINI)
    assert info.value.key == want and "something the model rejects" in str(info.value)
    # the message does not repeat the key it already names
    assert str(info.value).count("defects[0]") == 1


def test_shipped_names_and_paths():
    expected = {
        "fig4-pull-fni",
        "fig4-pull-sni",
        "fig4-push-fni",
        "fig4-push-sni",
        "fig5-static-fni",
        "fig5-static-sni",
        "fig6-release",
        "fig7a-fast",
        "fig7b-slow",
        "fig8-fni",
        "fig8-sni",
        "fig9-spontaneous",
        "fig10-spontaneous-stressed",
        "fig12-spontaneous-severe",
        "appendix-1d-chain",
        "bench-200",
    }
    rows = shipped_scenes()
    names = [n for n, _ in rows]
    assert names == sorted(names)
    assert expected <= set(names)
    for name, line in rows:
        assert line, name
        assert scene_path(name) == SCENES_DIR / f"{name}.toml"
    with pytest.raises(SceneError, match="did you mean 'fig8-fni'"):
        load_scene("fig8-fnii")


SHIPPED = [n for n, _ in shipped_scenes()]

# Final DEE of each shipped scene run small (20 steps, or the scene's own run if
# shorter; the direct equilibrium for method = "direct"), recorded on 2026-12-13
# with this code (discrete b454ace). Regenerate by printing
# run_scene(<the small scene below>).final_dee. Deterministic numbers, so the
# tolerance is tight; a change means the model or a scene changed.
STORED_DEE = {
    "appendix-1d-chain": 0.00026363717152463753,
    "bench-200": 0.05965583750545668,
    "fig10-spontaneous-stressed": 0.011233452133890574,  # seed 1 since 2026-12-16
    "fig12-spontaneous-severe": 169.69329641395032,
    "fig4-pull-fni": 0.24586907242873868,
    "fig4-pull-sni": 0.2239003241400015,
    "fig4-push-fni": 0.20986276499922835,
    "fig4-push-sni": 0.18766204856213387,
    "fig5-static-fni": 1.203163354864957,
    "fig5-static-sni": 1.214797945340663,
    "fig6-release": 0.059648285863191985,
    "fig7a-fast": 113.27267631764911,
    "fig7b-slow": 0.00028859106506463623,
    "fig8-fni": 2.9127025430346203,
    "fig8-sni": 3.0010493174690565,
    "fig9-spontaneous": 0.00012401168518185818,
}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_loads_and_runs_small(name):
    sc = load_scene(name)
    assert sc.name == name and sc.source == scene_path(name)
    assert sc.description.splitlines()[0].strip()
    # FE counterparts only where the catalogue compares with a continuum
    if name.startswith(("fig5-static", "fig8")):
        assert sc.continuum is not None and sc.run.method == "direct"
    small = sc if sc.run.method == "direct" else with_steps(sc, min(sc.run.steps or 20, 20))
    out = run_scene(small)
    assert out.positions.shape == (*sc.model.lattice.shape, sc.model.lattice.dim)
    assert np.all(np.isfinite(out.positions))
    assert np.isfinite(out.final_dee)
    if name in STORED_DEE:  # scenes of other areas (fracture) keep their own numbers
        assert out.final_dee == pytest.approx(STORED_DEE[name], rel=1e-9, abs=1e-14)


def _energy(name: str) -> np.ndarray:
    return run_scene(load_scene(name)).energy


def test_fig6_release_returns_not_instantly():
    e = _energy("fig6-release")
    assert e[150] > 1.0  # deformed while pulled
    assert 0.3 * e[150] < e[151] < e[150]  # decays, but not in one step
    assert e[-1] < 1e-12 * e[150]


def test_fig12_severe_start_is_not_monotone_and_fig9_is():
    e = _energy("fig12-spontaneous-severe")
    sig = e[:-1] > 1e-9 * e[0]
    rises = np.flatnonzero((np.diff(e) > 1e-9 * e[:-1]) & sig)
    assert rises.size and rises[0] > 10  # an initial decay phase first
    assert e[rises[0] :].max() > 2 * e[rises[0]]  # then a clear rise
    assert e[-1] < 1e-12 * e[0]  # and the eventual decay
    e9 = _energy("fig9-spontaneous")
    assert np.all(np.diff(e9)[e9[:-1] > 1e-9 * e9[0]] <= 0)


def test_appendix_chain_monotone():
    e = _energy("appendix-1d-chain")
    assert np.all(np.diff(e) <= 1e-15 * e[0]) and e[-1] < 1e-20 * e[0]


def test_fig7_same_displacement_different_shapes():
    fast = load_scene("fig7a-fast")
    slow = load_scene("fig7b-slow")
    for sc in (fast, slow):
        (g,) = sc.model.leaders
        u = g.motion.displacement(np.array([sc.run.steps]))[0]
        np.testing.assert_allclose(u, [10 / np.sqrt(2)] * 2, rtol=1e-12)
    a, b = run_scene(fast).positions, run_scene(slow).positions
    assert np.abs(a - b).max() > 0.1


def test_runspec_validates_itself():
    with pytest.raises(SceneError):
        RunSpec(steps=None, until=None)
    with pytest.raises(SceneError):
        RunSpec(steps=5, method="direct")
    assert dataclasses.replace(RunSpec(steps=5), steps=7).steps == 7


def test_simulate_options_follow_the_run_table() -> None:
    from comparisons.scenes import RunSpec

    until = RunSpec(until="equilibrium", tol=1e-9, max_steps=500, record=("energy",), every=3)
    assert until.simulate_options() == {
        "record": ("final", "energy"),
        "every": 3,
        "until_equilibrium": True,
        "tol": 1e-9,
        "max_steps": 500,
    }
    assert until.simulate_options(steps=7, record=("broken",)) == {
        "record": ("broken",),
        "every": 3,
        "steps": 7,
    }
    assert RunSpec(steps=40).simulate_options()["steps"] == 40
