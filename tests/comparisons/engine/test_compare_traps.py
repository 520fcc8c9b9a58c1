"""Comparison-stage traps: loads below what the positions resolve, and a body split apart."""

from __future__ import annotations

import warnings

import pytest

from comparisons.cli import main
from comparisons.engine import MIN_LOAD, SplitBodyWarning, run_discrete
from comparisons.engine._discrete import check_equilibrium
from comparisons.engine._mapping import ComparisonError, continuum_setup
from comparisons.scenes import load_scene

VERTEX = """
name = "tiny-vertex"
description = "6x6 vertex pulled by a tiny load, left and bottom frames held (test)"
[lattice]
shape = [6, 6]
order = 1
spacing = {a}
[[leaders]]
frame = ["left", "bottom"]
motion = "still"
[[leaders]]
at = [[5, 5]]
motion = {{ velocity = [{v}, {v}], until = 50 }}
[run]
until = "equilibrium"
[continuum]
models = ["cauchy"]
refine = 0
"""


def _cut(ny=6, x=2):
    """Every bond between columns ``x`` and ``x + 1`` (FNI): the lattice falls in two."""
    pairs = [
        f"[[{x}, {j}], [{x + 1}, {j + dj}]]"
        for j in range(ny)
        for dj in (-1, 0, 1)
        if 0 <= j + dj < ny
    ]
    return "[" + ", ".join(pairs) + "]"


SPLIT = """
name = "split-body"
description = "6x6, left frame held, right edge pulled, cut through between columns 2 and 3"
[lattice]
shape = [6, 6]
order = 1
[[leaders]]
frame = "left"
motion = "still"
[[leaders]]
edge = "right"
motion = {{ velocity = [0.01, 0.0], until = 50 }}
[fracture]
{fracture}
[run]
{run}
[continuum]
models = ["cauchy"]
refine = 0
"""


def _file(tmp_path, text, name):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("a", [1.0, 2.0])
def test_a_load_below_the_floor_is_refused_naming_the_motion(tmp_path, a):
    # U = v 50 sqrt2: 1e-298 (the 1e-300 trap) and just under the floor; relative to a
    for v in (1e-300, 0.9 * MIN_LOAD * a / (50 * 2**0.5)):
        path = _file(tmp_path, VERTEX.format(a=a, v=v), "tiny.toml")
        sc = load_scene(path)
        with pytest.raises(ComparisonError) as err:
            continuum_setup(sc.model, sc.continuum, source=path)
        msg = str(err.value)
        assert msg.startswith(f"{path}: leaders[1].motion: ") and "below 1e-12 a" in msg
    ok = _file(tmp_path, VERTEX.format(a=a, v=1.1 * MIN_LOAD * a / (50 * 2**0.5)), "ok.toml")
    sc = load_scene(ok)
    assert continuum_setup(sc.model, sc.continuum).scale >= MIN_LOAD * a


def test_cli_compare_of_a_1e_300_load_is_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "cache"))
    path = _file(tmp_path, VERTEX.format(a=1.0, v=1e-302), "tiny.toml")
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--out", str(out), "--no-figures"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"centroid-fe: error: {path}: leaders[1].motion: ")
    assert "the largest prescribed displacement" in line and "below 1e-12 a" in line
    assert not out.exists()


def test_compare_on_a_split_body_warns_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "cache"))
    text = SPLIT.format(fracture=f"defects = {_cut()}", run='until = "equilibrium"')
    path = _file(tmp_path, text, "split.toml")
    state = run_discrete(load_scene(path))
    assert state.method == "direct" and state.pieces == 2  # static defects, solved directly
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--out", str(out), "--no-figures"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    split = [ln for ln in err if "split" in ln]
    assert len(split) == 1 and split[0].startswith("centroid-fe: warning: split-body: ")
    assert "2 pieces" in split[0]


@pytest.mark.filterwarnings("ignore::comparisons.engine.EquilibriumWarning")
def test_a_stepped_run_that_breaks_apart_warns_and_an_intact_one_does_not(tmp_path):
    # s_f = 1.02 with the right edge pulled 0.5 a: the bonds along x go, the body splits
    broken = SPLIT.format(fracture="threshold = 1.02", run="steps = 120")
    state = run_discrete(load_scene(_file(tmp_path, broken, "broken.toml")))
    assert state.method == "step" and state.result.split and state.pieces > 1
    with pytest.warns(SplitBodyWarning, match="pieces"):
        check_equilibrium(state, 0.5, "broken")
    whole = SPLIT.format(fracture="threshold = 3.0", run="steps = 120")
    state = run_discrete(load_scene(_file(tmp_path, whole, "whole.toml")))
    assert state.pieces == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", SplitBodyWarning)
        check_equilibrium(state, 0.5, "whole")
