"""Scenes that parse but would not mean what they say are refused, and harmless overlaps pass."""

from __future__ import annotations

import textwrap
import tomllib

import numpy as np
import pytest

import discrete
from comparisons.scenes import SceneError, parse_scene

BASE = """
[lattice]
shape = [6, 5]
order = {order}
{leaders}
[[leaders]]
at = [[5, 4]]
motion = {{ velocity = [0.05, 0.05], until = 10 }}
[run]
steps = 30
"""


def _parse(leaders: str, order: int = 1):
    return parse_scene(tomllib.loads(textwrap.dedent(BASE.format(order=order, leaders=leaders))))


def _group(sel: str, motion: str = '"still"', release: str = "") -> str:
    return f"[[leaders]]\n{sel}\nmotion = {motion}\n{release}\n"


@pytest.mark.parametrize("threshold", ["1", "1.0", "0.5", "0.999999"])
def test_a_threshold_at_or_below_one_is_refused(threshold):
    text = BASE.format(order=1, leaders="") + f"[fracture]\nthreshold = {threshold}\n"
    with pytest.raises(SceneError) as info:
        parse_scene(tomllib.loads(text))
    assert info.value.key == "fracture.threshold" and "must be > 1" in info.value.problem


def test_a_threshold_just_above_one_is_accepted():
    text = BASE.format(order=1, leaders="") + "[fracture]\nthreshold = 1.000001\n"
    assert parse_scene(tomllib.loads(text)).model.fracture.threshold == 1.000001


@pytest.mark.parametrize("order", [1, 2])
def test_two_still_frames_sharing_a_corner_are_one_prescription(order):
    two = _parse(_group('frame = "left"') + _group('frame = "bottom"'), order)
    one = _parse(_group('frame = ["left", "bottom"]'), order)
    held = lambda sc: sorted(k for g in sc.model.leaders[:-1] for k in g.indices)  # noqa: E731
    assert held(two) == held(one)  # every element once, the corner(s) in the first group
    assert len(held(two)) == len(set(held(two)))
    a = discrete.simulate(two.model, steps=30).positions
    b = discrete.simulate(one.model, steps=30).positions
    np.testing.assert_array_equal(a, b)


def test_same_velocity_on_overlapping_edges_is_accepted():
    motion = "{ velocity = [0.0, 0.01], until = 5 }"
    sc = _parse(_group('edge = "left"', motion) + _group('edge = "bottom"', motion))
    left, bottom = sc.model.leaders[0], sc.model.leaders[1]
    assert (0, 0) in left.indices and (0, 0) not in bottom.indices


def test_a_group_entirely_covered_by_an_equal_one_is_dropped():
    sc = _parse(_group('frame = "left"') + _group("at = [[-1, -1]]"))
    assert len(sc.model.leaders) == 2  # the left frame and the moving vertex


def test_conflicting_frames_show_the_one_group_form():
    moving = "{ velocity = [0.01, 0.0], until = 5 }"
    with pytest.raises(SceneError) as info:
        _parse(_group('frame = "left"') + _group('frame = "bottom"', moving))
    e = info.value
    assert e.key == "leaders[1].frame"
    assert 'element [-1, -1] is already a leader in leaders[0] (frame = "left")' in e.problem
    assert 'frame = ["left", "bottom"]' in e.problem


def test_a_different_release_is_a_conflict():
    with pytest.raises(SceneError) as info:
        _parse(_group('edge = "left"') + _group('edge = "bottom"', release="release = 3"))
    assert info.value.key == "leaders[1].edge" and 'edge = ["left", "bottom"]' in str(info.value)


def test_conflicting_selectors_of_different_kinds_say_what_to_do():
    with pytest.raises(SceneError) as info:
        _parse(_group('edge = "right"') + "")  # the moving vertex (5, 4) is on the right edge
    assert info.value.key == "leaders[1].at"
    assert "drop it from one group, or give both groups the same motion" in str(info.value)
