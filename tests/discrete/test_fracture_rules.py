"""The fracture rule seen through scene files and ``centroid-fe run``.

Expected break steps are computed here by hand (closed forms or a two-line
recursion), independently of the kernel, with a margin check so that no
expected crossing is a floating-point tie.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from comparisons.cli import main
from discrete.crack import bond_pairs, notch
from discrete.lattice import Lattice


def _run_cli(tmp_path, toml: str, *extra: str) -> dict:
    scene = tmp_path / "scene.toml"
    scene.write_text(textwrap.dedent(toml))
    out = tmp_path / f"out{len(list(tmp_path.iterdir()))}"
    assert main(["run", str(scene), "--out", str(out), "--quiet", *extra]) == 0
    with np.load(out / "result.npz") as z:
        return {k: z[k] for k in z.files}


CHAIN = """
name = "chain"
description = "two-element chain, left fictitious held, element 1 pulled"
[lattice]
shape = [2]
[[leaders]]
frame = "left"
motion = "still"
[[leaders]]
at = [[1]]
motion = {motion}
[fracture]
threshold = 1.5
[run]
steps = {steps}
record = ["final", "energy", "trajectory", "broken"]
"""


def test_two_element_chain_breaks_exactly_when_the_criterion_says(tmp_path):
    # element 0 (frame 1) goes to the centroid of x_{-1} = -1 and x_1 = 1 + v t:
    # x_0 = v t / 2, so |x_1 - x_0| = 1 + v t / 2 > 1.5  <=>  t > 8 (v = 1/8; t = 8 is
    # exactly 1.5 in binary floating point: not broken)
    scene = CHAIN.replace("{motion}", "{ velocity = [0.125] }")
    r8 = _run_cli(tmp_path, scene.replace("{steps}", "8"))
    assert len(r8["broken"]) == 0
    assert r8["positions"][1, 0] - r8["positions"][0, 0] == 1.5
    r9 = _run_cli(tmp_path, scene.replace("{steps}", "9"))
    assert r9["broken"].tolist() == [[[0], [1]]] and r9["broken_step"].tolist() == [9]
    # the DEE term it held: (1 + 9/16 - 1)^2
    assert r9["broken_energy"][0] == pytest.approx((9 / 16) ** 2, rel=1e-12)


def test_broken_bond_stays_broken_when_the_elements_come_back(tmp_path):
    # the leader goes out to +2 by t = 16 and back to its start by t = 40;
    # once broken (t = 9) element 0 sees x_0 + rho instead of x_1: x_0 <- x_0 / 2
    path = "{ path = [[16, 2.0], [40, 0.0]] }"
    r = _run_cli(tmp_path, CHAIN.replace("{motion}", path).replace("{steps}", "120"))
    assert r["broken_step"].tolist() == [9]
    x = r["positions"][:, 0]
    assert x[1] == pytest.approx(1.0)  # the leader is back home ...
    assert abs(x[0]) < 1e-12  # ... and element 0 relaxed on its own to 0
    traj = r["trajectory"][:, :, 0]
    after = traj[10:, 0]
    np.testing.assert_allclose(after[1:], after[:-1] / 2, atol=1e-15)


def _square_expected(v: float, s_f: float, steps: int) -> int:
    """First break step of the 2x2 stretch (left frame held, right column pulled at v).

    Both left elements are frame 1; in V_0 their eight neighbours are three held
    fictitious (x = -1), their own fictitious images (x = a and 1 + v t) below/above,
    the partner (x = a) and the two leaders (x = 1 + v t):
    a_t = (-3 + 2 a_{t-1} + 3 (1 + v t)) / 8. Horizontal bonds are the longest.
    """
    a = 0.0
    for t in range(1, steps + 1):
        a = (2 * a + 3 * v * t) / 8
        h = 1 + v * t - a
        if h > s_f:
            assert h - s_f > 1e-9
            return t
        assert s_f - h > 1e-9
    raise AssertionError("no break")


SQUARE = """
name = "square"
description = "2x2 stretched along x"
[lattice]
shape = [2, 2]
[[leaders]]
frame = "left"
motion = "still"
[[leaders]]
edge = "right"
motion = { velocity = [0.01, 0.0] }
[fracture]
threshold = 1.2
[run]
steps = {steps}
record = ["final", "broken"]
"""


def test_2x2_stretched_breaks_its_horizontals_at_the_predicted_step(tmp_path):
    t_break = _square_expected(0.01, 1.2, 200)
    before = _run_cli(tmp_path, SQUARE.replace("{steps}", str(t_break - 1)))
    assert len(before["broken"]) == 0
    at = _run_cli(tmp_path, SQUARE.replace("{steps}", str(t_break)))
    assert {tuple(map(tuple, b)) for b in at["broken"].tolist()} == {
        ((0, 0), (1, 0)),
        ((0, 1), (1, 1)),
    }
    assert set(at["broken_step"].tolist()) == {t_break}


def _sni_all_leaders_scene(eps: float, s_f: float, steps: int) -> str:
    groups = []
    for i in range(4):
        cells = ", ".join(f"[{i}, {j}]" for j in range(4))
        motion = '"still"' if i == 0 else f"{{ velocity = [{i * eps!r}, 0.0] }}"
        groups.append(f"[[leaders]]\nat = [{cells}]\nmotion = {motion}\n")
    return (
        'name = "sni-affine"\ndescription = "every element a leader, affine stretch"\n'
        "[lattice]\nshape = [4, 4]\norder = 2\n"
        + "".join(groups)
        + f"[fracture]\nthreshold = {s_f}\n"
        f'[run]\nsteps = {steps}\nrecord = ["final", "broken"]\n'
    )


def test_sni_bonds_break_at_their_own_thresholds(tmp_path):
    # x_ij(t) = (i (1 + eps t), j): a bond (di, dj) has length sqrt(di^2 c^2 + dj^2),
    # c = 1 + eps t, and breaks at the first t with that > s_f |(di, dj)|: lengths 1 and 2
    # horizontally at c > s_f, the diagonals (1, 1) and (2, 2) [sqrt 8] together, (2, 1)
    # [sqrt 5] before (1, 2) [sqrt 5 too], verticals never.
    eps, s_f, steps = 0.007, 1.31, 400
    r = _run_cli(tmp_path, _sni_all_leaders_scene(eps, s_f, steps))
    lat = Lattice((4, 4), order=2)
    got = {
        tuple(map(tuple, b)): s for b, s in zip(r["broken"].tolist(), r["broken_step"], strict=True)
    }
    t = np.arange(steps + 1)
    c = 1 + eps * t
    classes = {}
    for k, q in bond_pairs(lat):
        di, dj = (q - k).tolist()
        ratio = np.sqrt(di**2 * c**2 + dj**2) / np.hypot(di, dj)
        over = np.flatnonzero(ratio > s_f)
        expected = int(over[0]) if over.size else None
        if expected is not None:
            assert ratio[expected] - s_f > 1e-9 and s_f - ratio[expected - 1] > 1e-9
        assert got.get((tuple(k.tolist()), tuple(q.tolist()))) == expected, (k, q)
        classes[(abs(di), abs(dj))] = expected
    assert classes[(1, 0)] == classes[(2, 0)] == 45
    assert classes[(2, 1)] < classes[(1, 1)] == classes[(2, 2)] < classes[(1, 2)]
    assert classes[(0, 1)] is None and classes[(0, 2)] is None


def test_defects_in_a_scene_file_are_broken_at_t0(tmp_path):
    lat = Lattice((6, 6))
    cut = notch(lat, at=2.5, depth=1)
    listed = ", ".join(f"[[{k[0]}, {k[1]}], [{q[0]}, {q[1]}]]" for k, q in cut)
    scene = f"""
    name = "defects"
    description = "listed defects"
    [lattice]
    shape = [6, 6]
    [[leaders]]
    frame = "left"
    motion = "still"
    [[leaders]]
    edge = "right"
    motion = {{ velocity = [0.01, 0.0], until = 20 }}
    [fracture]
    threshold = 5.0
    defects = [{listed}]
    [run]
    steps = 30
    record = ["final", "broken"]
    """
    r = _run_cli(tmp_path, scene)
    assert {tuple(map(tuple, b)) for b in r["broken"].tolist()} == set(cut)
    assert r["broken_step"].tolist() == [0, 0, 0]
    assert r["broken_energy"].tolist() == [0.0, 0.0, 0.0]


def test_notch_key_in_a_scene_matches_the_notch_helper(tmp_path):
    # [fracture] notch = {...} in a scene file cuts the bonds of discrete.crack.notch
    # (or of discrete.notch if the package exports one: then both must agree)
    import discrete
    from comparisons.scenes import load_scene

    scene = load_scene("fig16-notch")
    lat = scene.model.lattice
    assert set(scene.model.fracture.defects) == set(notch(lat, at=4.5, depth=2))
    other = getattr(discrete, "notch", None)
    if other is not None and other is not notch:
        for at, depth in ((4.5, 1), (5.5, 2), (2.5, 3)):
            assert set(other(lat, side="bottom", at=at, depth=depth)) == set(
                notch(lat, at=at, depth=depth)
            )
